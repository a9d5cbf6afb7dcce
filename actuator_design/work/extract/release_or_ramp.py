"""Is a moving trial a release at constant load (isotonic) or a servo ramp at constant velocity (isovelocity)?

In a quick release the load sets the force (``F = W + m a``, the mass's acceleration small once the
recoil is over) while the velocity follows the muscle, which changes it as the length changes; in
a servo ramp the motor sets the velocity while the force follows the muscle's force-length and
force-velocity relations. So the decision reads which of the two the trial holds constant along its
motion:

- the **main stroke**: the contiguous run of samples moving faster than ``max(MIN_VELOCITY_M_S,
  0.2 x typical speed)`` (the typical speed being the median speed of the samples that move at all,
  as in the rule it refines) that changes the length most, from its first to its last sample faster
  than a fifth of its own median speed: servo wobble during the holds and the landing on a stop lie
  outside it;
- its **core**: the stroke without ``END_FRACTION`` of its duration (and at least one smoothing
  window, :data:`.isotonic.SPAN_S`) at each end, where a release's recoil and a ramp's acceleration, and the deceleration at
  the end, lie;
- over the core, the **relative drift** of the smoothed force and of the velocity: the change of
  their least-squares lines (:func:`.signals.drift`) over the core, divided by their mean. A
  straight-line fit averages the sensor noise and the wobble out.

The trial is isovelocity when the velocity drifts by less than ``RAMP_RATIO`` of the force's
relative drift, isotonic otherwise: when both stay constant (a damped muscle reaching a steady speed
against a constant load) the trial is a release, since a servo ramp at constant force is the rarer
case and a constant load is what was applied. A trial without such a stroke is left to the share
rule of :func:`.points.classify` (``None``).
"""

from __future__ import annotations

import numpy as np

from actuator_design.work.extract import isotonic
from actuator_design.work.extract.signals import derivative, drift, median, runs, savgol_window, smooth

#: Fraction of the main stroke's duration left off each end.
END_FRACTION = 0.15
#: Isovelocity when the velocity's relative drift is below this fraction of the force's.
RAMP_RATIO = 0.5
#: Fewest samples in the core for the decision (and at least :data:`.isotonic.MIN_WINDOW_S` of them).
MIN_CORE_SAMPLES = 7


def main_stroke(length: np.ndarray, rate_hz: float) -> tuple[int, int] | None:
    """``[a, b)``: the moving run that changes the length most (module doc), or None."""
    v = -derivative(length, rate_hz)
    speed = np.abs(v)
    fast = speed > isotonic.MIN_VELOCITY_M_S
    if not np.any(fast):
        return None
    moving = speed > max(isotonic.MIN_VELOCITY_M_S, 0.2 * median(speed[fast]))
    a, b = max(runs(moving), key=lambda r: abs(float(length[r[1] - 1] - length[r[0]])))
    inside = np.flatnonzero(speed[a:b] > 0.2 * median(speed[a:b])) + a      # wobble tails joined to it off
    return int(inside[0]), int(inside[-1]) + 1


def moving_kind(data: dict, rate_hz: float) -> tuple[str, str] | None:
    """``("isotonic" | "isovelocity", evidence)`` of a moving trial (rules in the module doc), or None
    when its main stroke is too short to decide."""
    length, force, t = data["length"], data["force"], data["time"]
    stroke = main_stroke(length, rate_hz)
    if stroke is None:
        return None
    a, b = stroke
    trim = max(int(END_FRACTION * (b - a)), savgol_window(len(length), rate_hz, isotonic.SPAN_S))
    c0, c1 = a + trim, b - trim
    if c1 - c0 < max(MIN_CORE_SAMPLES, int(np.ceil(isotonic.MIN_WINDOW_S * rate_hz))):
        return None
    v = -derivative(length, rate_hz, isotonic.SPAN_S)[c0:c1]
    f = smooth(force, rate_hz, isotonic.SPAN_S)[c0:c1]
    tc = t[c0:c1]
    dv = abs(drift(tc, v)) / max(abs(float(np.mean(v))), 1e-12)
    df = abs(drift(tc, f)) / max(abs(float(np.mean(f))), 1e-12)
    kind = "isovelocity" if dv < RAMP_RATIO * df else "isotonic"
    held = "velocity" if kind == "isovelocity" else "force"
    return kind, (f"signals: over the stroke {t[c0]:.4g}–{t[c1 - 1]:.4g} s the velocity drifts by {dv:.1%} and "
                  f"the force by {df:.1%}: constant {held}")
