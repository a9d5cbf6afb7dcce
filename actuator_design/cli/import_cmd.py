"""``actuator-design import RIGFILE... -o OUT``: rig files to one tidy bench table (parquet or CSV)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes


@takes("rig")
def command(
    arguments: List[str] = typer.Argument(..., metavar="RIGFILE...",
                                          help="Rig files; several become trials 1, 2, ... of one table."),
    output: Path = typer.Option(..., "--output", "-o", metavar="OUT",
                                help="Tidy table to write: OUT.parquet or OUT.csv."),
    save_profile: Optional[Path] = typer.Option(
        None, "--save-profile", metavar="FILE",
        help="Also write the mapping that was applied as a TOML rig profile, for reuse with --profile."),
    force: bool = typer.Option(False, "--force", help="Replace existing output files."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Import rig data into one validated tidy table in SI units (time s, length m, force N, velocity m/s,
    activation in the SI unit of its kind), with provenance metadata. Inputs are never modified or
    overwritten; outputs are written atomically."""
    format = given.reader()
    from actuator_design.errors import UsageError
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.rigs.bench import import_to_file
    from actuator_design.work.rigs.mapping import profile_to_toml

    paths = given.paths(arguments)
    items = given["map_items"]
    if not paths:
        raise UsageError("give at least one rig file to import")
    if save_profile is not None:
        inputs = paths + ([given["profile"]] if given["profile"] else []) + [output]
        check_output_path(save_profile, inputs=inputs, force=force)
    rig_profile = given.profile()
    result = import_to_file(paths, output, format=format, mapping=items or None, profile=rig_profile,
                            force=force)
    if save_profile is not None:
        write_text_atomic(save_profile, profile_to_toml(result["plans"][0].to_profile()))
    summary = {"output": result["output"], "rows": result["rows"], "columns": result["columns"],
               "inputs": [str(p) for p in paths], "profile_saved": None if save_profile is None
               else str(save_profile),
               "mapping": [[c.to_dict() for c in plan.columns] for plan in result["plans"]],
               "metadata": result["metadata"]}
    if as_json:
        emit_json({"import": summary})
        return
    from rich.markup import escape

    out = console()
    out.print(escape(f"wrote {result['rows']} rows × {len(result['columns'])} columns "
                     f"({', '.join(result['columns'])}) to {result['output']}"))
    for path, plan in zip(paths, result["plans"]):
        mapped = ", ".join(f"{c.column}←{c.channel}" + (f" [{c.unit_text}]" if c.unit_text else "")
                           for c in plan.columns)
        out.print(escape(f"  {path.name}: {mapped}"))
        for note in plan.notes:
            out.print(escape(f"    note: {note}"))
    if save_profile is not None:
        out.print(escape(f"  profile saved to {save_profile}"))
