"""Passive force: what an actuator holds without activation at a length, and its subtraction.

The active force of a point is its total force minus the passive force at the same length
(Klute et al. 2002 fit eq 1 to active isometric force). The passive force comes, in this order, from

1. unactivated isometric holds (0 kPa, ``role == "passive"``) at the same length, or interpolated
   linearly between the nearest passive lengths inside their range (never extrapolated);
2. for a stimulated trial (twitch, tetanus), the unstimulated baseline before the stimulus, and for
   a pressure step (:mod:`.pressure_steps`) the vented baseline before it at the same length
   (``diagnostics["baseline_force_n"]``), or for a staircase level, which has none, those of the
   other steps at its length.

Isometric holds are passive-subtracted recording by recording (:func:`subtract_passive`); the moving
points, isotonic releases and isovelocity ramps, often recorded in another file than the holds, are
passive-subtracted against the holds of the whole run (:func:`subtract_passive_releases`), so the
force-velocity points are the same quantity as the force-length points. Every point says in ``diagnostics["passive_subtraction"]``
what was done; with ``subtract=False`` total force is kept and the reason stated.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.work.extract.pressure_steps import DETECTION

#: The protocols of moving points: a ramp's total force holds the same passive force as a release's.
MOVING = ("isotonic", "isovelocity")
#: Two isometric points share a length within max(this, 0.2 % of the length) [m].
SAME_LENGTH_M = 2.5e-4
#: The note a point carries when subtraction was switched off.
NOT_REQUESTED = "none: switched off (subtract_passive=False), total force kept"


def passive_at(length: float, passive: list[BenchPoint]) -> tuple[float, str] | None:
    """Passive force [N] at ``length`` [m] from unactivated holds, and where it came from.

    Returns
    -------
    tuple or None
        ``(force, origin)``: the hold at the same length, else the holds interpolated in length inside
        their range; None outside it or without holds.
    """
    if not passive:
        return None
    lengths = np.array([p.length_m for p in passive])
    forces = np.array([p.total_force_n for p in passive])
    k = int(np.argmin(np.abs(lengths - length)))
    if abs(lengths[k] - length) <= max(SAME_LENGTH_M, 0.002 * abs(length)):
        return float(forces[k]), f"passive trial {passive[k].trial}"
    order = np.argsort(lengths)
    if lengths[order[0]] <= length <= lengths[order[-1]]:
        return float(np.interp(length, lengths[order], forces[order])), "passive trials, interpolated in length"
    return None


def _noted(point: BenchPoint, text: str, **changes) -> BenchPoint:
    """``point`` with ``text`` as its ``passive_subtraction`` diagnostic and the other ``changes``."""
    return replace(point, diagnostics={**(point.diagnostics or {}), "passive_subtraction": text}, **changes)


def subtract_passive(points: list[BenchPoint], subtract: bool = True) -> list[BenchPoint]:
    """Active isometric force = total - passive (passive holds first, else the pre-stimulus baseline,
    else the vented baselines of the recording's other pressure steps, as for a staircase level).

    Points with no passive information keep their total force, with ``passive_force_n`` None and a
    diagnostics note; nothing is extrapolated. ``subtract=False`` keeps every total force (noted).
    """
    passive = [p for p in points if p.role == "passive"]
    vented = _vented_baselines(points)
    out = []
    for p in points:
        if p.role != "active":
            out.append(p)
            continue
        if not subtract:
            out.append(_noted(p, NOT_REQUESTED))
            continue
        found = passive_at(p.length_m, passive)
        if found is None and "baseline_force_n" in p.diagnostics:
            found = (p.diagnostics["baseline_force_n"], "vented baseline before the pressure step"
                     if p.detection.startswith(DETECTION) else "unstimulated baseline before the stimulus")
        if found is None:
            found = passive_at(p.length_m, vented)
        if found is None:
            out.append(_noted(p, "none: no unactivated data at this length"))
            continue
        value, origin = found
        out.append(_noted(p, origin, force_n=p.total_force_n - value, passive_force_n=value))
    return out


def _vented_baselines(points) -> list[BenchPoint]:
    """The vented baselines of pressure-step holds (:mod:`.pressure_steps`) as unactivated holds at
    their lengths: a pneumatic recording without a trial column has its 0 kPa holds there."""
    return [replace(p, trial=f"{p.trial} (vented baseline)", role="passive", total_force_n=p.diagnostics["baseline_force_n"])
            for p in points if p.protocol == "isometric" and p.role == "active" and p.detection.startswith(DETECTION)
            and "baseline_force_n" in p.diagnostics]


def subtract_passive_releases(points, subtract: bool = True) -> list[BenchPoint]:
    """The moving points of a run (isotonic releases, isovelocity ramps) with the passive force at each
    point's length subtracted.

    Parameters
    ----------
    points : sequence of BenchPoint
        All points of the run (every file): the passive holds among them give the passive force, and
        the vented baselines of pressure steps where no hold is at that length.
    subtract : bool
        False keeps total force (noted on each release).

    Returns
    -------
    list of BenchPoint
        The points in order; each active moving point has ``total_force_n`` (the measured force),
        ``passive_force_n`` (None when no hold covers its length) and ``passive_subtraction`` set.
    """
    holds = [p for p in points if p.role == "passive" and p.protocol == "isometric"]
    vented = _vented_baselines(points)
    out = []
    for p in points:
        if p.protocol not in MOVING or p.role != "active":
            out.append(p)
            continue
        total = p.total_force_n if p.total_force_n is not None else p.force_n
        p = replace(p, total_force_n=total)
        found = (passive_at(p.length_m, holds) or passive_at(p.length_m, vented)) if subtract else None
        if found is None:
            text = NOT_REQUESTED if not subtract else "none: no unactivated hold covers this length"
            out.append(_noted(p, text))
            continue
        value, origin = found
        out.append(_noted(p, origin, force_n=total - value, passive_force_n=value))
    return out


def passive_statement(points, subtract: bool) -> str:
    """What passive subtraction was done to ``points``, in one line for every output.

    Parameters
    ----------
    points : sequence of BenchPoint
    subtract : bool
        Whether subtraction was asked for.
    """
    if not subtract:
        return "not done (switched off): total force is fitted and scored"
    active = [p for p in points if p.role == "active"]
    done = sum(p.passive_force_n is not None for p in active)
    if done == 0:
        return "none: no unactivated data (0 kPa holds, pre-stimulus baseline) in the recordings; total force"
    return (f"subtracted at {done} of {len(active)} active points (0 kPa holds at their length, or the "
            "pre-stimulus baseline)")


__all__ = ["NOT_REQUESTED", "SAME_LENGTH_M", "passive_at", "passive_statement", "subtract_passive",
           "subtract_passive_releases"]
