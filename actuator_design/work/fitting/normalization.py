"""The one normalization rule of force-velocity data, shared by the Hill fit and the measured samples.

Eq (2) of Klute et al. (2002) describes the force at velocity ``V`` as a fraction of ``FL``, the
isometric force *at the instantaneous length* (eq 1), not of FLo at Lo. A quick release measured at
0.9 Lo, where the actuator holds only part of FLo, therefore has to be divided by FL(L) at its own
length. The rule, applied by :func:`~actuator_design.work.fitting.table.fit_table` to the rows of
Hill's fit and by
:func:`~actuator_design.work.extract.force_velocity_samples.force_velocity_samples` to the measured
samples the comparator scores:

- ``f = F / FL(L)`` with ``FL(L) = FLo (k1 l^2 + k2 l + k3)``, ``l = L/Lo``, the force-length fit of
  the same activation level (the Hill fit sees ``F FLo / FL(L)``, the force the point would have at
  Lo, so its F0 is FLo of the same force-length fit);
- FL is trusted only where it rests on data: within the fitted length range widened by
  :data:`LENGTH_MARGIN` Lo on each side, and where ``FL(L) >= MIN_FL_FRACTION`` FLo. A point outside
  cannot be normalized and is left out (and counted in a note);
- F0 is the same quantity as the force-length fit's: active force (passive subtracted) when the
  force-length points were passive-subtracted, total force otherwise.
"""

from __future__ import annotations

import numpy as np

from actuator_design.models.force_length import force_length

#: How far beyond the fitted length range FL(L) is still trusted [L/Lo].
LENGTH_MARGIN = 0.02
#: Smallest FL(L)/FLo a point is normalized by (below it the division amplifies noise).
MIN_FL_FRACTION = 0.2

#: The rule in words, stated in the fit's notes and JSON.
RULE = ("force-velocity points normalized by FL at each point's length, from the force-length fit at the "
        "same activation level (eq 2: FL is the isometric force at the instantaneous length)")


def fl_at_length(fit, length) -> np.ndarray:
    """FL(L) [N] of a force-length fit, eq (1) times FLo.

    Parameters
    ----------
    fit : ForceLengthFit
        ``k1, k2, k3``, ``lo_m`` [m] and ``f0_n`` [N].
    length : array_like
        Lengths [m].

    Returns
    -------
    numpy.ndarray
        FL(L) [N]; NaN where the fit cannot be trusted (rules in the module doc).

    References
    ----------
    Klute, Czerniecki & Hannaford (2002), Int. J. Robotics Research 21(4):295-309, eqs (1)-(2).
    """
    length = np.asarray(length, dtype=float)
    l = length / fit.lo_m
    fl = fit.f0_n * force_length(l, fit.k1, fit.k2, fit.k3)
    low = fit.length_min_m / fit.lo_m - LENGTH_MARGIN
    high = fit.length_max_m / fit.lo_m + LENGTH_MARGIN
    trusted = np.isfinite(l) & (l >= low) & (l <= high) & (fl >= MIN_FL_FRACTION * fit.f0_n)
    return np.where(trusted, fl, np.nan)


__all__ = ["LENGTH_MARGIN", "MIN_FL_FRACTION", "RULE", "fl_at_length"]
