"""Command-line benchmarks: `fit` end to end against the bare read, `demo` wall time (start-up: bench_imports)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.harness import Measurement, busy_neighbour, python_cmd, run_child

LO_M, FLO_N = 0.20, 300.0


def write_tidy_table(path: Path, n: int, seed: int = 7) -> Path:
    """Write an n-row isometric tidy table (``length [mm]``, ``force [N]``) as CSV or parquet."""
    rng = np.random.default_rng(seed)
    l = rng.uniform(0.7, 1.2, n)
    f = 300.0 * ((-6.79 * l + 14.69) * l - 6.88 + 0.01 * rng.standard_normal(n))
    if path.suffix == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({"length": l * LO_M, "force": f})
        table = table.replace_schema_metadata({b"actuator_design": b'{"units": {"length": "m", "force": "N"}}'})
        pq.write_table(table, path, row_group_size=1_000_000)
        return path
    with open(path, "w") as handle:
        handle.write("length [mm],force [N]\n")
        block = 1_000_000
        for start in range(0, n, block):
            chunk = np.column_stack([l[start:start + block] * 1000 * LO_M, f[start:start + block]])
            np.savetxt(handle, chunk, delimiter=",", fmt="%.6f")
    return path


def _bare_read_argv(path: Path) -> list[str]:
    if path.suffix == ".parquet":
        code = f"import pyarrow.parquet as pq; pq.read_table({str(path)!r})"
    else:
        code = f"import pandas as pd; pd.read_csv({str(path)!r}, engine='pyarrow')"
    return python_cmd("-c", code)


def _whole_read_argv(path: Path) -> list[str]:
    code = f"import pandas as pd; pd.read_csv({str(path)!r})"
    return python_cmd("-c", code)


def _busy_rows(case, label, rows, path, fit_argv, quiet_read, quiet_fit, repeats, env) -> list[Measurement]:
    """The bare read and ``fit`` again, each with a busy neighbour on one of the cores."""
    bound = 20.0 * (quiet_read + quiet_fit) * repeats + 30.0
    with busy_neighbour(bound):
        t_read, r_read, _, _ = run_child(_bare_read_argv(path), repeats=repeats, env=env)
        t_fit, r_fit, rss, _ = run_child(fit_argv, repeats=repeats, env=env)
    slow_read, slow_fit = t_read / quiet_read, t_fit / quiet_fit
    return [Measurement(case, f"bare {label}, busy neighbour", rows, t_read, r_read,
                        note=f"{slow_read:.2f}x its quiet time"),
            Measurement(case, "actuator-design fit, busy neighbour", rows, t_fit, r_fit, peak_rss_mb=rss,
                        ratio_to="bare read (busy)", ratio=t_fit / t_read,
                        note=f"{slow_fit:.2f}x its quiet time (the bare read: {slow_read:.2f}x); "
                             "target: degrades no more than the read")]


def run(*, rows: int, repeats: int, demo: bool = True) -> list[Measurement]:
    """Run the CLI cases; ``rows`` is the size of the end-to-end file."""
    out: list[Measurement] = []
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="ad-bench-") as tmp:
        for suffix in (".csv", ".parquet"):
            path = write_tidy_table(Path(tmp) / f"isometric{suffix}", rows)
            size_mb = path.stat().st_size / 2**20
            t_read, r, rss_read, _ = run_child(_bare_read_argv(path), repeats=repeats, env=env)
            label = "pyarrow read" if suffix == ".parquet" else "pandas read_csv (pyarrow engine)"
            out.append(Measurement(f"fit end to end ({suffix[1:]})", f"bare {label}", rows, t_read, r,
                                   peak_rss_mb=rss_read, note=f"{size_mb:.0f} MB file"))
            argv = python_cmd("-m", "actuator_design", "fit", str(path), "--law", "force-length",
                              "--lo", str(LO_M * 1000), "--bounds", "klute2002", "--json")
            t, r, rss, _ = run_child(argv, repeats=repeats, env=env)
            out.append(Measurement(f"fit end to end ({suffix[1:]})", "actuator-design fit", rows, t, r,
                                   peak_rss_mb=rss, ratio_to="bare read", ratio=t / t_read,
                                   note="target <= 1.3x the bare read; RSS < 500 MB"))
            out += _busy_rows(f"fit end to end ({suffix[1:]})", label, rows, path, argv, t_read, t, repeats, env)
            if suffix == ".csv":
                t, r, rss, _ = run_child(_whole_read_argv(path), repeats=1, env=env)
                out.append(Measurement("fit end to end (csv)", "pandas read_csv whole file (C engine)", rows,
                                       t, r, peak_rss_mb=rss, ratio_to="bare read", ratio=t / t_read))
            path.unlink()
        if demo:
            argv = python_cmd("-m", "actuator_design", "demo", "-o", tmp)
            t, r, rss, _ = run_child(argv, repeats=repeats, env=env)
            out.append(Measurement("demo", "actuator-design demo (HTML + PDF)", None, t, r, peak_rss_mb=rss,
                                   note="target < 10 s"))
    return out
