"""``actuator-design inspect RIGFILE``: what a rig file holds and how it would be imported."""

from __future__ import annotations

from typing import List

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes
from actuator_design.formatting import fmt, labelled_values_text


@takes("rig")
def command(
    arguments: List[str] = typer.Argument(..., metavar="RIGFILE", help="The rig file to inspect."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Show the detected format, channels with units, sample rate, duration, protocol and the mapping
    that import would apply. Nothing is written; the file is not modified."""
    format = given.reader()
    from actuator_design.errors import UsageError
    from actuator_design.work.rigs import inspect_rig

    paths = given.paths(arguments)
    items = given["map_items"]
    if len(paths) != 1:
        raise UsageError(f"inspect takes one rig file, got {len(paths)}: "
                         f"{', '.join(str(p) for p in paths) or 'none'}")
    rig_profile = given.profile()
    info = inspect_rig(paths[0], format=format, mapping=items or None, profile=rig_profile)
    if as_json:
        emit_json({"inspect": info})
        return
    _print_human(info)


def _print_human(info: dict) -> None:
    from rich.markup import escape
    from rich.table import Table

    out = console()
    rate = info["sample_rate_hz"]
    out.print(f"[bold]{escape(info['source'])}[/bold]: format {info['format']} (reader v{info['reader_version']}), "
              f"{info['size_bytes']} bytes, sha256 {info['sha256'][:16]}…")
    out.print(f"  sample rate: {fmt(rate, 8)} Hz ({info['sample_rate_source'] or 'not given'}); samples: "
              f"{fmt(info['n_samples'])}; duration: {fmt(info['duration_s'], 6)} s; time from "
              f"{info['time_source'] or '—'}")
    mapped = {m["channel"]: m["column"] for m in info["mapping"]}
    channels = Table(title="Channels", title_justify="left")
    for col in ("#", "channel", "unit", "dimension", "kind", "→ column"):
        channels.add_column(escape(col), no_wrap=True)
    for ch in info["channels"]:
        unit = ch["unit"] or "—"
        if ch["unit_problem"]:
            unit += " (unknown)"
        channels.add_row(str(ch["position"]), escape(ch["name"]), escape(unit), ch["dimension"] or "—",
                         ch["kind"], mapped.get(ch["name"], ""))
    out.print(channels)
    if info["mapping"]:
        plan = Table(title="Mapping that import would apply", title_justify="left")
        for col in ("column", "channel", "unit in", "SI", "gear", "zero", "sign", "min", "max", "why"):
            plan.add_column(escape(col), no_wrap=col != "why")
        for m in info["mapping"]:
            rng = info["ranges"].get(m["column"], {})
            plan.add_row(m["column"], escape(m["channel"]), escape(m["unit"] or "—"), m["si_unit"] or "—",
                         fmt(m["gear_ratio"]), fmt(m["zero_offset"]), str(m["sign"]),
                         fmt(rng.get("min")), fmt(rng.get("max")), escape(m["origin"]))
        out.print(plan)
    for column, why in info["unmapped"].items():
        out.print(escape(f"  not mapped: {column} ({why})"))
    if info["protocol"]:
        protocol = Table(title="Protocol", title_justify="left")
        for col in ("wait [s]", "action", "port", "parameters"):
            protocol.add_column(escape(col), no_wrap=col != "parameters")
        for step in info["protocol"]:
            protocol.add_row(fmt(step.get("wait_s")), escape(step.get("action") or ""),
                             escape(step.get("port") or ""),
                             escape(labelled_values_text(step.get("parameter_labels"))
                                    or step.get("parameters") or ""))
        out.print(protocol)
    for note in info["notes"]:
        out.print(escape(f"  note: {note}"))
    for problem in info["problems"]:
        out.print(f"  [bold red]problem:[/bold red] {escape(problem)}")
