"""What a :class:`~actuator_design.work.design.search.SearchResult` shows: the sampling, the best design
with its sensitivity, the constraints, the Pareto fronts and both scores of the best design; the
tables ``design search`` prints, ``report()`` returns and ``_repr_html_()`` renders
(:mod:`actuator_design.domain.presentation`)."""

from __future__ import annotations

from actuator_design.domain.presentation import Line, Table
from actuator_design.formatting import fmt

#: Pareto goals with their labels and units.
GOALS = {"f0_n": "force at Lo [N]", "stroke_mm": "stroke [mm]"}


def _best_table(r) -> Table:
    ranges = {v.key: (v.lower, v.upper) for v in r.space.variables}
    rows = tuple((s["key"], fmt(s["value"]), f"{ranges[s['key']][0]:g}–{ranges[s['key']][1]:g}",
                  fmt(s["derivative"], 3), fmt(s["per_tenth_of_range"], 3), fmt(s["elasticity"], 3))
                 for s in r.sensitivity)
    return Table("Best design", ("variable", "value", "range", "d score / unit", "score per 10% of range",
                                 "elasticity"), rows)


def _constraints_table(r) -> Table:
    rows = tuple((name, f"{m['limit']:g} {m['unit']}", f"{m['value']:.4g} {m['unit']}", f"{100 * m['margin']:+.1f}%",
                  "pass" if m["margin"] >= 0 else "fail", f"{r.infeasible.get(name, 0):,}")
                 for name, m in r.margins.items())
    return Table("Constraints", ("constraint", "limit", "value", "margin", "status", "samples missing it"), rows,
                 status_column=4)


def _fronts(r) -> list[Line]:
    lines = []
    for goal, front in r.pareto.items():
        pts = front["points"]
        lines.append(Line(f"Pareto front, score v. {GOALS[goal]}: {front['note']}"))
        if front["competing"]:
            picks = sorted({round(j * (len(pts) - 1) / 7) for j in range(8)})
            shown = pts if len(pts) <= 8 else [pts[i] for i in picks]
            lines.append(Line("  " + "   ".join(f"{p['score']:.2f} @ {p[goal]:.4g}" for p in shown)))
    return lines


def search_items(r) -> tuple:
    """The presentation items of a search result (module doc)."""
    items = [Line(f"{r.space.name}: {r.evaluated} designs sampled ({r.sampler}, seed {r.seed}), {r.feasible} meet "
                  f"the constraints; envelope {r.envelope}"),
             Line(f"best sampled score {r.best_sample_score:.3f}; after refinement {r.best_score:.3f}"
                  + (f" (refinement beat the best sample by {r.best_score - r.best_sample_score:.2g})" if r.improved
                     else " (no refinement beat the best sample)")),
             _best_table(r)]
    if r.margins:
        items.append(_constraints_table(r))
    items += _fronts(r)
    for label, score in (("curves", r.prediction.score), ("fitted constants", r.prediction.parameter_score)):
        failed = ", ".join(c.name for c in score.failures)
        items.append(Line(f"best design, {label}: {score.verdict.upper()} score {score.score:.1f}/100"
                          + (f" — failed: {failed}" if failed else ""), score.verdict))
    return tuple(items)


__all__ = ["search_items"]
