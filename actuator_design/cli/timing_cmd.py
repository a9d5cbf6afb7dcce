"""``actuator-design timing``: twitch and tetanus timing of isometric trials (workloopR definitions)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes


def set_points(text: str, option: str) -> tuple[float, ...]:
    """``"10,90"`` -> (10.0, 90.0); each strictly between 0 and 100, else a UsageError naming ``option``."""
    from actuator_design.errors import UsageError

    try:
        values = tuple(float(item) for item in text.split(",") if item.strip())
    except ValueError:
        raise UsageError(f"{option} {text!r} is not a list of numbers; give percentages such as 10,90") from None
    if not values or any(not 0.0 < v < 100.0 for v in values):
        raise UsageError(f"{option} {text!r}: set points must lie strictly between 0 and 100 %; e.g. 10,90")
    return values


@takes("rig")
def command(
    rigfiles: List[str] = typer.Argument(..., metavar="RIGFILE...", help="Rig files with force and stim."),
    rise: str = typer.Option("10,90", "--rise", metavar="P1,P2,...", help="Rising set points [%]."),
    relax: str = typer.Option("90,50", "--relax", metavar="P1,P2,...", help="Relaxing set points [%]."),
    json_out: bool = JsonOption,
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="timing.csv",
                                          help="Write one row per trial and point as CSV."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    given: Given = None,
) -> None:
    """Time each twitch or tetanus: stimulus, peak, rising and relaxing set points (workloopR's definitions).

    Times are on the recording's clock (first sample at 0 s) and on workloopR's, which counts samples
    from 1 (one sample later). A tetanus also gets its relaxation after the stimulus ends.
    """
    format = given.reader()
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.physiology import isometric_timing

    rise_points, relax_points = set_points(rise, "--rise"), set_points(relax, "--relax")
    paths = given.paths(rigfiles)
    items = given["map_items"]
    if output is not None:
        check_output_path(output, inputs=paths, force=force)
    result = isometric_timing(paths, rise_points, relax_points, format=format, mapping=items or None,
                              profile=given.profile())
    if output is not None:
        write_text_atomic(output, result.to_frame().to_csv(index=False, lineterminator="\n"))
    if json_out:
        payload = result.to_dict()
        payload.pop("schema_version")
        emit_json(payload)
        return
    _print(result)
    if output is not None:
        console().print(f"wrote {output}", markup=False)


def _print(result) -> None:
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    from actuator_design.domain.physiology.timing import interval_label

    out = console()
    for t in result.trials:
        out.print(f"{t.source}, trial {t.to_dict()['trial']} ({t.type}, {t.rate_hz:g} Hz)", markup=False)
        table = Table(box=box.SIMPLE_HEAD)
        for name in ("point", "time\n[s]", "workloopR time\n[s]", "force\n[mN]"):
            table.add_column(escape(name), justify="left" if name == "point" else "right")
        for p in t.points:
            table.add_row(escape(p.label), f"{p.time_s:.4f}", f"{p.time_workloopr_s:.4f}", f"{p.force_n * 1e3:.4f}")
        out.print(table)
        for name, value in t.intervals_s.items():
            out.print(f"  {interval_label(name)}: {value * 1e3:.2f} ms", markup=False)
    out.print("clock: first sample at 0 s; workloopR counts samples from 1 (one sample later)", markup=False)
