"""Print presentation items (:mod:`actuator_design.domain.presentation`) on the terminal with rich.

The one place where results reach the terminal as tables: every cell and line is printed as text,
never as rich markup, so brackets and markup-like strings from input files stay literal, and its
control characters are shown escaped (:func:`actuator_design.terminal.escape_controls`).
"""

from __future__ import annotations

#: Rich style of each status.
STYLE = {"pass": "green", "fail": "bold red", "not assessed": "yellow", "incomplete": "bold yellow",
         "warning": "bold yellow", "note": ""}


def _text(value, style: str = ""):
    """A rich Text of ``value`` with control characters escaped (lines kept)."""
    from rich.text import Text

    from actuator_design.terminal import escape_controls

    return Text(escape_controls(str(value), keep_lines=True), style=style)


def rich_table(item):
    """A :class:`~actuator_design.domain.presentation.Table` as a rich table (cells as plain text)."""
    from rich.table import Table

    grid = Table(title=_text(item.title), title_justify="left",
                 caption=_text(item.caption) if item.caption else None, caption_justify="left")
    for i, column in enumerate(item.columns):
        grid.add_column(_text(column), no_wrap=i == item.status_column or i == 0)
    for row in item.rows:
        grid.add_row(*(_text(cell, STYLE.get(str(cell), "") if i == item.status_column else "")
                       for i, cell in enumerate(row)))
    return grid


def present(console, items) -> None:
    """Print ``items`` on a rich ``console``: tables as rich tables, lines as plain text."""
    from actuator_design.domain.presentation import Table

    for item in items:
        if isinstance(item, Table):
            console.print(rich_table(item))
        elif item.status == "warning":
            console.print(_text("warning: ", STYLE["warning"]) + _text(item.text))
        else:
            console.print(_text(item.text, STYLE.get(item.status or "", "")))


__all__ = ["present", "rich_table", "STYLE"]
