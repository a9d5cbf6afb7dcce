"""A candidate's curve on the envelope's operating range: the points the criteria are judged on.

Parametric parts are evaluated on the band grid (501 points, 0.001 L/Lo or V/VLo apart).
Sampled parts are judged on their own samples: the band-grid points inside the sampled interval
plus the samples themselves, the candidate linearly interpolated between samples and never
extrapolated beyond them. ``coverage`` is the fraction of the operating range the curve spans.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.domain.candidate import (
    ForceLengthParameters, ForceVelocityParameters, SampledCurve,
)
from actuator_design.models import force_length, hill_force_normalized

GRID_POINTS = 501


@dataclass(frozen=True, eq=False)
class CurveOnRange:
    """Points of a candidate curve on an operating range.

    Attributes
    ----------
    x, f : numpy.ndarray
        Abscissae [L/Lo or V/VLo] and normalized force [F/FLo] (increasing ``x``).
    range : tuple of float
        The operating range.
    covered : tuple of float or None
        The part of the range the curve spans; None when it spans none of it.
    sampled : bool
        True for sampled curves.
    defined : bool
        False when the law is undefined on the range (Hill law with ``b_rel <= 0``).
    """

    x: np.ndarray
    f: np.ndarray
    range: tuple[float, float]
    covered: tuple[float, float] | None
    sampled: bool
    defined: bool = True

    @property
    def coverage(self) -> float:
        """Covered fraction of the operating range, 0–1."""
        if self.covered is None:
            return 0.0
        return (self.covered[1] - self.covered[0]) / (self.range[1] - self.range[0])

    @property
    def weights(self) -> np.ndarray:
        """Trapezoid weights of the points (sum = covered length)."""
        if self.x.size < 2:
            return np.zeros_like(self.x)
        dx = np.diff(self.x)
        w = np.zeros_like(self.x)
        w[:-1] += dx / 2
        w[1:] += dx / 2
        return w


def _grid(grid, lo, hi):
    return np.linspace(lo, hi, GRID_POINTS) if grid is None else np.asarray(grid, dtype=float)


def _sampled(curve: SampledCurve, lo: float, hi: float, grid) -> CurveOnRange:
    a, b = max(curve.x[0], lo), min(curve.x[-1], hi)
    if a >= b:
        return CurveOnRange(np.empty(0), np.empty(0), (lo, hi), None, True)
    g = _grid(grid, lo, hi)
    inside = curve.x[(curve.x >= a) & (curve.x <= b)]
    x = np.unique(np.concatenate([g[(g >= a) & (g <= b)], inside, [a, b]]))
    return CurveOnRange(x, curve.interpolate(x), (lo, hi), (float(a), float(b)), True)


def force_length_on_range(part, length_range, grid=None) -> CurveOnRange:
    """The force-length part on ``length_range`` [L/Lo] (eq 1 for parametric parts)."""
    lo, hi = (float(v) for v in length_range)
    if isinstance(part, SampledCurve):
        return _sampled(part, lo, hi, grid)
    if not isinstance(part, ForceLengthParameters):
        raise TypeError(f"not a force-length part: {type(part).__name__}")
    x = _grid(grid, lo, hi)
    return CurveOnRange(x, force_length(x, part.k1, part.k2, part.k3), (lo, hi), (lo, hi), False)


def force_velocity_on_range(part, velocity_max, grid=None) -> CurveOnRange:
    """The concentric force-velocity part on ``0 <= v <= velocity_max`` (eq 2 normalized)."""
    lo, hi = 0.0, float(velocity_max)
    if isinstance(part, SampledCurve):
        return _sampled(part, lo, hi, grid)
    if not isinstance(part, ForceVelocityParameters):
        raise TypeError(f"not a force-velocity part: {type(part).__name__}")
    x = _grid(grid, lo, hi)
    if part.b_rel <= 0:
        return CurveOnRange(x, np.full_like(x, np.nan), (lo, hi), (lo, hi), False, defined=False)
    return CurveOnRange(x, hill_force_normalized(x, part.a_rel, part.b_rel), (lo, hi), (lo, hi), False)
