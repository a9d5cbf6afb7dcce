"""``actuator-design fit DATA``: fit eq (1) and/or Hill's eq (2) to a tidy bench table or rig file."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.rig_options import (
    FormatOption, MapOption, ProfileOption, SheetOption, profile_with_sheet,
)
from actuator_design.formatting import activation_text, fmt

LAWS = ("force-length", "force-velocity", "both")


def command(
    data: List[Path] = typer.Argument(..., metavar="DATA...",
                                      help="Tidy tables of points (CSV or parquet, headers like 'length [mm]', "
                                           "'force [N]', 'velocity [mm/s]', optional 'activation [kPa]', "
                                           "'trial') or rig recordings (any file `import` reads); "
                                           "recordings are extracted to steady-state points first."),
    law: str = typer.Option("both", "--law", metavar="LAW",
                            help="force-length, force-velocity or both (fit every law the table has rows for)."),
    lo: Optional[float] = typer.Option(None, "--lo", metavar="MM",
                                       help="Optimal length Lo [mm]; default: the vertex of the fitted quadratic."),
    f0: Optional[float] = typer.Option(None, "--f0", metavar="N",
                                       help="FLo / F0 [N] at the maximal activation; default: fitted."),
    v_lo: Optional[float] = typer.Option(None, "--v-lo", metavar="MM_S",
                                         help="VLo [mm/s] for b_rel = b/VLo; default: VLo = fitted V0 "
                                              "(then b_rel equals a_rel by construction)."),
    bounds: str = typer.Option("none", "--bounds", metavar="ENVELOPE",
                               help="none or an envelope name (klute2002: eq 3, erratum applied), "
                                    "applied at the maximal activation."),
    isometric_below: float = typer.Option(0.1, "--isometric-below", metavar="MM_S",
                                          help="Rows with |velocity| up to this are isometric."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FIT.json",
                                          help="Write the fit as JSON (loadable by `check`)."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    format: Optional[str] = FormatOption,
    map_items: Optional[List[str]] = MapOption,
    profile: Optional[Path] = ProfileOption,
    sheet: Optional[str] = SheetOption,
    as_json: bool = JsonOption,
) -> None:
    """Fit the force-length law (eq 1) and Hill's force-velocity law (eq 2) to bench data.

    The laws are those of Klute, Czerniecki & Hannaford (2002); fits are convex, from sufficient
    statistics, with the force-velocity fit refined to the force residual.

    A single tidy table of points is streamed in chunks straight to the sufficient statistics. Rig
    recordings (tables with a time column) and several files go through the same chain as `report`:
    each file is read, its trials' steady-state points are extracted (isometric plateaus with passive
    force subtracted, quick-release velocities; see `extract`), and all points are fitted together;
    the JSON then lists every point with its file, trial, protocol and window under "points".

    Rows: force-length uses isometric rows (no velocity column, or |velocity| <= --isometric-below);
    force-velocity uses rows with a velocity (V >= 0 for Hill's law, isometric rows anchoring F0;
    V < 0 for the eccentric asymptote), leaving out isometric rows farther than 2 % from Lo. With an
    activation column each level is fitted and the highest counts as maximal; --f0, --v-lo and
    --bounds apply to that level. Exit codes: 0 ok, 3 bad input, 4 fit failure, 5 output not written.
    """
    from actuator_design.errors import UsageError
    from actuator_design.outputs import check_output_path, write_text_atomic

    if law not in LAWS:
        raise UsageError(f"--law must be one of {', '.join(LAWS)}, not {law!r}")
    for name, value in (("--lo", lo), ("--f0", f0), ("--v-lo", v_lo)):
        if value is not None and not value > 0:
            raise UsageError(f"{name} must be a positive number, not {value:g}")
    if not isometric_below >= 0:
        raise UsageError(f"--isometric-below must be >= 0 mm/s, not {isometric_below:g}")
    if output is not None:
        check_output_path(output, inputs=data, force=force)

    import json

    from actuator_design.work.fitting.table import fit_table
    from actuator_design.work.rigs import iter_bench_arrays

    mapping = map_items or None
    rig_profile = profile_with_sheet(profile, sheet)
    fit_bounds = None if bounds.strip().lower() == "none" else bounds
    lo_m = None if lo is None else lo / 1e3
    v_lo_m_s = None if v_lo is None else v_lo / 1e3
    points = None
    first = iter_bench_arrays(data[0], format=format, mapping=mapping, profile=rig_profile)
    head = next(iter(first), None)
    if len(data) == 1 and head is not None and "time" not in head.columns:
        chunks = _chain(head, first)
        from actuator_design.work.rigs.mapping import nominal_levels

        report = fit_table(chunks, law=law, lo=lo_m, f0=f0, v_lo=v_lo_m_s, bounds=fit_bounds,
                           isometric_velocity=isometric_below / 1e3, source=str(data[0]),
                           levels=nominal_levels(rig_profile) if rig_profile is not None else None)
    else:
        from actuator_design.work.pipeline import PipelineOptions, fit_bench

        options = PipelineOptions(bounds=fit_bounds, lo_m=lo_m, f0_n=f0, v_lo_m_s=v_lo_m_s, law=law,
                                  rig_format=format, rig_mapping=mapping, rig_profile=rig_profile)
        bench = fit_bench(list(data), options)
        report, points = bench.fit, bench.points
        if bench.notes:
            from dataclasses import replace

            report = replace(report, notes=tuple(report.notes) + tuple(bench.notes))
    doc = report.to_dict()
    if points is not None:
        doc["points"] = [p.to_dict() for p in points]
    if output is not None:
        write_text_atomic(output, json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    if as_json:
        emit_json(doc)
        return
    _print_human(doc, output)


def _chain(head, rest):
    """Yield ``head`` and then the remaining chunks of the same iterator."""
    yield head
    yield from rest


def _print_human(doc: dict, output: Optional[Path]) -> None:
    from rich.markup import escape
    from rich.table import Table

    out = console()
    fl, fv = doc["force_length"], doc["force_velocity"]
    unit = None if doc["activation"] is None else doc["activation"]["unit"]
    if fl is not None:
        table = Table(title="Force-length, eq (1)" + _level(fl, unit))
        for column in ("k1", "k2", "k3", "Lo [mm]", "FLo [N]", "RMS [N]", "R²", "n", "status"):
            table.add_column(escape(column))
        table.add_row(fmt(fl["k1"]), fmt(fl["k2"]), fmt(fl["k3"]), f"{fmt(fl['lo_mm'])} ({fl['lo_source']})",
                      f"{fmt(fl['f0_n'])} ({fl['f0_source']})", fmt(fl["rms_n"]), fmt(fl["r2"], 6),
                      str(fl["n"]), fl["status"])
        out.print(table)
        _print_extras(out, fl)
    if fv is not None:
        table = Table(title="Force-velocity, Hill eq (2)" + _level(fv, unit))
        for column in ("solution", "a_rel", "b_rel", "F0 [N]", "V0 [mm/s]", "b [mm/s]", "RMS [N]"):
            table.add_column(escape(column))
        for name in ("algebraic", "refined"):
            s = fv[name]
            table.add_row(name, fmt(s["a_rel"]), fmt(s["b_rel"]), fmt(s["f0_n"]), fmt(s["v0_mm_s"]),
                          fmt(s["b_mm_s"]), fmt(s["rms_n"]))
        out.print(table)
        out.print(f"R² {fmt(fv['r2'], 6)}, n {fv['n']}, b_rel against "
                  f"{'the given VLo' if fv['b_rel_reference'] == 'v_lo' else 'V0 (equals a_rel by construction)'}")
        if fv["eccentric"] is not None:
            e = fv["eccentric"]
            out.print(f"Eccentric asymptote {fmt(e['asymptote'])} F0 (95% {fmt(e['ci95'][0])}–{fmt(e['ci95'][1])}, "
                      f"n {e['n']}, slope ratio {fmt(e['slope_ratio'])} held fixed)")
        _print_extras(out, fv)
    if doc["activation"] is not None:
        out.print(escape(_levels_line(doc["activation"]["levels"], unit)))
    for note in doc["notes"]:
        out.print(f"note: {escape(note)}")
    if doc.get("points") is not None:
        out.print(f"{len(doc['points'])} extracted points fitted (listed with --json or in -o FIT.json)")
    if output is not None:
        out.print(f"wrote {output}")


def _levels_line(levels: list, unit: str | None) -> str:
    """``Activation levels: 200 kPa (force-length n 5; force-velocity not fitted), ...``."""
    parts = []
    for level in levels:
        fits = [f"{name} n {level[key]['n']}" if level[key] is not None else f"{name} not fitted"
                for key, name in (("force_length", "force-length"), ("force_velocity", "force-velocity"))]
        parts.append(f"{activation_text(level['activation'], unit)} ({'; '.join(fits)})")
    return f"Activation levels ({len(levels)}): " + ", ".join(parts)


def _level(fit: dict, unit: str | None) -> str:
    return "" if fit.get("activation") is None else f" at activation {activation_text(fit['activation'], unit)}"


def _print_extras(out, fit: dict) -> None:
    from rich.markup import escape

    if fit["active_bounds"]:
        active = ", ".join(f"{b['param']} {b['side']} {fmt(b['bound'])}" for b in fit["active_bounds"])
        out.print(f"active bounds: {active}")
    if fit["ci95"]:
        out.print("95% intervals: " + ", ".join(f"{p} \\[{fmt(lo)}, {fmt(hi)}]" for p, (lo, hi) in fit["ci95"].items()))
    for finding in fit.get("findings") or ():
        out.print(f"[bold]finding:[/] {escape(finding)}")
    for warning in fit["warnings"]:
        out.print(f"[bold yellow]warning:[/] {escape(warning)}")
    for note in fit["notes"]:
        out.print(f"note: {escape(note)}")
