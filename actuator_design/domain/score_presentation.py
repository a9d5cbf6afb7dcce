"""What a :class:`~actuator_design.domain.score.Score` shows: the criteria table, failures, what could
not be assessed, per-group status and the verdict; the same for ``check``, ``design``, ``report()`` and
``_repr_html_()`` (see :mod:`actuator_design.domain.presentation`)."""

from __future__ import annotations

from actuator_design.domain.presentation import Line, Table
from actuator_design.formatting import fmt


def bound_text(bound) -> str:
    """A criterion's bound for a table cell: ``[min, max]``, a single value, or ``—``."""
    if bound is None:
        return "—"
    if isinstance(bound, (tuple, list)):
        return f"[{fmt(float(bound[0]))}, {fmt(float(bound[1]))}]"
    return fmt(float(bound))


def criteria_table(score, title: str, caption: str | None = None) -> Table:
    """One row per criterion: name, status, value, bound, margin, where."""
    rows = tuple((c.name, c.status, fmt(c.value), bound_text(c.bound),
                  "—" if c.margin is None else f"{fmt(float(c.margin), 3)} {c.unit}".strip(), c.where or "—")
                 for c in score.criteria)
    return Table(title, ("criterion", "result", "value", "bound", "margin", "where"), rows, caption=caption,
                 status_column=1)


def _missing_parts(score) -> list[str]:
    return [p for p in ("force_length", "force_velocity")
            if score.group(p) and all(c.passed is None for c in score.group(p))]


def score_items(score, rank: int | None = None) -> tuple:
    """The presentation items of a score (``rank``: its place among several candidates)."""
    title = f"{score.candidate}" + (f"  (rank {rank})" if rank else "")
    items: list = [criteria_table(score, title, ", ".join(score.sources) or None)]
    items += [Line(f"  ✗ {c.name}: {c.message}", "fail") for c in score.failures]
    missing = _missing_parts(score)
    items += [Line(f"  ? {part}: not assessed (the candidate has no {part.replace('_', '-')} part)",
                   "not assessed") for part in missing]
    items += [Line(f"  ? {c.name}: {c.message}", "not assessed") for c in score.not_assessed if c.part not in missing]
    items += [Line(f"  note: {note}", "note") for note in score.notes]
    items.append(Line("  " + "; ".join(f"{g} {s}" for g, s in score.parts.items())))
    failed = [g for g, s in score.parts.items() if s == "fail"]
    why = f" — failed: {', '.join(failed)}" if failed else ""
    items.append(Line(f"verdict: {score.verdict.upper()}  score {score.score:.1f}/100{why}", score.verdict))
    return tuple(items)


__all__ = ["bound_text", "criteria_table", "score_items"]
