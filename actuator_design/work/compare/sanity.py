"""Physical sanity on the operating range: no negative force, force-velocity decreasing with
shortening velocity, force-length maximum inside or near the length range.

The non-negativity and monotonicity rules are judged on the curve's points on the operating range
(:mod:`.curves`): for a sampled curve its samples, for a parametric part with a valid range (a fit)
the intersection of that range with the operating range, never an extrapolation.

Rules (``tol`` is the force tolerance of :class:`CompareSettings`, default 0.02 FLo):

- ``<part>.sanity.non_negative``: the smallest force on the assessed range is ``>= -tol``;
  margin ``min f + tol`` [FLo].
- ``force_velocity.sanity.decreasing``: the largest *rise* of force with increasing shortening
  velocity, ``max_j (f_j − min_{i<j} f_i)``, is ``<= tol``; margin ``tol − rise`` [FLo]. Taking
  the running minimum catches a slow creep as well as a single step.
- ``force_length.sanity.peak``: for eq (1), ``k1 < 0`` (a maximum exists) and its vertex
  ``−k2/(2 k1)`` lies in ``[l_min − m, l_max + m]`` (``m`` = ``peak_margin``, default 0.1 L/Lo);
  margin: distance to the nearer end [L/Lo]. For samples, the largest sample must lie in that
  window; a largest sample at the end of the data inside the window means the peak was not
  reached: not assessed. The vertex of eq (1) is a property of the constants, like the eq (3)
  bounds, and is judged whatever the valid range; when it lies outside the valid range the message
  says it is extrapolated.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.candidate import FORCE_LENGTH, FORCE_VELOCITY, ForceLengthParameters
from actuator_design.domain.score import Criterion, quality
from actuator_design.models import force_length_vertex
from actuator_design.work.compare.band_criteria import FORCE_SCALE
from actuator_design.work.compare.curves import CurveOnRange

#: Scale of the peak-location margin in the ranking score [L/Lo].
LENGTH_SCALE = 0.1
_AXIS = {FORCE_LENGTH: "L/Lo", FORCE_VELOCITY: "V/VLo"}


def largest_rise(f: np.ndarray) -> tuple[float, int]:
    """Largest increase of ``f`` over any earlier point, and the index where it ends."""
    if f.size < 2:
        return 0.0, 0
    rise = f - np.minimum.accumulate(f)
    j = int(np.argmax(rise))
    return float(rise[j]), j


def _undefined(name: str, part: str, unit: str, what: str) -> Criterion:
    return Criterion(name, False, None, None, None, None,
                     f"{what}: the Hill law is undefined on the range (b_rel <= 0)", part, unit)


def _not_covered(name: str, part: str, unit: str, what: str, curve: CurveOnRange) -> Criterion:
    return Criterion(name, None, None, None, None, None,
                     f"{what}: not assessed ({curve.extent} {'do' if curve.sampled else 'does'} not reach "
                     "the operating range)", part, unit)


def _on_valid_range(curve: CurveOnRange) -> str:
    """Message suffix naming the assessed interval of a curve restricted to a valid range."""
    if curve.valid_range is None or curve.covered is None:
        return ""
    return f", judged over {curve.covered[0]:.3g}–{curve.covered[1]:.3g} only ({curve.extent})"


def non_negative(part: str, curve: CurveOnRange, tol: float) -> Criterion:
    """``<part>.sanity.non_negative``: force is not negative on the operating range."""
    name, what = f"{part}.sanity.non_negative", f"{part.replace('_', '-')} force"
    if not curve.defined:
        return _undefined(name, part, "FLo", what)
    if curve.covered is None:
        return _not_covered(name, part, "FLo", what, curve)
    i = int(np.argmin(curve.f))
    fmin = float(curve.f[i])
    margin = fmin + tol
    passed = margin >= 0
    where = f"{_AXIS[part]} = {curve.x[i]:.3f}"
    message = (f"{what} is {'not negative' if fmin >= 0 else 'at least ' + format(fmin, '.3g')} "
               f"(min {fmin:.3g} FLo at {where}, tolerance {tol:g})" if passed else
               f"{what} is negative: {fmin:.3g} FLo at {where} (must be >= 0 within {tol:g} FLo)")
    message += _on_valid_range(curve)
    return Criterion(name, passed, fmin, 0.0, margin, where, message, part, "FLo",
                     quality(passed, margin, FORCE_SCALE), {"tolerance": tol})


def decreasing(curve: CurveOnRange, tol: float) -> Criterion:
    """``force_velocity.sanity.decreasing``: force falls as shortening velocity rises."""
    part = FORCE_VELOCITY
    name, what = f"{part}.sanity.decreasing", "force-velocity monotonicity"
    if not curve.defined:
        return _undefined(name, part, "FLo", what)
    if curve.covered is None:
        return _not_covered(name, part, "FLo", what, curve)
    rise, j = largest_rise(curve.f)
    margin = tol - rise
    passed = margin >= 0
    where = f"V/VLo = {curve.x[j]:.3f}"
    message = (f"force decreases with shortening velocity (largest rise {rise:.3g} FLo, tolerance {tol:g})"
               if passed else
               f"force rises by {rise:.3g} FLo with shortening velocity, up to {where} "
               f"(must decrease, tolerance {tol:g} FLo)")
    message += _on_valid_range(curve)
    return Criterion(name, passed, rise, tol, margin, where, message, part, "FLo",
                     quality(passed, margin, FORCE_SCALE), {})


def peak(part_obj, curve: CurveOnRange, length_range, peak_margin: float) -> Criterion:
    """``force_length.sanity.peak``: the force-length maximum lies inside or near the range."""
    part, name = FORCE_LENGTH, f"{FORCE_LENGTH}.sanity.peak"
    lo, hi = length_range[0] - peak_margin, length_range[1] + peak_margin
    window = (float(lo), float(hi))
    if isinstance(part_obj, ForceLengthParameters):
        if part_obj.k1 >= 0:
            return Criterion(name, False, None, window, None, None,
                             f"k1 = {part_obj.k1:g} >= 0: the force-length parabola has no maximum",
                             part, "L/Lo", 0.0)
        l_peak, f_peak = (float(v) for v in force_length_vertex(part_obj.k1, part_obj.k2, part_obj.k3))
        located = True
    else:
        samples = part_obj
        i = int(np.argmax(samples.f))
        l_peak, f_peak = float(samples.x[i]), float(samples.f[i])
        at_end = i in (0, samples.x.size - 1)
        located = not (at_end and lo <= l_peak <= hi)
        if not located:
            return Criterion(name, None, l_peak, window, None, f"L/Lo = {l_peak:.3f}",
                             f"largest force {f_peak:.3g} FLo is at the end of the samples (L/Lo = "
                             f"{l_peak:.3g}): the maximum was not reached, peak not assessed",
                             part, "L/Lo", 0.0, {"f_peak": f_peak})
    margin = min(l_peak - lo, hi - l_peak)
    passed = margin >= 0
    where = f"L/Lo = {l_peak:.3f}"
    message = (f"force-length maximum {f_peak:.3g} FLo at {where}, inside {lo:.3g}–{hi:.3g}" if passed else
               f"force-length maximum is at {where}, outside {lo:.3g}–{hi:.3g} "
               f"(range {length_range[0]:g}–{length_range[1]:g} ± {peak_margin:g})")
    details = {"f_peak": f_peak}
    valid = getattr(part_obj, "valid_range", None)
    if valid is not None and not valid[0] <= l_peak <= valid[1]:
        message += f"; extrapolated beyond the valid range {valid[0]:.3g}–{valid[1]:.3g}"
        details["extrapolated"] = True
    return Criterion(name, passed, l_peak, window, margin, where, message, part, "L/Lo",
                     quality(passed, margin, LENGTH_SCALE), details)
