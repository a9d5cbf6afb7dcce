"""``actuator-design extract``: rig files -> steady-state force-length / force-velocity points."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes
from actuator_design.formatting import activation_text, fmt


@takes("rig", "extract")
def command(
    rigfiles: List[str] = typer.Argument(..., metavar="RIGFILE...", help="Rig files (any format `import` reads)."),
    json_out: bool = JsonOption,
    output: Optional[Path] = typer.Option(
        None, "--output", "-o", metavar="points.csv",
        help="Write the active points as CSV that `fit` reads (units in the column names), and every point "
             "with its diagnostics beside it as points.diagnostics.csv."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    strict: bool = typer.Option(False, "--strict",
                                help="Refuse (exit 3) a point that carries a warning, e.g. an explicit window "
                                     "over an unsteady force."),
    given: Given = None,
) -> None:
    """Extract steady-state points (isometric plateaus, quick-release and ramp velocities) from rig files.

    Trials come from the trial column, the Aurora protocol array or the stim channel; --window overrides.
    Each trial's protocol is decided from evidence: --protocol or the profile, then the recording's
    protocol metadata (DMC Stimulus-Twitch/-Tetanus/-Train, Sine Wave, Ramp), then its signals; the
    evidence is printed under the table. Twitches and tetani give their peak (or plateau) minus the
    pre-stimulus baseline; work loops are recognized and listed as skipped. Each point keeps its file,
    trial, protocol, window and diagnostics (noise, drift, passive force).
    The extraction is the one `fit` and `report` run.
    """
    from actuator_design.csvcells import frame_to_csv
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.bench_fit import extract_points
    from actuator_design.work.extract import diagnostics_frame, points_frame
    from actuator_design.work.extract.passive import passive_statement

    paths = given.paths(rigfiles)
    pipeline = given.pipeline()
    options = replace(pipeline, extract=replace(pipeline.extract, strict=strict))
    sidecar = None if output is None else output.with_name(f"{output.stem}.diagnostics{output.suffix or '.csv'}")
    if output is not None:
        check_output_path(output, inputs=paths, force=force)
        check_output_path(sidecar, inputs=paths, force=force)
    extraction = extract_points(paths, options)
    points = extraction.points
    passive = passive_statement(points, options.extract.subtract_passive)
    if output is not None:
        write_text_atomic(output, frame_to_csv(points_frame(points)))
        write_text_atomic(sidecar, frame_to_csv(diagnostics_frame(points)))
    if json_out:
        emit_json({"sources": [str(p) for p in paths], "protocol": options.extract.protocol, "passive_subtraction": passive,
                   **extraction.to_dict()})
        return
    table, legend = _points_table(points)
    out = console()
    out.print(table)
    for line in legend + [f"passive force: {passive}"] + _levels_lines(points) + _evidence_lines(extraction):
        out.print(line, markup=False)
    if output is not None:
        out.print(f"wrote {output} (the active points, which `fit` reads) and {sidecar} (every point with its "
                  "diagnostics)", markup=False)


def _levels_lines(points) -> list[str]:
    """``activation levels (3): 200 kPa × 5 points, ...`` of the active points that carry an activation."""
    from actuator_design.work.fitting.table import level_summary

    active = [p for p in points if p.role == "active" and p.activation is not None]
    if not active:
        return []
    unit = active[0].activation_unit
    levels = level_summary([p.activation for p in active])
    return [f"activation levels ({len(levels)}): "
            + ", ".join(f"{activation_text(value, unit)} × {count} point(s)" for value, count in levels)]


def _evidence_lines(extraction) -> list[str]:
    """Per trial: what its protocol was decided from, its warnings; then the skipped trials."""
    lines = []
    for p in extraction.points:
        lines.append(f"trial {p.trial}: {p.protocol} from {p.evidence or p.detection}")
        lines.extend(f"  warning: {w}" for w in p.warnings)
    lines.extend(f"skipped: {s.reason}" for s in extraction.skipped)
    return lines


_COLUMNS = (("trial", "left"), ("protocol", "left"), ("role", "left"), ("window\n[s]", "left"),
            ("length\n[mm]", "right"), ("force\n[N]", "right"), ("velocity\n[mm/s]", "right"),
            ("activation", "right"), ("passive\n[N]", "right"), ("noise\n[N]", "right"), ("drift", "right"))


def _points_table(points) -> tuple[object, list[str]]:
    """The rich table of extracted points and the lines under it (which number stands for which file)."""
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    sources = list(dict.fromkeys(p.source for p in points))
    several = len(sources) > 1
    title = f"{len(points)} point(s)" + ("" if several or not sources else f" from {Path(sources[0]).name}")
    table = Table(title=escape(title), box=box.SIMPLE_HEAD, pad_edge=False, collapse_padding=True)
    for name, justify in (("file", "right"),) * several + _COLUMNS:
        table.add_column(escape(name), no_wrap=True, justify=justify)
    for p in points:
        d = p.to_dict()
        diag = d["diagnostics"]
        drift = diag.get("velocity_drift_mm_s")
        drift_text = f"{fmt(drift)} mm/s" if drift is not None else f"{fmt(diag.get('force_drift_n'))} N"
        cells = (str(d["trial"]), d["protocol"], d["role"], f"{d['window_s'][0]:.3f}–{d['window_s'][1]:.3f}",
                 fmt(d["length_mm"], 5), fmt(d["force_n"], 5), fmt(d["velocity_mm_s"], 4),
                 activation_text(d["activation"], d["activation_unit"]), fmt(d["passive_force_n"]),
                 fmt(diag.get("force_noise_n"), 3), drift_text)
        number = (str(sources.index(p.source) + 1),) * several
        table.add_row(*(escape(c) for c in number + cells))
    legend = [f"file {i}: {source}" for i, source in enumerate(sources, start=1)] if several else []
    return table, legend
