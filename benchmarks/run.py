"""Run the benchmark suite and write the Markdown results table.

``python -m benchmarks`` runs the full suite (by hand; about 10-15 minutes on 2 cores);
``python -m benchmarks --quick`` is the CI smoke run: small sizes, checks every case works, asserts
no times. Every ratio is taken against a reference measured in the same run.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
import time
from pathlib import Path

from benchmarks.harness import Measurement, machine_description

RESULTS = Path(__file__).resolve().parent / "results"

FULL = {"sizes": [100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000], "repeats": 5, "naive_max": 100_000,
        "alt_max": 1_000_000, "small_fits": 1000, "rows": 10_000_000, "cli_repeats": 3,
        "score_sets": 1_000_000, "design_evals": 100_000,
        "study_files": 200, "study_per_file": 20, "split_rows": 2_000_000, "split_range": 200_000,
        "split_formats": ("parquet", "csv")}
QUICK = {"sizes": [100, 1_000, 10_000], "repeats": 2, "naive_max": 1_000, "alt_max": 10_000,
         "small_fits": 20, "rows": 20_000, "cli_repeats": 1, "score_sets": 10_000, "design_evals": 2_000,
         "study_files": 24, "study_per_file": 2, "split_rows": 20_000, "split_range": 5_000,
         "split_formats": ("parquet",)}

CASES = ("fitting", "scoring", "design", "validation", "rigs", "imports", "cli", "study", "split")


def _fmt_seconds(s: float) -> str:
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def _fmt_n(n) -> str:
    if n is None:
        return ""
    exponent = math.log10(n) if n > 0 else 0.0
    if n >= 100 and exponent.is_integer():
        return f"1e{int(exponent)}"
    return f"{n:,}"


def to_markdown(rows: list[Measurement], *, mode: str, machine: str, elapsed: float) -> str:
    """Render the measurements as a Markdown document."""
    lines = [f"# Benchmark results ({mode})", "",
             f"- date: {_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
             f"- machine: {machine}", f"- suite wall time: {elapsed:.0f} s", "",
             "| case | what | n | median | repeats | ratio | peak RSS | note |",
             "|---|---|---|---|---|---|---|---|"]
    for m in rows:
        ratio = f"{m.ratio:.2f}× {m.ratio_to}" if m.ratio is not None else ""
        rss = f"{m.peak_rss_mb:.0f} MB" if m.peak_rss_mb is not None else ""
        lines.append(f"| {m.case} | {m.label} | {_fmt_n(m.n)} | {_fmt_seconds(m.seconds)} | {m.repeats} | "
                     f"{ratio} | {rss} | {m.note} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (non-zero only when a case fails to run)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small sizes: a smoke run for CI")
    parser.add_argument("--only", choices=CASES, action="append", help="run only these cases")
    parser.add_argument("-o", "--output", type=Path, help="Markdown file to write")
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    chosen = args.only or list(CASES)
    rows: list[Measurement] = []
    start = time.perf_counter()
    for case in chosen:
        print(f"[benchmarks] {case} …", file=sys.stderr, flush=True)
        if case == "fitting":
            from benchmarks import bench_fitting

            rows += bench_fitting.run(cfg["sizes"], repeats=cfg["repeats"], naive_max=cfg["naive_max"],
                                      alt_max=cfg["alt_max"], small_fits=cfg["small_fits"])
        elif case == "scoring":
            from benchmarks import bench_scoring

            rows += bench_scoring.run(cfg["score_sets"], repeats=cfg["repeats"])
        elif case == "design":
            from benchmarks import bench_design

            rows += bench_design.run(cfg["design_evals"], repeats=max(1, cfg["repeats"] // 2))
        elif case == "validation":
            from benchmarks import bench_validation

            rows += bench_validation.run(repeats=cfg["repeats"])
        elif case == "rigs":
            from benchmarks import bench_rigs

            rows += bench_rigs.run(rows=cfg["rows"], repeats=cfg["cli_repeats"])
        elif case == "imports":
            from benchmarks import bench_imports

            rows += bench_imports.run(repeats=cfg["cli_repeats"])
        elif case == "cli":
            from benchmarks import bench_cli

            rows += bench_cli.run(rows=cfg["rows"], repeats=cfg["cli_repeats"])
        elif case == "study":
            from benchmarks import bench_study

            rows += bench_study.run(files=cfg["study_files"], per_file=cfg["study_per_file"])
        elif case == "split":
            from benchmarks import bench_study_split

            rows += bench_study_split.run(rows=cfg["split_rows"], split_rows=cfg["split_range"],
                                          formats=cfg["split_formats"])
    elapsed = time.perf_counter() - start
    mode = "quick" if args.quick else "full"
    text = to_markdown(rows, mode=mode, machine=machine_description(), elapsed=elapsed)
    suffix = "-" + "-".join(chosen) if args.only else ""     # a partial run never replaces the full table
    out = args.output or RESULTS / f"latest-{mode}{suffix}.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    print(text)
    print(f"[benchmarks] wrote {out}", file=sys.stderr)
    return 0
