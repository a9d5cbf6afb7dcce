"""Eccentric criterion: when lengthening (v < 0), force must rise above FLo towards an asymptote
inside the literature range (1.2–1.8 FLo, Hof & Van den Berg 1981 to Lehman 1990; Klute et al.
2002 use 1.3), or inside the ``eccentric_range`` setting.

Parametric candidates
    State ``eccentric_asymptote``; it is compared with the range (margin: distance to the nearer
    end as a fraction of the range width). Without it: not assessed.
Sampled candidates (samples with ``v < 0``)
    ``eccentric.rise``: force must not fall with lengthening speed (largest fall <= tolerance),
    stay >= 1 − tolerance, and reach above 1 + tolerance.
    ``eccentric.asymptote``: the asymptote is estimated from the hyperbola
    ``f − 1 = (A − 1) u / (b_e + u)``, ``u = −v`` (the form of
    :func:`~actuator_design.models.eccentric_force`), by the closed-form linear regression of
    ``u / (f − 1)`` on ``u`` (slope ``1/(A − 1)``). The estimate is used only when the samples reach
    at least half of the estimated rise (``u_max >= b_e``): otherwise the force has not visibly
    levelled off and the criterion is not assessed, with the largest force reached reported —
    unless that force already exceeds the upper end of the range, which fails.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.candidate import ForceVelocityParameters, SampledCurve
from actuator_design.domain.score import Criterion, quality
from actuator_design.work.compare.band_criteria import FORCE_SCALE
from actuator_design.work.compare.parameter_criteria import MARGIN_SCALE

PART = "eccentric"


def _range_criterion(value: float, bounds, how: str, details: dict) -> Criterion:
    lo, hi = bounds
    margin = min(value - lo, hi - value) / (hi - lo)
    passed = margin >= 0
    message = (f"eccentric asymptote {value:.3g} FLo ({how}) is inside {lo:g}–{hi:g}" if passed else
               f"eccentric asymptote {value:.3g} FLo ({how}) is outside {lo:g}–{hi:g} FLo")
    return Criterion(f"{PART}.asymptote", passed, value, (lo, hi), margin, "v < 0", message, PART,
                     "range width", quality(passed, margin, MARGIN_SCALE), details)


def not_assessed(bounds, reason: str) -> Criterion:
    """``eccentric.asymptote`` not assessed, with the reason."""
    return Criterion(f"{PART}.asymptote", None, None, tuple(bounds), None, "v < 0",
                     f"eccentric asymptote: not assessed ({reason})", PART, "range width")


def estimate_asymptote(v: np.ndarray, f: np.ndarray, tol: float) -> tuple[float, float] | None:
    """Closed-form estimate ``(A, b_e)`` of the eccentric hyperbola, or None when not determinable.

    Parameters
    ----------
    v, f : numpy.ndarray
        Lengthening samples (``v < 0``) [V/VLo, F/FLo].
    tol : float
        Points with ``f − 1 <= tol`` are too close to FLo to use.
    """
    u, y = -v, f - 1.0
    keep = y > tol
    if keep.sum() < 2:
        return None
    u, y = u[keep], y[keep]
    slope, intercept = np.polyfit(u, u / y, 1)
    if slope <= 0 or intercept < 0:
        return None
    return 1.0 + 1.0 / slope, intercept / slope


def eccentric_criteria(part, bounds, tol: float) -> tuple[Criterion, ...]:
    """The eccentric criteria of a force-velocity part (None: the candidate has none)."""
    if part is None:
        return (not_assessed(bounds, "no force-velocity part"),)
    if isinstance(part, ForceVelocityParameters):
        if part.eccentric_asymptote is None:
            return (not_assessed(bounds, "the candidate states no eccentric_asymptote"),)
        return (_range_criterion(part.eccentric_asymptote, bounds, "stated", {"source": "parameter"}),)
    assert isinstance(part, SampledCurve)
    ecc = part.x < 0
    if ecc.sum() < 2:
        return (not_assessed(bounds, f"{int(ecc.sum())} lengthening sample(s) (v < 0); need at least two"),)
    v, f = part.x[ecc], part.f[ecc]
    # Ascending v runs from fast lengthening towards v = 0: force must not rise along it.
    fall = f[::-1] - np.maximum.accumulate(f[::-1])   # <= 0: drop below the running max from v = 0 outwards
    j = int(np.argmin(fall))
    worst_fall = float(-fall[j])
    fmax_i = int(np.argmax(f))
    fmax, fmin = float(f[fmax_i]), float(f.min())
    margin = min(tol - worst_fall, fmin - (1 - tol), fmax - (1 + tol))
    passed = margin >= 0
    if passed:
        message = f"force rises above FLo with lengthening speed, to {fmax:.3g} FLo at v = {v[fmax_i]:.3g}"
    elif fmax - (1 + tol) < 0:
        message = f"force does not rise above FLo when lengthening (max {fmax:.3g} FLo, need > {1 + tol:g})"
    elif fmin - (1 - tol) < 0:
        message = f"force falls below FLo when lengthening ({fmin:.3g} FLo; need >= {1 - tol:g})"
    else:
        at = v[::-1][j]
        message = (f"force falls by {worst_fall:.3g} FLo with lengthening speed at v = {at:.3g} "
                   f"(must rise towards the asymptote, tolerance {tol:g})")
    rise = Criterion(f"{PART}.rise", passed, fmax, 1.0, margin, f"v = {v[fmax_i]:.3f}", message, PART,
                     "FLo", quality(passed, margin, FORCE_SCALE),
                     {"largest_fall": worst_fall, "min_force": fmin, "n": int(v.size)})
    details = {"max_force": fmax, "at": float(v[fmax_i]), "n": int(v.size)}
    est = estimate_asymptote(v, f, tol)
    lo, hi = bounds
    if est is not None and -v.min() >= est[1]:
        details.update(b_e=est[1])
        return rise, _range_criterion(est[0], bounds, "estimated from the samples", details)
    if fmax > hi:
        return rise, _range_criterion(fmax, bounds, "largest force reached; it has not levelled off", details)
    return rise, not_assessed(bounds, f"max reached {fmax:.3g} FLo at v = {v[fmax_i]:.3g}; "
                                      "the samples do not show the force levelling off")
