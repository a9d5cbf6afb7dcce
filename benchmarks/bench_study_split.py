"""Split-study benchmarks: one large recording extracted whole, split in process, and split on Dask.

Cases (a study of one large isometric series, ``rows`` rows of 550-row holds in the style of
``tests/study_fixtures.py``, as a rig CSV and as parquet in row groups of :data:`ROW_GROUP` rows,
plus one ordinary quick-release file so that the group's fit has both parts; every case a child
process, its wall time and peak RSS, the largest of any one of its processes; memory a row is the
peak above a study of the release file alone)
-----
- **the floor**: ``pyarrow.parquet.read_table`` (``pyarrow.csv.read_csv``) of the large file
  (start-up and import included);
- **whole**: ``actuator-design study MANIFEST --split-rows 0``: the recording read into one table;
- **split in process**: ``--split-rows SPLIT``: a plan pass, then one range of about ``SPLIT`` rows
  at a time;
- **split on Dask**: the same with ``--workers 2`` (the peak is the largest process: the caller or
  one worker).

Run alone with ``python -m benchmarks.bench_study_split [--rows N] [--split N] [--format F]``.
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


def write_study(root: Path, rows: int, fmt: str) -> tuple[Path, Path]:
    """The large recording (``fmt``: parquet or csv) of about ``rows`` rows, a quick-release file, and
    two manifests: the study, and the release file alone (the start-up baseline)."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    fx = _fixtures()
    rng = np.random.default_rng(18)
    holds = [fx.isometric_trial(rng, "pam-a", 600, fx.LENGTHS[k % len(fx.LENGTHS)])
             for k in range(max(3, rows // 550))]
    large = fx.write_recording(root / "large.csv", holds)
    if fmt == "parquet":
        pq.write_table(pacsv.read_csv(large), root / "large.parquet", row_group_size=ROW_GROUP)
        large.unlink()
        large = root / "large.parquet"
    fx.write_recording(root / "release.csv", [fx.release_trial(rng, "pam-a", 600, f) for f in fx.LOADS])
    head = "file,actuator,condition,trial\n"
    (root / "baseline.csv").write_text(head + "release.csv,pam-a,600 kPa,release\n", encoding="utf-8")
    manifest = root / "manifest.csv"
    manifest.write_text(head + f"{large.name},pam-a,600 kPa,iso\nrelease.csv,pam-a,600 kPa,release\n",
                        encoding="utf-8")
    return manifest, large


def _floor_argv(path: Path) -> list[str]:
    if path.suffix == ".parquet":
        return python_cmd("-c", f"import pyarrow.parquet as pq; pq.read_table({str(path)!r})")
    return python_cmd("-c", f"import pyarrow.csv as pacsv; pacsv.read_csv({str(path)!r})")


def _rows(path: Path) -> int:
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        return pq.ParquetFile(path).metadata.num_rows
    with open(path, "rb") as handle:
        return sum(1 for _ in handle) - 1


def run(*, rows: int, split_rows: int, repeats: int = 1, formats=("parquet", "csv")) -> list[Measurement]:
    """Run the cases on a recording of about ``rows`` rows in each of ``formats``, split into ranges of
    ``split_rows`` rows; memory per row is the peak RSS above the start-up baseline (a study of the
    small release file alone) over the rows."""
    out: list[Measurement] = []
    for fmt in formats:
        with tempfile.TemporaryDirectory(prefix="ad-split-") as tmp:
            out += _cases(Path(tmp), rows, split_rows, repeats, fmt)
    return out


def _cases(root: Path, rows: int, split_rows: int, repeats: int, fmt: str) -> list[Measurement]:
    manifest, large = write_study(root, rows, fmt)
    n = _rows(large)
    case = f"study of one {n:,}-row {fmt} recording"
    floor, r0, floor_rss, _ = run_child(_floor_argv(large), repeats=max(1, repeats))
    out = [Measurement(case, "bare pyarrow read", n, floor, r0, peak_rss_mb=floor_rss,
                       note="in a child: start-up and import included")]
    study = python_cmd("-m", "actuator_design", "study", "--lo", "200", "--no-resume", "-q", "--format",
                       "parquet", "--force", "-o", str(root / "out"))
    _, _, base_rss, _ = run_child(study + [str(root / "baseline.csv")], repeats=1)

    def per_row(rss: float) -> str:
        return f"{(rss - base_rss) * 2**20 / n:.0f} B a row above the start-up's {base_rss:.0f} MB"

    whole, r1, whole_rss, _ = run_child(study + [str(manifest), "--split-rows", "0"], repeats=repeats)
    out.append(Measurement(case, "whole (--split-rows 0)", n, whole, r1, peak_rss_mb=whole_rss,
                           ratio_to="bare floor", ratio=whole / floor, note=per_row(whole_rss)))
    argv = study + [str(manifest), "--split-rows", str(split_rows)]
    split, r2, split_rss, _ = run_child(argv, repeats=repeats)
    out.append(Measurement(case, f"split in process (--split-rows {split_rows:,})", n, split, r2,
                           peak_rss_mb=split_rss, ratio_to="whole", ratio=split / whole,
                           note=f"{per_row(split_rss)}; {split_rss / whole_rss:.2f}x the whole run's RSS"))
    if importlib.util.find_spec("distributed") is None:
        out.append(Measurement(case, "split on --workers 2", n, float("nan"), 0,
                               note="skipped: dask.distributed not installed ([dask] extra)"))
        return out
    dask, r3, dask_rss, _ = run_child(argv + ["--workers", "2"], repeats=repeats)
    out.append(Measurement(case, "split on --workers 2", n, dask, r3, peak_rss_mb=dask_rss,
                           ratio_to="whole", ratio=dask / whole,
                           note=f"largest process (caller or a worker) {dask_rss / whole_rss:.2f}x the whole run's"))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=2_000_000)
    parser.add_argument("--split", type=int, default=200_000)
    parser.add_argument("--format", choices=("parquet", "csv"), action="append")
    args = parser.parse_args()
    for m in run(rows=args.rows, split_rows=args.split, formats=args.format or ("parquet", "csv")):
        print(m)


if __name__ == "__main__":
    main()
