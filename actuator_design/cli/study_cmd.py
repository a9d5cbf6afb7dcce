"""``actuator-design study SOURCE…``: a lab's archive in one run, pooled per actuator and condition."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli import options as o
from actuator_design.cli.option_groups import Given, takes
from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.present import present

STUDY_FORMATS = ("parquet", "csv", "html", "pdf")


def _formats(text: str) -> list[str]:
    from actuator_design.cli.common import split_list
    from actuator_design.errors import UsageError

    wanted = split_list([text]) or []
    bad = [f for f in wanted if f not in STUDY_FORMATS]
    if bad or not wanted:
        raise UsageError(f"--format takes {', '.join(STUDY_FORMATS)} (comma-separated), not {text!r}")
    return wanted


def _progress(quiet: bool):
    """A rich progress bar on stderr (files, rate, ETA, failures) when stderr is a terminal and not quiet."""
    if quiet or not sys.stderr.isatty():
        return None, None
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("study"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("{task.fields[rate]:.1f} files/s"), TimeRemainingColumn(),
                   TextColumn("{task.fields[failed]} failed"), console=console(stderr=True), transient=True)
    task = bar.add_task("study", total=None, rate=0.0, failed=0)
    import time

    start = time.perf_counter()

    def update(done, total, failed, cached):
        elapsed = max(time.perf_counter() - start, 1e-9)
        bar.update(task, completed=done, total=total, failed=failed, rate=(done - cached) / elapsed)

    return bar, update


@takes("rig", "extract", "fit", "envelope", "compare", "dask")
def command(
    sources: List[str] = typer.Argument(..., metavar="SOURCE...",
                                        help="A manifest (.csv or .toml: file, actuator, condition, trial, lo_mm), a "
                                             "directory or a quoted glob of rig recordings."),
    pattern: Optional[str] = typer.Option(None, "--pattern", metavar="PATTERN",
                                          help="Labels from paths of a directory or glob, e.g. "
                                               "'{actuator}/{condition}/{trial}.csv' (default: actuator = file stem)."),
    output: Path = typer.Option(Path("study"), "--output", "-o", metavar="DIR",
                                help="Output directory: study.parquet, study.csv, study.html, study.pdf and the "
                                     "resume cache (.study-cache)."),
    formats: str = typer.Option("parquet,csv,html,pdf", "--format", metavar="FORMATS",
                                help="Outputs, comma-separated: parquet, csv, html, pdf."),
    split_rows: int = o.SplitRowsOption,
    resume: bool = typer.Option(True, "--resume/--no-resume",
                                help="Reuse finished recordings from the cache (keyed by SHA-256 and options)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
    force: bool = typer.Option(False, "--force", help="Replace existing output files."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Import, extract, fit and check every recording of a study, pooled per actuator and condition.

    One process reads every recording once (no per-file start-up), extracts its steady-state points,
    pools the points of each actuator at each condition into one fit (eq 1 and Hill's eq 2 of Klute
    et al. 2002, from merged sufficient statistics), scores it against the envelope and ranks the
    groups. A recording of more than --split-rows rows is extracted range by range (whole trials) and
    reduced into the same result. A failing recording is recorded with its error and the study goes on.
    Finished recordings are cached next to the outputs, keyed by their SHA-256 and the rig and extract
    options, so an interrupted study resumes where it stopped. Exit codes: 0 ok, 1 some recording or group failed,
    2 usage (also --workers/--scheduler without the [dask] extra), 3 bad manifest (before any work),
    5 output not written.
    """
    from actuator_design.work.study.manifest import check_distinct, find_entries

    wanted = _formats(formats)
    sources = [str(p) for p in given.paths(sources)]       # COLUMN=CHANNEL items after --map join it
    options = given.pipeline()
    workers, scheduler = given.dask()
    entries = [entry for source in sources for entry in find_entries(source, pattern)]
    check_distinct(entries)
    from actuator_design.report.study_outputs import check_study_outputs, write_study_outputs
    from actuator_design.work.study.run import run_study

    paths = check_study_outputs(output, wanted, inputs=[e.file for e in entries], force=force)
    bar, update = _progress(quiet or as_json)
    if bar is not None:
        bar.start()
    try:
        result = run_study(entries, options, cache_dir=output / ".study-cache" if resume else None,
                           progress=update, workers=workers, scheduler=scheduler,
                           split_rows=split_rows)
    finally:
        if bar is not None:
            bar.stop()
    command = " ".join(["actuator-design study", *(shlex.quote(str(s)) for s in sources)])
    written = write_study_outputs(result, paths, options.envelope.resolve(), command)
    if as_json:
        emit_json(dict(result.to_dict(), files=[str(p) for p in written]))
    else:
        out = console()
        present(out, result.presentation())
        for path in written:
            out.print(f"wrote {path}", markup=False)
    if not result.ok:
        raise typer.Exit(1)
