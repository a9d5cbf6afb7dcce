"""Where the force-length samples lie against the envelope's operating range, and fitting one range.

Eq (3) of Klute et al. (2002) bounds eq (1) over 0.7-1.2 L/Lo only (the muscle's operating range). A
fit made mostly outside it (say a digitized descending limb at 0.84-1.73 Lo) is shaped by lengths
the envelope does not speak about, so:

- :class:`LengthHistogram` counts the isometric lengths as they stream past (fixed bins of
  :data:`BIN_FRACTION` of the first length seen, so any number of rows costs a few thousand
  counters) and :func:`outside_note` warns when more than half of them lie outside the range at the
  fitted Lo;
- :func:`fit_in_range` fits eq (1) on the rows within a range ``[low, high]`` L/Lo only. With Lo
  given the rows are selected once; otherwise Lo is iterated from the length of the largest force
  (the experimental Lo): select the rows within the range of the current Lo, fit, take the fitted
  vertex as the next Lo, until the selection no longer changes (a fixed point: the same rows give
  the same Lo), at most :data:`MAX_ITERATIONS` times.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from actuator_design.domain.envelope import OPERATING_LENGTH_RANGE
from actuator_design.errors import FitError, ValidationError
from actuator_design.work.fitting.sufficient_stats import reduce_force_length

#: Histogram bin width as a fraction of the first length seen.
BIN_FRACTION = 1e-3
#: Most iterations of Lo before giving up.
MAX_ITERATIONS = 50
#: The share of samples outside the operating range above which a fit is warned about.
OUTSIDE_SHARE = 0.5


class LengthHistogram:
    """Counts of isometric lengths [m] in fixed bins, per activation value."""

    def __init__(self):
        self.width = None
        self.counts: dict[float, Counter] = {}

    def add(self, key: float, length: np.ndarray) -> None:
        length = np.asarray(length, dtype=float)
        length = length[np.isfinite(length)]
        if not length.size:
            return
        if self.width is None:
            self.width = max(abs(float(length[0])), 1e-12) * BIN_FRACTION
        bins, counts = np.unique(np.floor(length / self.width).astype(np.int64), return_counts=True)
        self.counts.setdefault(key, Counter()).update(dict(zip(bins.tolist(), counts.tolist())))

    def share_outside(self, members, lo: float, length_range=OPERATING_LENGTH_RANGE) -> float | None:
        """Share of the members' samples whose bin centre lies outside ``length_range`` [L/Lo] at ``lo``."""
        total = Counter()
        for key in members:
            total.update(self.counts.get(key, {}))
        if not total:
            return None
        bins = np.array(list(total.keys()), dtype=float)
        counts = np.array(list(total.values()), dtype=float)
        l = (bins + 0.5) * self.width / lo
        outside = (l < length_range[0]) | (l > length_range[1])
        return float(counts[outside].sum() / counts.sum())


def outside_note(share: float | None, prefix: str = "") -> str | None:
    """The warning when more than :data:`OUTSIDE_SHARE` of the samples lie outside the operating range."""
    if share is None or share <= OUTSIDE_SHARE:
        return None
    low, high = OPERATING_LENGTH_RANGE
    return (f"{prefix}warning: {share:.0%} of the force-length samples lie outside {low:g}–{high:g} L/Lo, the "
            f"operating range eq (3) assumes; the fit is shaped by lengths the envelope does not bound (fit only "
            f"that range with length_range = {low:g}:{high:g})")


def _select(length, lo, length_range):
    l = length / lo
    return (l >= length_range[0]) & (l <= length_range[1])


def fit_in_range(length, force, length_range, solve, *, lo=None, source=None):
    """Eq (1) fitted on the rows within ``length_range`` [L/Lo] (rules in the module doc).

    Parameters
    ----------
    length, force : numpy.ndarray
        Isometric rows [m], [N].
    length_range : (float, float)
        ``(low, high)`` [L/Lo].
    solve : callable
        ``solve(stats, lo)`` -> ForceLengthFit (``lo`` None: the vertex).
    lo : float, optional
        Lo [m] when given.
    source : str, optional

    Returns
    -------
    tuple
        ``(fit, note)``: the fit and a note saying how many rows it rests on and how Lo was found.

    Raises
    ------
    ValidationError
        Fewer than three distinct lengths within the range.
    FitError
        Lo does not settle within :data:`MAX_ITERATIONS`.
    """
    low, high = length_range
    current = lo if lo is not None else float(length[np.argmax(force)])
    chosen, iterations = None, 0
    for iterations in range(1, MAX_ITERATIONS + 1):
        keep = _select(length, current, length_range)
        if np.unique(length[keep]).size < 3:
            raise ValidationError(f"only {np.unique(length[keep]).size} distinct lengths lie within {low:g}–{high:g} "
                                  f"L/Lo (Lo = {current * 1e3:.4g} mm); widen length_range or measure there",
                                  source=source)
        if chosen is not None and np.array_equal(keep, chosen):
            break
        chosen = keep
        fit = solve(reduce_force_length(length[keep], force[keep], source=source), lo)
        if lo is not None:
            break
        current = fit.lo_m
    else:
        raise FitError(f"Lo does not settle when the force-length fit is restricted to {low:g}–{high:g} L/Lo "
                       f"({MAX_ITERATIONS} iterations); give Lo", source=source)
    how = "Lo given" if lo is not None else (f"Lo iterated from the length of the largest force to a fixed "
                                              f"point in {iterations - 1} fits")
    return fit, (f"force-length fitted on {int(chosen.sum())} of {length.size} isometric rows within "
                 f"{low:g}–{high:g} L/Lo ({how})")


__all__ = ["LengthHistogram", "MAX_ITERATIONS", "fit_in_range", "outside_note"]
