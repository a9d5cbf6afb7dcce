"""``actuator-design report INPUT…`` and ``actuator-design demo``: design reports in HTML and PDF."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, emit_json
from actuator_design.cli.option_groups import Given, takes

DEFAULT_DIR = Path("reports")

FormatOption = typer.Option("html,pdf", "--format", metavar="FORMATS",
                            help="Output formats, comma-separated: html, pdf or html,pdf.")
TitleOption = typer.Option(None, "--title", metavar="TEXT", help="Report title (default: from the candidate).")
StrictOption = typer.Option(False, "--strict",
                            help="Exit with code 1 when the verdict is not pass (the report is still written).")


def _command_line(name: str, args: list[str]) -> str:
    return shlex.join(["actuator-design", name, *args])


def _run(inputs: list, out_base: Path, options, *, formats: str, force: bool, command: str,
         label: str = "report") -> dict:
    """Check the destinations, assess, render in memory, then write every file at once."""
    from actuator_design.report.render import check_report_paths, output_paths, parse_formats, write_report

    paths = output_paths(out_base, parse_formats(formats))
    check_report_paths(paths, inputs=inputs, force=force)
    documents, summary = _render(inputs, options, formats=formats, command=command, label=label)
    return summary | {"files": [str(p) for p in write_report(documents, paths)]}


def _render(inputs: list, options, *, formats: str, command: str, label: str = "report"):
    """Assess and render in memory: ``({format: bytes}, summary)``; nothing is written."""
    from actuator_design.domain.assessment_presentation import summary_items
    from actuator_design.domain.presentation import render_text
    from actuator_design.report.render import parse_formats, render_report, report_meta
    from actuator_design.work.pipeline import assess

    wanted = parse_formats(formats)
    meta = report_meta(command)
    assessment = assess(inputs, options)
    documents = render_report(assessment, meta, wanted)
    return documents, {"name": label, "verdict": assessment.verdict, "score": assessment.score.score,
                       "candidate": assessment.candidate.name,
                       "findings": [f.to_dict() for f in assessment.findings], "assessment": assessment.to_dict(),
                       "summary": render_text(summary_items(assessment))}


def _render_demo(inputs: list, options, target_options, **kwargs):
    """One demo variant: its report rendered (VLo its fitted V0) and its assessment against the target
    VLo (``summary["target_assessment"]``, an assessment dict), in one job; nothing is written."""
    from actuator_design.work.pipeline import assess

    documents, summary = _render(inputs, options, **kwargs)
    return documents, summary | {"target_assessment": assess(inputs, target_options).to_dict()}


def _call(job):
    """Render one prepared report job in a worker process: ``(documents, summary, warning notes)``.

    A module-level function, so worker processes can receive it. Workers only render; the parent
    writes, so a worker can never replace a file after the parent was interrupted.
    """
    from actuator_design.warnings_bridge import captured_warnings, warning_notes

    with captured_warnings() as caught:
        documents, summary = job()
    return documents, summary, warning_notes(caught)


def _print(results: list[dict], as_json: bool, finding=None) -> None:
    if as_json:
        doc = {"reports": [{k: v for k, v in r.items() if k != "summary"} for r in results]}
        emit_json(doc | ({"damper_finding": finding.to_dict()} if finding is not None else {}))
        return
    for r in results:
        typer.echo(r["summary"], nl=False)
        for path in r["files"]:
            typer.echo(f"  wrote {path}")
    if finding is not None:
        from actuator_design.cli.common import console
        from actuator_design.cli.present import present

        present(console(), finding.presentation())


def _exit(results: list[dict], strict: bool) -> None:
    if strict and any(r["verdict"] != "pass" for r in results):
        raise typer.Exit(1)


@takes("rig", "extract", "fit", "envelope", "compare")
def command(
    ctx: typer.Context,
    inputs: List[str] = typer.Argument(..., metavar="INPUT...",
                                       help="Rig files or a tidy table (fitted first), a fit JSON, or candidate "
                                            "files (parameters .toml/.json, samples .csv)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="reports/NAME",
                                          help="Output base name; writes NAME.html and NAME.pdf "
                                               "(default: reports/<first input's stem>)."),
    formats: str = FormatOption,
    title: Optional[str] = TitleOption,
    force: bool = typer.Option(False, "--force", help="Replace existing report files."),
    strict: bool = StrictOption,
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Write a design report (self-contained HTML and PDF) for one candidate actuator.

    The same stages and options as `fit` + `check` (load, extract, fit, score), so the report's
    verdict, score and criteria are theirs. Sections: summary (verdict, score, key findings),
    force-length and force-velocity figures after Klute et al. (2002) Figs. 2 and 3 with the power
    curve, tables (parameters against bounds, every criterion, fit quality), data and provenance,
    references, reproducibility. Both files are built in memory and replace existing ones only
    together and only on success. Set SOURCE_DATE_EPOCH for byte-identical reruns. --json prints the
    assessment (and nothing else) on stdout. Exit codes: 0 written, 1 verdict not pass with --strict,
    2 usage, 3 bad input, 4 fit failure, 5 output cannot be written.
    """
    paths = given.paths(inputs)
    options = given.pipeline(title=title)
    base = output
    if base is None:
        from actuator_design.outputs import ensure_output_dir

        base = ensure_output_dir(DEFAULT_DIR) / paths[0].stem
    result = _run(paths, base, options, formats=formats, force=force,
                  command=_command_line("report", _invocation(ctx)))
    _print([result], as_json)
    _exit([result], strict)


