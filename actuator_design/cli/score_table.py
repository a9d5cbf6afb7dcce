"""The criteria table of a :class:`~actuator_design.domain.score.Score` on the terminal, shared by
`check` and `design` (the table itself is :func:`actuator_design.domain.score_presentation.criteria_table`)."""

from __future__ import annotations

from actuator_design.cli.present import STYLE as STATUS_STYLE


def criteria_table(score, title: str, caption: str | None = None):
    """A rich table with one row per criterion: name, status, value, bound, margin, where."""
    from actuator_design.cli.present import rich_table
    from actuator_design.domain.score_presentation import criteria_table as table

    return rich_table(table(score, title, caption))


__all__ = ["STATUS_STYLE", "criteria_table"]
