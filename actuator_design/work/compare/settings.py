"""Settings of the comparator, with the defaults and the reasons for them."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from actuator_design.errors import ParameterError

PRECISIONS = ("printed", "exact")


@dataclass(frozen=True)
class CompareSettings:
    """How strictly a candidate is compared with an envelope.

    Attributes
    ----------
    precision : {"printed", "exact"}
        ``"printed"`` (default): a parameter meets a printed bound when it *rounds into* it, half
        away from zero, at the number of decimals the bound was printed with
        (:meth:`Envelope.bound_decimals`): 28.23 meets "k2 ≤ 28.2", 28.25 does not. The published
        bounds are the table values rounded (k2: 28.2 for Table 1's 28.23), so the exact reading would
        reject the very rows they were drawn from. ``"exact"`` compares the float values.
    tolerance : float
        Force tolerance [FLo] of the band, non-negativity, monotonicity and eccentric-rise criteria
        (default 0.02). Table 1 prints k1–k3 to 0.01, which moves eq (1) by up to
        0.005 (l² + l + 1) ≈ 0.018 FLo at l = 1.2; the band edges are not known better than that.
    min_coverage : float
        Fraction of the operating range that sampled curves, and parametric parts with a valid range
        (fits), must cover for the band criteria to be assessed (default 0.9); below it the
        coverage criterion is "not assessed".
    peak_margin : float
        How far outside the length range the force-length maximum may lie [L/Lo] (default 0.1; the
        Table 1 curves peak at 0.99–1.08).
    eccentric_range : tuple of float or None
        Admissible eccentric asymptote [F/FLo]; None takes the envelope's literature range (1.2–1.8).
    """

    precision: str = "printed"
    tolerance: float = 0.02
    min_coverage: float = 0.9
    peak_margin: float = 0.1
    eccentric_range: tuple[float, float] | None = None

    def __post_init__(self):
        if self.precision not in PRECISIONS:
            raise ParameterError(f"precision {self.precision!r} is unknown; use 'printed' or 'exact'")
        if not math.isfinite(self.tolerance) or not self.tolerance >= 0:
            raise ParameterError(f"tolerance {self.tolerance} must be >= 0 (in FLo)")
        if not 0 <= self.min_coverage <= 1:
            raise ParameterError(f"minimum coverage {self.min_coverage} must lie in [0, 1]")
        if not self.peak_margin >= 0:
            raise ParameterError(f"peak margin {self.peak_margin} must be >= 0 (in L/Lo)")
        if self.eccentric_range is not None:
            lo, hi = (float(v) for v in self.eccentric_range)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ParameterError(f"eccentric range {lo}–{hi} is empty; give min < max")
            object.__setattr__(self, "eccentric_range", (lo, hi))

    def eccentric_bounds(self, envelope) -> tuple[float, float]:
        """The eccentric asymptote range in force: this setting or the envelope's literature range."""
        return self.eccentric_range or tuple(envelope.eccentric_range)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        out = asdict(self)
        out["eccentric_range"] = list(self.eccentric_range) if self.eccentric_range else None
        return out
