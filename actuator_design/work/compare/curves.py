"""A candidate's curve on the envelope's operating range: the points the criteria are judged on.

Parametric parts are evaluated on the band grid (501 points, 0.001 L/Lo or V/VLo apart). A
parametric part with a ``valid_range`` (a fit's measured range) is evaluated only on its
intersection with the operating range, the band-grid points inside it plus its ends, the way the
band uses a Table 1 row only where its footnote says it is valid; outside, the law is an
extrapolation and is not judged. Sampled parts are judged on their own samples: the band-grid
points inside the sampled interval plus the samples themselves, the candidate linearly interpolated
between samples and never extrapolated beyond them. ``coverage`` is the fraction of the operating
range the curve spans.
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
    valid_range : tuple of float or None
        The parametric part's stated valid range, when it has one (None for sampled curves and
        unrestricted laws).
    """

    x: np.ndarray
    f: np.ndarray
    range: tuple[float, float]
    covered: tuple[float, float] | None
    sampled: bool
    defined: bool = True
    valid_range: tuple[float, float] | None = None

    @property
    def partial(self) -> bool:
        """True when the curve is known only over part of its axis (samples, or a valid range), so
        its coverage of the operating range is reported."""
        return self.sampled or self.valid_range is not None

    @property
    def extent(self) -> str:
        """What limits the curve, for messages: ``"the samples"`` or ``"the fit's valid range …"``."""
        if self.valid_range is None:
            return "the samples"
        return f"the valid range {self.valid_range[0]:.3g}–{self.valid_range[1]:.3g}"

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


def _parametric_points(valid_range, lo: float, hi: float, grid):
    """Abscissae and covered interval of a parametric part: the whole range, or its intersection
    with ``valid_range`` (empty abscissae and None when they do not overlap)."""
    g = _grid(grid, lo, hi)
    if valid_range is None:
        return g, (lo, hi)
    a, b = max(float(valid_range[0]), lo), min(float(valid_range[1]), hi)
    if a >= b:
        return np.empty(0), None
    return np.unique(np.concatenate([g[(g >= a) & (g <= b)], [a, b]])), (a, b)


def force_length_on_range(part, length_range, grid=None) -> CurveOnRange:
    """The force-length part on ``length_range`` [L/Lo] (eq 1 for parametric parts, on their valid
    range when they state one)."""
    lo, hi = (float(v) for v in length_range)
    if isinstance(part, SampledCurve):
        return _sampled(part, lo, hi, grid)
    if not isinstance(part, ForceLengthParameters):
        raise TypeError(f"not a force-length part: {type(part).__name__}")
    x, covered = _parametric_points(part.valid_range, lo, hi, grid)
    return CurveOnRange(x, force_length(x, part.k1, part.k2, part.k3), (lo, hi), covered, False,
                        valid_range=part.valid_range)


def force_velocity_on_range(part, velocity_max, grid=None) -> CurveOnRange:
    """The concentric force-velocity part on ``0 <= v <= velocity_max`` (eq 2 normalized, on its
    valid range when it states one)."""
    lo, hi = 0.0, float(velocity_max)
    if isinstance(part, SampledCurve):
        return _sampled(part, lo, hi, grid)
    if not isinstance(part, ForceVelocityParameters):
        raise TypeError(f"not a force-velocity part: {type(part).__name__}")
    x, covered = _parametric_points(part.valid_range, lo, hi, grid)
    if part.b_rel <= 0:
        return CurveOnRange(x, np.full_like(x, np.nan), (lo, hi), covered, False, defined=False,
                            valid_range=part.valid_range)
    return CurveOnRange(x, hill_force_normalized(x, part.a_rel, part.b_rel), (lo, hi), covered, False,
                        valid_range=part.valid_range)