def _invocation(ctx: typer.Context) -> list[str]:
    """The run's arguments rebuilt from the parsed options (for the report's reproducibility section):
    the inputs, then every option that shapes the content and differs from its default, by its long
    name (``--force``, ``--json`` and ``--strict`` do not change the report, so reruns stay identical)."""
    args: list[str] = []
    for param in ctx.command.params:
        if param.name in ("force", "as_json", "strict"):
            continue
        value = ctx.params.get(param.name)
        if param.param_type_name == "argument":
            args.extend(str(v) for v in value or ())
            continue
        if value is None or value == param.default or (param.multiple and not value):
            continue
        flag = max(param.opts, key=len)
        if isinstance(value, bool):
            args.append(flag)
        elif param.multiple:
            for item in value:
                args += [flag, str(item)]
        elif isinstance(value, tuple):
            args += [flag, *(f"{v:g}" if isinstance(v, float) else str(v) for v in value)]
        else:
            args += [flag, f"{value:g}" if isinstance(value, float) else str(value)]
    return args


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
    replacing the previous demo reports. Klute's damper finding is then judged both ways: each variant
    against its own VLo (the fitted Hill V0, as in the reports) and every variant against one stated
    target VLo. Exit codes as for `report`.
    """
    from functools import partial

    from actuator_design.outputs import ensure_output_dir
    from actuator_design.report.render import check_report_paths, output_paths, parse_formats, write_report
    from actuator_design.work.demo import TARGET_V_LO_M_S, campaign_options, damper_finding, demo_campaigns
    from actuator_design.work.workers import render_in_workers

    ensure_output_dir(output)
    args = ["-o", str(output), "--format", formats]
    campaigns = demo_campaigns()
    paths = [output_paths(output / c.name, parse_formats(formats)) for c in campaigns]
    for c, destinations in zip(campaigns, paths):
        check_report_paths(destinations, inputs=c.paths, force=True)
    jobs = [partial(_render_demo, list(c.paths), campaign_options(c), campaign_options(c, TARGET_V_LO_M_S),
                    formats=formats, command=_command_line("demo", args), label=c.name) for c in campaigns]
    rendered = render_in_workers(_call, jobs)
    targets = [summary.pop("target_assessment") for _, summary in rendered]
    results = [summary | {"files": [str(p) for p in write_report(documents, destinations)]}
               for (documents, summary), destinations in zip(rendered, paths)]
    finding = damper_finding([r["assessment"] for r in results], targets)
    _print(results, as_json, finding)
    _exit(results, strict)
