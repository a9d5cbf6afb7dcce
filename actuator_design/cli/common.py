"""Options and output helpers shared by the command modules (kept light: stdlib and typer only)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, List, Optional

import typer

SCHEMA_VERSION = 1


def finite_values(callback=None):
    """A parameter callback that refuses ``nan`` and ``inf`` in a float value (or a tuple or list of
    them) as a usage error (exit code 2), then calls ``callback``; put on every option and argument by
    :mod:`actuator_design.cli.main`, so no command has to check it."""

    def check(ctx, param, value):
        values = value if isinstance(value, (tuple, list)) else (value,)
        for item in values:
            if isinstance(item, float) and not math.isfinite(item):
                raise typer.BadParameter(f"{item!r} is not a finite number", ctx=ctx, param=param)
        return callback(ctx, param, value) if callback is not None else value

    return check

LiteratureOption = typer.Option(
    None, "--literature", metavar="FILE",
    help="Extra literature rows (CSV in the schema of data/README.md); repeat for several files.")
JsonOption = typer.Option(False, "--json", help="Print only JSON on stdout (with schema_version).")


def command_group(help_text: str) -> typer.Typer:
    """A typer sub-app with the project's settings: plain click help (rich's help formatter costs
    ~0.15 s of imports on every ``--help``), no completion, help on no arguments."""
    return typer.Typer(help=help_text, no_args_is_help=True, add_completion=False,
                       rich_markup_mode=None, pretty_exceptions_enable=False)


def emit_json(payload: dict[str, Any]) -> None:
    """Print ``payload`` as JSON on stdout, with ``schema_version`` first."""
    doc = {"schema_version": SCHEMA_VERSION}
    doc.update(payload)
    from actuator_design.terminal import json_text

    sys.stdout.write(json_text(json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False)) + "\n")


def database(literature: Optional[List[Path]]):
    """The shipped literature database extended by the ``--literature`` files."""
    from actuator_design.domain.literature import literature_with

    return literature_with(literature or ())


def console(stderr: bool = False):
    """A rich console (imported lazily), at least 120 columns wide when output is not a terminal, that
    shows control characters of the strings it prints escaped (:func:`actuator_design.terminal.console_class`)."""
    import shutil

    from actuator_design.terminal import console_class, raw_stream

    width = None if sys.stdout.isatty() else max(shutil.get_terminal_size((120, 24)).columns, 120)
    return console_class()(highlight=False, soft_wrap=False, width=width, file=raw_stream(stderr))


def split_list(values: Optional[List[str]]) -> Optional[List[str]]:
    """Flatten ``["a,b", "c"]`` into ``["a", "b", "c"]``; None stays None."""
    if values is None:
        return None
    return [item.strip() for value in values for item in value.split(",") if item.strip()]
