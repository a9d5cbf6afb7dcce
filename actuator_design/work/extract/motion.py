"""What a trial's length does: strokes of shortening and lengthening, re-stretch ramps, work loops.

A *stroke* is a run of the smoothed shortening velocity ``v = -dL/dt`` moving one way faster than
``max(MIN_VELOCITY_M_S, 5 sigma_v, STROKE_FRACTION * max(sign * v))`` (``sigma_v`` the robust noise
of ``v`` from its first differences; the fraction is of the fastest motion *in that direction*, so a slow re-stretch after a fast
release still counts), lasting at least ``MIN_STROKE_S``; consecutive runs of one sign join. From the
strokes:

- a **re-stretch** (reset) ramp is a lengthening stroke that follows a shortening stroke: the rig
  bringing the muscle back to its starting length after a quick release. It is not a measurement of
  the trial: the trial's data are cut where it starts;
- a **work loop** is a length that oscillates: at least ``WORK_LOOP_STROKES`` alternating strokes
  (two and a half cycles), as in a sine-wave length command (Josephson 1985, the work-loop technique).

Reference: Josephson, R. K. (1985). Mechanical power output from striated muscle during cyclic
contraction. *J. Exp. Biol.* 114, 493–512.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.work.extract.signals import derivative, noise_level, run_bounds

#: Slowest motion taken as a stroke [m/s].
MIN_VELOCITY_M_S = 1e-3
#: A stroke moves faster than this fraction of the trial's fastest motion.
STROKE_FRACTION = 0.2
#: Shortest stroke [s].
MIN_STROKE_S = 0.003
#: Alternating strokes that make a work loop.
WORK_LOOP_STROKES = 5
#: Savitzky–Golay span [s] of the velocity used to find strokes.
SPAN_S = 0.011


@dataclass(frozen=True)
class Stroke:
    """A run ``[start, stop)`` of samples moving one way: ``+1`` shortening, ``-1`` lengthening."""

    start: int
    stop: int
    sign: int
    peak_m_s: float


def strokes(length: np.ndarray, rate_hz: float, velocity: np.ndarray | None = None) -> list[Stroke]:
    """The strokes of a length signal [m] sampled at ``rate_hz`` (rules in the module doc);
    ``velocity``: its shortening velocity ``-dL/dt`` over ``SPAN_S`` [m/s] when already computed."""
    if len(length) < 7:
        return []
    v = -derivative(length, rate_hz, SPAN_S) if velocity is None else velocity
    sigma = noise_level(v)
    need = max(3, int(MIN_STROKE_S * rate_hz))
    found: list[Stroke] = []
    for sign, fastest in ((1, float(v.max())), (-1, -float(v.min()))):
        threshold = max(MIN_VELOCITY_M_S, 5.0 * sigma, STROKE_FRACTION * fastest)
        starts, stops = run_bounds(v > threshold if sign > 0 else v < -threshold)
        long = stops - starts >= need
        for a, b in zip(starts[long].tolist(), stops[long].tolist()):   # |v| is sign * v in a stroke
            found.append(Stroke(a, b, sign, float(v[a:b].max()) if sign > 0 else -float(v[a:b].min())))
    found.sort(key=lambda s: s.start)
    merged: list[Stroke] = []
    for s in found:
        if merged and merged[-1].sign == s.sign:
            last = merged.pop()
            s = Stroke(last.start, s.stop, s.sign, max(last.peak_m_s, s.peak_m_s))
        merged.append(s)
    return merged


def restretch_start(moves: list[Stroke], after: int = 0) -> int | None:
    """Index where the first lengthening stroke after a shortening stroke (ending after ``after``)
    starts, or None."""
    for first, second in zip(moves, moves[1:]):
        if first.sign > 0 and second.sign < 0 and first.stop > after:
            return second.start
    return None


def is_work_loop(moves: list[Stroke]) -> bool:
    """True when the strokes alternate at least ``WORK_LOOP_STROKES`` times."""
    return len(moves) >= WORK_LOOP_STROKES


def describe_work_loop(moves: list[Stroke], length: np.ndarray) -> str:
    """Evidence text of a signal-recognized work loop."""
    amplitude = 0.5 * float(np.ptp(length)) * 1e3
    return (f"signals: the length oscillates ({len(moves)} alternating strokes, ±{amplitude:.3g} mm, "
            f"up to {max(s.peak_m_s for s in moves) * 1e3:.3g} mm/s)")


__all__ = ["Stroke", "strokes", "restretch_start", "is_work_loop", "describe_work_loop", "MIN_VELOCITY_M_S"]
