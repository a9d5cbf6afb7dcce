"""Rig import benchmarks: streaming `import` of a large CSV, time and peak RSS against a whole-file read.

Cases
-----
- ``actuator-design import big.csv -o out.parquet`` in a child process: wall time and peak RSS. The
  import streams 1e6-row chunks, so its peak RSS stays bounded whatever the file size.
- The reference measured in the same run: ``pandas.read_csv`` of the whole file in a child process
  (memory grows with the file).
- Small files: a 1e4-row tidy CSV fitted in-process (``actuator_design.fit``, force-length, bounded)
  against a bare ``pyarrow.csv.read_csv`` plus ``numpy.polyfit`` of the same file, both warm.

Run alone with ``python -m benchmarks.bench_rigs [--rows N]``; ``run(rows=..., repeats=...)`` returns
:class:`~benchmarks.harness.Measurement` rows for the suite runner.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.harness import Measurement, python_cmd, run_child, time_call

SMALL_ROWS = 10_000


def write_rig_csv(path: Path, n: int, seed: int = 11) -> Path:
    """Write an n-row rig CSV (``time [s]``, ``length [mm]``, ``force [N]``) in 1e6-row blocks."""
    rng = np.random.default_rng(seed)
    with open(path, "w") as handle:
        handle.write("# bench rig export\ntime [s],length [mm],force [N]\n")
        block = 1_000_000
        for start in range(0, n, block):
            stop = min(n, start + block)
            t = np.arange(start, stop) / 10_000.0
            length = 150.0 + 10.0 * np.sin(2 * np.pi * t) + 0.01 * rng.standard_normal(stop - start)
            force = 1000.0 + 300.0 * np.cos(2 * np.pi * t) + rng.standard_normal(stop - start)
            np.savetxt(handle, np.column_stack([t, length, force]), delimiter=",", fmt=["%.4f", "%.5f", "%.4f"])
    return path


def small_file_rows(repeats: int) -> list[Measurement]:
    """Per-file in-process cost of fitting a 1e4-row CSV against a bare pyarrow read + numpy fit."""
    import pyarrow.csv as pacsv

    import actuator_design
    from benchmarks.bench_cli import LO_M, write_tidy_table

    def bare(path):
        table = pacsv.read_csv(path)
        return np.polyfit(table.column(0).to_numpy(), table.column(1).to_numpy(), 2)

    with tempfile.TemporaryDirectory(prefix="bench-small-") as tmp:
        path = write_tidy_table(Path(tmp) / "small.csv", SMALL_ROWS)
        reps = max(10, 5 * repeats)
        t_ref, r_ref = time_call(lambda: bare(path), repeats=reps, warmup=2)
        t, r = time_call(lambda: actuator_design.fit(path, law="force-length", lo=LO_M, bounds="klute2002"),
                         repeats=reps, warmup=2)
    return [Measurement("small files", "bare pyarrow read + numpy polyfit", SMALL_ROWS, t_ref, r_ref),
            Measurement("small files", "actuator_design.fit in-process", SMALL_ROWS, t, r,
                        ratio_to="bare read + fit", ratio=t / t_ref, note="target <= 3x")]


def run(*, rows: int, repeats: int) -> list[Measurement]:
    """Import an n-row CSV to parquet and read it whole with pandas; the small-file case."""
    out: list[Measurement] = small_file_rows(repeats)
    with tempfile.TemporaryDirectory(prefix="bench-rigs-") as tmp:
        csv = write_rig_csv(Path(tmp) / "big.csv", rows)
        size_mb = csv.stat().st_size / 2**20
        target = Path(tmp) / "out.parquet"
        t_ref, r_ref, rss_ref, _ = run_child(
            python_cmd("-c", f"import pandas as pd; pd.read_csv({str(csv)!r}, comment='#')"),
            repeats=repeats, env=dict(os.environ))
        out.append(Measurement("rig import", "pandas.read_csv whole file", rows, t_ref, r_ref,
                               peak_rss_mb=rss_ref, note=f"reference; file {size_mb:.0f} MB"))
        t, r, rss, _ = run_child(python_cmd("-m", "actuator_design", "import", str(csv), "-o", str(target),
                                            "--force"), repeats=repeats, env=dict(os.environ))
        out.append(Measurement("rig import", "actuator-design import CSV -> parquet (streamed)", rows, t, r,
                               peak_rss_mb=rss, ratio_to="read_csv", ratio=t / t_ref,
                               note=f"peak RSS {rss / rss_ref:.2f}× the whole-file read"))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_rigs", description=__doc__)
    parser.add_argument("--rows", type=int, default=10_000_000)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    for m in run(rows=args.rows, repeats=args.repeats):
        rss = f"{m.peak_rss_mb:.0f} MB" if m.peak_rss_mb is not None else ""
        print(f"{m.case} | {m.label} | n={m.n} | {m.seconds:.2f} s | peak RSS {rss} | {m.note}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
