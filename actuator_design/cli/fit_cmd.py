"""``actuator-design fit DATA``: fit eq (1) and/or Hill's eq (2) to a tidy bench table or rig file."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli import options as o
from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.formatting import activation_text, fmt


def command(
    data: List[str] = typer.Argument(..., metavar="DATA...",
                                     help="Tidy tables of points (CSV or parquet, headers like 'length [mm]', "
                                          "'force [N]', 'velocity [mm/s]', optional 'activation [kPa]', "
                                          "'trial') or rig recordings (any file `import` reads); "
                                          "recordings are extracted to steady-state points first."),
    law: str = o.LawOption,
    lo: Optional[float] = o.LoOption,
    f0: Optional[float] = o.F0Option,
    v_lo: Optional[float] = o.VLoOption,
    bounds: str = o.BoundsOption,
    isometric_below: float = o.IsometricBelowOption,
    protocol: str = o.ProtocolOption,
    window: Optional[List[str]] = o.WindowOption,
    at_length: Optional[float] = o.AtLengthOption,
    reader: Optional[str] = o.ReaderOption,
    old_format: Optional[str] = o.OldReaderOption,
    map_items: Optional[List[str]] = o.MapOption,
    profile: Optional[Path] = o.ProfileOption,
    sheet: Optional[str] = o.SheetOption,
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FIT.json",
                                          help="Write the fit as JSON (loadable by `check` and `report`)."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    as_json: bool = JsonOption,
) -> None:
    """Fit the force-length law (eq 1) and Hill's force-velocity law (eq 2) to bench data.

    The laws are those of Klute, Czerniecki & Hannaford (2002); fits are convex, from sufficient
    statistics, with the force-velocity fit refined to the force residual.

    The same stages as `report` (load, extract, fit): a table of points is streamed in chunks
    straight to the sufficient statistics; a rig recording (a table with a time column) has its
    trials' steady-state points extracted first (isometric plateaus with passive force subtracted,
    quick-release velocities; see `extract`); all rows of all files are fitted together. The fit
    owns its points: the JSON lists them under "points", with the measured force-velocity samples
    the comparator scores, so `check FIT.json` gives the verdict `report` gives.

    Rows: force-length uses isometric rows (no velocity column, or |velocity| <= --isometric-below);
    force-velocity uses rows with a velocity (V >= 0 for Hill's law, isometric rows anchoring F0;
    V < 0 for the eccentric asymptote), leaving out isometric rows farther than 2 % from Lo. With an
    activation column each level is fitted and the highest counts as maximal; --f0, --v-lo and
    --bounds apply to that level. When Hill's law cannot be fitted with --law both, the force-length
    fit is kept and a note says why. Exit codes: 0 ok, 2 usage, 3 bad input, 4 fit failure,
    5 output not written.
    """
    from actuator_design.cli.rig_options import split_paths_and_map
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.options import PipelineOptions

    paths, items = split_paths_and_map(data, map_items)
    options = PipelineOptions(rig=o.rig_options(o.reader_name(reader, old_format), items, profile, sheet),
                              extract=o.extract_options(protocol, window, at_length),
                              fit=o.fit_options(law, lo, f0, v_lo, bounds, isometric_below))
    if output is not None:
        check_output_path(output, inputs=paths, force=force)

    import json

    from actuator_design.work.bench_fit import fit_bench

    doc = fit_bench(paths, options).fit.to_dict()
    if output is not None:
        write_text_atomic(output, json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    if as_json:
        emit_json(doc)
        return
    _print_human(doc, output)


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
        levels = ", ".join(activation_text(level["activation"], unit) for level in doc["activation"]["levels"])
        out.print(f"Activation levels fitted: {levels}")
    for note in doc["notes"]:
        out.print(f"note: {escape(note)}")
    if doc.get("points") is not None:
        out.print(f"{len(doc['points'])} extracted points fitted (listed with --json or in -o FIT.json)")
    if output is not None:
        out.print(f"wrote {output}")


def _level(fit: dict, unit: str | None) -> str:
    return "" if fit.get("activation") is None else f" at activation {activation_text(fit['activation'], unit)}"


def _print_extras(out, fit: dict) -> None:
    from rich.markup import escape

    if fit["active_bounds"]:
        active = ", ".join(f"{b['param']} {b['side']} {fmt(b['bound'])}" for b in fit["active_bounds"])
        out.print(f"active bounds: {active}")
    if fit["ci95"]:
        out.print("95% intervals: " + ", ".join(f"{p} \\[{fmt(lo)}, {fmt(hi)}]" for p, (lo, hi) in fit["ci95"].items()))
    for warning in fit["warnings"]:
        out.print(f"[bold yellow]warning:[/] {escape(warning)}")
    for note in fit["notes"]:
        out.print(f"note: {escape(note)}")
