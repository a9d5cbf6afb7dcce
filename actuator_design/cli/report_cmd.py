"""``actuator-design report INPUT…`` and ``actuator-design demo``: design reports in HTML and PDF."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, LiteratureOption, emit_json

DEFAULT_DIR = Path("reports")

FormatOption = typer.Option("html,pdf", "--format", metavar="FORMATS",
                            help="Comma-separated: html, pdf or html,pdf.")
TitleOption = typer.Option(None, "--title", metavar="TEXT", help="Report title (default: from the candidate).")
EnvelopeOption = typer.Option("klute2002", "--envelope", metavar="NAME",
                              help="klute2002 (published eq 3, erratum applied) or all-rows.")
RowsOption = typer.Option(None, "--rows", metavar="IDS",
                          help="Derive the envelope from these literature rows (comma-separated ids, "
                               "e.g. t1-rat1,t2-rat1); overrides --envelope.")
BoundsOption = typer.Option("none", "--bounds", metavar="ENVELOPE",
                            help="Bounds for fitting bench data: none (default: let the data speak) or "
                                 "klute2002.")
StrictOption = typer.Option(False, "--strict",
                            help="Exit with code 1 when the verdict is not pass (the report is still written).")


def _command_line(name: str, args: list[str]) -> str:
    return shlex.join(["actuator-design", name, *args])


def _run(inputs: list[Path], out_base: Path, *, formats: str, force: bool, **job) -> dict:
    """Check the destinations, assess, render in memory, then write every file at once."""
    from actuator_design.report.render import check_report_paths, output_paths, parse_formats, write_report

    paths = output_paths(out_base, parse_formats(formats))
    check_report_paths(paths, inputs=inputs, force=force)
    documents, summary = _render(inputs, formats=formats, **job)
    return summary | {"files": [str(p) for p in write_report(documents, paths)]}


def _render(inputs: list[Path], *, formats: str, title: Optional[str], envelope: str,
            rows: Optional[List[str]], bounds: str, literature, command: str,
            lo_m: Optional[float] = None, f0_n: Optional[float] = None, v_lo_m_s: Optional[float] = None,
            name: Optional[str] = None, display_names: dict | None = None, label: str = "report"):
    """Assess and render in memory: ``({format: bytes}, summary)``; nothing is written."""
    from actuator_design.cli.common import split_list
    from actuator_design.report.render import parse_formats, render_report, report_meta
    from actuator_design.work.pipeline import PipelineOptions, assess

    wanted = parse_formats(formats)
    meta = report_meta(command)
    options = PipelineOptions(envelope=envelope, rows=tuple(split_list(rows)) if rows else None,
                              literature=tuple(literature or ()),
                              bounds=None if bounds.strip().lower() == "none" else bounds,
                              lo_m=lo_m, f0_n=f0_n, v_lo_m_s=v_lo_m_s, name=name, title=title, display_names=display_names or {})
    assessment = assess(inputs, options)
    documents = render_report(assessment, meta, wanted)
    return documents, {"name": label, "verdict": assessment.verdict, "score": assessment.score.score,
                       "candidate": assessment.candidate.name,
                       "findings": [f.to_dict() for f in assessment.findings]}


def _call(job):
    """Render one prepared report job in a worker process: ``(documents, summary, warning notes)``.

    A module-level function, so worker processes can receive it. Workers only render; the parent
    writes, so a worker can never replace a file after the parent was interrupted.
    """
    from actuator_design.warnings_bridge import captured_warnings, warning_notes

    with captured_warnings() as caught:
        documents, summary = job()
    return documents, summary, warning_notes(caught)


def _print(results: list[dict], as_json: bool) -> None:
    if as_json:
        emit_json({"reports": results})
        return
    for r in results:
        typer.echo(f"{r['candidate']}: {r['verdict'].upper()} (score {r['score']:g} / 100)")
        for f in r["findings"]:
            typer.echo(f"  - {f['status']}: {f['text']}")
        for path in r["files"]:
            typer.echo(f"  wrote {path}")


def _exit(results: list[dict], strict: bool) -> None:
    if strict and any(r["verdict"] != "pass" for r in results):
        raise typer.Exit(1)


def command(
    inputs: List[Path] = typer.Argument(..., metavar="INPUT...",
                                        help="Rig files or a tidy table (fitted first), a fit JSON, or candidate "
                                             "files (parameters .toml/.json, samples .csv)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="reports/NAME",
                                          help="Output base name; writes NAME.html and NAME.pdf "
                                               "(default: reports/<first input's stem>)."),
    formats: str = FormatOption,
    title: Optional[str] = TitleOption,
    envelope: str = EnvelopeOption,
    rows: Optional[List[str]] = RowsOption,
    bounds: str = BoundsOption,
    lo: Optional[float] = typer.Option(None, "--lo", metavar="MM",
                                       help="Optimal length Lo [mm] for fitting bench data; default: the vertex "
                                            "of the fitted quadratic (needed when force rises monotonically)."),
    f0: Optional[float] = typer.Option(None, "--f0", metavar="N", help="FLo [N] for fitting; default: fitted."),
    v_lo: Optional[float] = typer.Option(None, "--v-lo", metavar="MM_S",
                                         help="VLo [mm/s] for b_rel = b/VLo; default: the fitted V0."),
    literature: Optional[List[Path]] = LiteratureOption,
    force: bool = typer.Option(False, "--force", help="Replace existing report files."),
    strict: bool = StrictOption,
    as_json: bool = JsonOption,
) -> None:
    """Write a design report (self-contained HTML and PDF) for one candidate actuator.

    Sections: summary (verdict, score, key findings), force-length and force-velocity figures after
    Klute et al. (2002) Figs. 2 and 3 with the power curve, tables (parameters against bounds, every
    criterion, fit quality), data and provenance, references, reproducibility. Both files are built
    in memory and replace existing ones only together and only on success. Set SOURCE_DATE_EPOCH
    for byte-identical reruns. Exit codes: 0 written, 1 verdict not pass with --strict, 2 usage,
    3 bad input, 4 fit failure, 5 output cannot be written.
    """
    args = [str(p) for p in inputs]
    if output is not None:
        args += ["-o", str(output)]
    args += ["--format", formats, "--envelope", envelope]
    for item in rows or ():
        args += ["--rows", item]
    for item in literature or ():
        args += ["--literature", str(item)]
    if bounds != "none":
        args += ["--bounds", bounds]
    from actuator_design.errors import UsageError

    for flag, value in (("--lo", lo), ("--f0", f0), ("--v-lo", v_lo)):
        if value is not None:
            if not value > 0:
                raise UsageError(f"{flag} must be a positive number, not {value:g}")
            args += [flag, f"{value:g}"]
    if title is not None:
        args += ["--title", title]
    base = output
    if base is None:
        from actuator_design.outputs import ensure_output_dir

        base = ensure_output_dir(DEFAULT_DIR) / inputs[0].stem
    result = _run(list(inputs), base, formats=formats, title=title, envelope=envelope, rows=rows,
                  bounds=bounds, literature=literature, force=force, command=_command_line("report", args),
                  lo_m=None if lo is None else lo / 1e3, f0_n=f0, v_lo_m_s=None if v_lo is None else v_lo / 1e3)
    _print([result], as_json)
    _exit([result], strict)


def demo(
    output: Path = typer.Option(DEFAULT_DIR, "--output", "-o", metavar="DIR",
                                help="Directory for the reports (created if missing)."),
    formats: str = FormatOption,
    strict: bool = StrictOption,
    as_json: bool = JsonOption,
) -> None:
    """Run the whole chain on the bundled example campaign (data/bench/) and write its reports.

    The campaign is a synthetic McKibben muscle bench test, bare and with a parallel fixed-orifice
    damper (see data/README.md). One report per variant is written into DIR (default reports/),
    replacing the previous demo reports. Exit codes as for `report`.
    """
    from functools import partial

    from actuator_design.outputs import ensure_output_dir
    from actuator_design.report.render import check_report_paths, output_paths, parse_formats, write_report
    from actuator_design.work.demo import demo_campaigns
    from actuator_design.work.workers import render_in_workers

    ensure_output_dir(output)
    args = ["-o", str(output), "--format", formats]
    campaigns = demo_campaigns()
    paths = [output_paths(output / c.name, parse_formats(formats)) for c in campaigns]
    for c, destinations in zip(campaigns, paths):
        check_report_paths(destinations, inputs=c.paths, force=True)
    jobs = [partial(_render, list(c.paths), formats=formats, title=c.title, envelope="klute2002",
                    rows=None, bounds="none", literature=None, command=_command_line("demo", args),
                    lo_m=c.lo_m, name=c.label, display_names=c.display_names, label=c.name)
            for c in campaigns]
    rendered = render_in_workers(_call, jobs)
    results = [summary | {"files": [str(p) for p in write_report(documents, destinations)]}
               for (documents, summary), destinations in zip(rendered, paths)]
    _print(results, as_json)
    _exit(results, strict)
