"""Split-study benchmarks: one large recording extracted whole, split in process, and split on Dask.

Cases (a study of one large isometric series, ``rows`` rows of 550-row holds in the style of
``tests/study_fixtures.py``, written as CSV and converted to parquet in row groups of
:data:`ROW_GROUP` rows, plus one ordinary quick-release file so that the group's fit has both parts;
every case a child process, its wall time and peak RSS, the largest of any one of its processes)
-----
- **the floor**: ``pyarrow.parquet.read_table`` of the large file (start-up and import included);
- **whole**: ``actuator-design study MANIFEST --split-rows 0``: the recording read into one table;
- **split in process**: ``--split-rows SPLIT``: a plan pass, then one range of about ``SPLIT`` rows
  at a time;
- **split on Dask**: the same with ``--workers 2`` (the peak is the largest process: the caller or
  one worker).

Run alone with ``python -m benchmarks.bench_study_split [--rows N] [--split N]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.harness import Measurement, python_cmd, run_child

FIXTURES = Path(__file__).resolve().parents[1] / "tests" / "study_fixtures.py"
#: Rows of a row group of the large parquet file.
ROW_GROUP = 100_000


def _fixtures():
    spec = importlib.util.spec_from_file_location("study_fixtures", FIXTURES)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_study(root: Path, rows: int) -> tuple[Path, Path]:
    """The large recording (parquet) of about ``rows`` rows, a quick-release file, and their manifest."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    fx = _fixtures()
    rng = np.random.default_rng(18)
    holds = [fx.isometric_trial(rng, "pam-a", 600, fx.LENGTHS[k % len(fx.LENGTHS)])
             for k in range(max(3, rows // 550))]
    csv = fx.write_recording(root / "large.csv", holds)
    large = root / "large.parquet"
    pq.write_table(pacsv.read_csv(csv), large, row_group_size=ROW_GROUP)
    csv.unlink()
    fx.write_recording(root / "release.csv", [fx.release_trial(rng, "pam-a", 600, f) for f in fx.LOADS])
    manifest = root / "manifest.csv"
    manifest.write_text("file,actuator,condition,trial\nlarge.parquet,pam-a,600 kPa,iso\n"
                        "release.csv,pam-a,600 kPa,release\n", encoding="utf-8")
    return manifest, large


def _floor_argv(path: Path) -> list[str]:
    return python_cmd("-c", f"import pyarrow.parquet as pq; pq.read_table({str(path)!r})")


def run(*, rows: int, split_rows: int, repeats: int = 1) -> list[Measurement]:
    """Run the cases on a recording of about ``rows`` rows, split into ranges of ``split_rows``."""
    import pyarrow.parquet as pq

    out: list[Measurement] = []
    with tempfile.TemporaryDirectory(prefix="ad-split-") as tmp:
        manifest, large = write_study(Path(tmp), rows)
        n = pq.ParquetFile(large).metadata.num_rows
        case = f"study of one {n:,}-row recording"
        floor, r0, floor_rss, _ = run_child(_floor_argv(large), repeats=max(1, repeats))
        out.append(Measurement(case, "bare pyarrow read", n, floor, r0, peak_rss_mb=floor_rss,
                               note="read_table in a child (start-up and import included)"))
        base = python_cmd("-m", "actuator_design", "study", str(manifest), "--lo", "200", "--no-resume", "-q",
                          "--format", "parquet", "--force", "-o", str(Path(tmp) / "out"))
        whole, r1, whole_rss, _ = run_child(base + ["--split-rows", "0"], repeats=repeats)
        out.append(Measurement(case, "whole (--split-rows 0)", n, whole, r1, peak_rss_mb=whole_rss,
                               ratio_to="bare floor", ratio=whole / floor,
                               note=f"RSS {whole_rss / floor_rss:.2f}x the floor's; "
                                    f"{(whole_rss - floor_rss) * 2**20 / n:.0f} B a row above it"))
        argv = base + ["--split-rows", str(split_rows)]
        split, r2, split_rss, _ = run_child(argv, repeats=repeats)
        out.append(Measurement(case, f"split in process (--split-rows {split_rows:,})", n, split, r2,
                               peak_rss_mb=split_rss, ratio_to="whole", ratio=split / whole,
                               note=f"RSS {split_rss / whole_rss:.2f}x the whole run's"))
        if importlib.util.find_spec("distributed") is None:
            out.append(Measurement(case, "split on --workers 2", n, float("nan"), 0,
                                   note="skipped: dask.distributed not installed ([dask] extra)"))
            return out
        dask, r3, dask_rss, _ = run_child(argv + ["--workers", "2"], repeats=repeats)
        out.append(Measurement(case, "split on --workers 2", n, dask, r3, peak_rss_mb=dask_rss,
                               ratio_to="whole", ratio=dask / whole,
                               note=f"largest process {dask_rss / whole_rss:.2f}x the whole run's RSS"))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=2_000_000)
    parser.add_argument("--split", type=int, default=200_000)
    args = parser.parse_args()
    for m in run(rows=args.rows, split_rows=args.split):
        print(m)


if __name__ == "__main__":
    main()
