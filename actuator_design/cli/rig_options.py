"""Options shared by the rig commands: channel mapping, rig profile, worksheet (stdlib + typer).

The whole option vocabulary, the reader included, is in :mod:`actuator_design.cli.options`.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Optional

import typer

MapOption = typer.Option(
    None, "--map", "-m", metavar="COLUMN=CHANNEL",
    help="Map a rig channel to a tidy column (time, length, force, velocity, activation, stim, trial); "
         "a unit may follow in brackets: force=Load[kN]. Several items may follow one --map: "
         "--map length=AI0 force=AI1 activation=Pressure.")
ProfileOption = typer.Option(
    None, "--profile", "-p", metavar="FILE",
    help="TOML rig profile: channels, units, sign convention, gear ratios, zero offsets.")
SheetOption = typer.Option(
    None, "--sheet", metavar="NAME",
    help="Worksheet of an xlsx workbook to read (default: the first); overrides the profile's sheet.")

_MAP_ITEM = re.compile(r"^[A-Za-z_]+=.+")


def profile_with_sheet(profile: Optional[Path], sheet: Optional[str]):
    """The rig profile to apply: ``profile`` (a TOML path or None) as given, or with ``sheet`` set.

    Raises
    ------
    UsageError
        ``sheet`` is blank.
    """
    if sheet is None:
        return profile
    from actuator_design.errors import UsageError

    if not sheet.strip():
        raise UsageError("--sheet needs the name of a worksheet")
    from actuator_design.work.rigs.mapping import coerce_profile

    return coerce_profile(profile).model_copy(update={"sheet": sheet})


def split_paths_and_map(arguments: List[str], map_items: Optional[List[str]]) -> tuple[list[Path], list[str]]:
    """Separate rig files from ``COLUMN=CHANNEL`` items that followed a ``--map`` on the command line.

    ``--map length=AI0 force=AI1`` leaves ``force=AI1`` among the positional arguments; an argument that
    looks like ``COLUMN=CHANNEL`` and is not an existing file is taken as a mapping item.
    """
    paths, items = [], list(map_items or [])
    for argument in arguments:
        if _MAP_ITEM.match(argument) and not Path(argument).exists():
            items.append(argument)
        else:
            paths.append(Path(argument))
    return paths, items
