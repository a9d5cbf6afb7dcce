"""Curve-band criteria: how far a candidate curve leaves the literature band, and where.

For every point of the candidate on the operating range (see :mod:`.curves`) the *excursion* is
``max(lower − f, f − upper, 0)`` [FLo], with the band edges of
:class:`~actuator_design.domain.band.CurveBand`. Reported:

- ``fraction_inside``: length-weighted fraction of the assessed range with excursion 0;
- the largest excursion, where (L/Lo or V/VLo), on which side and which literature row forms the
  violated edge there;
- the RMS excursion (length-weighted);
- ``outside``: the intervals where the excursion exceeds the tolerance, each with its largest
  excursion and edge row (e.g. a simulator that overestimates force at short lengths);
- the coverage: for sampled curves, the fraction of the operating range the samples span; for a
  parametric part with a valid range (a fit, which rests on data only over the measured range), the
  fraction its valid range spans. Such a curve is judged only there, like a Table 1 row, and the
  same ``min_coverage`` rule applies to both.

Pass rule: the largest excursion is at most ``tolerance`` (default 0.02 FLo, the printing precision
of the band; see :class:`~actuator_design.work.compare.settings.CompareSettings`). The margin is
``tolerance − largest excursion`` [FLo]. Points where the envelope's rows give no band (a selection
whose rows are not valid there) are not assessed.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.candidate import FORCE_LENGTH
from actuator_design.domain.score import Criterion, quality
from actuator_design.work.compare.curves import CurveOnRange

#: Scale of band margins in the ranking score [FLo].
FORCE_SCALE = 0.1
_AXIS = {FORCE_LENGTH: "L/Lo", "force_velocity": "V/VLo"}


def _edge_row(band, x: float, side: str) -> str:
    i = int(np.clip(np.rint((x - band.x[0]) / (band.x[1] - band.x[0])), 0, band.x.size - 1))
    rows = band.upper_row if side == "above" else band.lower_row
    return rows[i]


def _runs(mask: np.ndarray):
    """Start and end indices (inclusive) of the runs of True in ``mask``."""
    if not mask.any():
        return []
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.diff(padded)
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def band_criteria(part: str, curve: CurveOnRange, band, tolerance: float,
                  min_coverage: float) -> tuple[Criterion, ...]:
    """Band criteria of one part.

    Parameters
    ----------
    part : str
        ``force_length`` or ``force_velocity``.
    curve : CurveOnRange
        The candidate on the operating range.
    band : CurveBand
        The envelope's band for that part.
    tolerance : float
        Admissible excursion [FLo].
    min_coverage : float
        Coverage below which the band check of a sampled curve, or of a parametric part with a
        valid range, is "not assessed".

    Returns
    -------
    tuple of Criterion
        ``<part>.band.excursion``, and for sampled curves and parametric parts with a valid range
        ``<part>.band.coverage``.
    """
    axis = _AXIS[part]
    name = f"{part}.band.excursion"
    out = []
    lo, hi = band.at(curve.x) if curve.x.size else (np.empty(0), np.empty(0))
    supported = np.isfinite(lo) & np.isfinite(hi)
    if not curve.defined:
        out.append(Criterion(name, False, None, tolerance, None, None,
                             f"{part.replace('_', '-')} band: the curve is undefined on the range "
                             "(b_rel <= 0 puts the Hill law's pole at v = -b_rel)", part, "FLo"))
    elif curve.covered is None or not supported.any():
        why = _not_reached(curve) if curve.covered is None \
            else "the envelope's rows give no band where the curve lies"
        out.append(Criterion(name, None, None, tolerance, None, None,
                             f"{part.replace('_', '-')} band: not assessed ({why})", part, "FLo"))
    else:
        x, f = curve.x[supported], curve.f[supported]
        lo, hi = lo[supported], hi[supported]
        above, below = f - hi, lo - f
        exc = np.maximum(np.maximum(above, below), 0.0)
        sub = CurveOnRange(x, f, curve.range, curve.covered, curve.sampled)
        w = sub.weights
        total = w.sum()
        if total > 0:
            inside = float(w[exc == 0].sum() / total)
            within = float(w[exc <= tolerance].sum() / total)
            rms = float(np.sqrt((w * exc ** 2).sum() / total))
        else:
            inside = within = float(exc[0] == 0)
            rms = float(exc[0])
        i = int(np.argmax(exc))
        worst = float(exc[i])
        side = "above" if above[i] >= below[i] else "below"
        edge = _edge_row(band, float(x[i]), side) if worst > 0 else ""
        runs = []
        for a, b in _runs(exc > tolerance):
            j = a + int(np.argmax(exc[a:b + 1]))
            s = "above" if above[j] >= below[j] else "below"
            runs.append({"from": float(x[a]), "to": float(x[b]), "side": s,
                         "max_excursion": float(exc[j]), "at": float(x[j]),
                         "edge_row": _edge_row(band, float(x[j]), s)})
        passed = worst <= tolerance
        margin = tolerance - worst
        where = f"{axis} = {x[i]:.3f}"
        if worst == 0:
            message = f"{part.replace('_', '-')} curve lies inside the band over the assessed range"
        else:
            edge_text = f"the {'upper' if side == 'above' else 'lower'} edge ({edge})"
            message = (f"{part.replace('_', '-')} curve is {worst:.3g} FLo {side} {edge_text} at {where} "
                       f"(tolerance {tolerance:g} FLo); {100 * inside:.0f}% inside, RMS excursion "
                       f"{rms:.3g} FLo")
            if runs:
                message += "; outside over " + ", ".join(
                    f"{r['from']:.3g}–{r['to']:.3g} ({r['side']})" for r in runs)
        details = {"fraction_inside": inside, "fraction_within_tolerance": within,
                   "rms_excursion": rms, "side": side if worst > 0 else None, "edge_row": edge or None,
                   "candidate_force": float(f[i]), "band_lower": float(lo[i]), "band_upper": float(hi[i]),
                   "at": float(x[i]), "coverage": curve.coverage,
                   "assessed_range": [float(x[0]), float(x[-1])], "outside": runs,
                   "band_rows": list(band.row_ids)}
        out.append(Criterion(name, passed, worst, tolerance, margin, where, message, part, "FLo",
                             quality(passed, margin, FORCE_SCALE), details))
    if curve.partial:
        out.append(coverage_criterion(part, curve, min_coverage))
    return tuple(out)


def _not_reached(curve: CurveOnRange) -> str:
    """Why a curve has no point on the operating range."""
    if curve.sampled:
        return "the samples do not reach the operating range"
    lo, hi = curve.range
    return (f"{curve.extent} does not reach the operating range {lo:g}–{hi:g}; the fitted law is not "
            "judged where no data were measured")


def coverage_criterion(part: str, curve: CurveOnRange, min_coverage: float) -> Criterion:
    """``<part>.band.coverage``: do the samples (or the valid range of a fitted law) span enough of
    the operating range?

    Passed when the coverage is at least ``min_coverage``; otherwise *not assessed* (the curve may
    leave the band where there are no data), never failed.
    """
    cov = curve.coverage
    lo, hi = curve.range
    span = f"{curve.covered[0]:.3g}–{curve.covered[1]:.3g}" if curve.covered else "none"
    ok = cov >= min_coverage - 1e-12
    axis = _AXIS[part]
    if curve.sampled:
        message = (f"samples span {span} {axis}, {100 * cov:.0f}% of the operating range {lo:g}–{hi:g}"
                   + ("" if ok else f" (need {100 * min_coverage:.0f}%): band not assessed outside it; "
                      "extend the test or lower --min-coverage"))
    else:
        valid = f"{curve.valid_range[0]:.3g}–{curve.valid_range[1]:.3g}"
        if curve.covered is None:
            covers = f"the fit's valid range {valid} {axis} lies outside the operating range"
        else:
            covers = f"the fit covers {'' if ok else 'only '}{span} {axis}"
            if span != valid:
                covers += f" (its valid range is {valid})"
        message = (f"{covers}, {100 * cov:.0f}% of the operating range {lo:g}–{hi:g}"
                   + ("; the band is judged there only" if ok else
                      f" (need {100 * min_coverage:.0f}%): band not assessed outside it; measuring over "
                      f"{lo:g}–{hi:g} {axis} would let it be judged (or lower --min-coverage)"))
    return Criterion(f"{part}.band.coverage", True if ok else None, cov, min_coverage,
                     cov - min_coverage, f"{axis} {span}", message, part, "fraction of range",
                     1.0 if ok else 0.0, {"covered": list(curve.covered) if curve.covered else None,
                                          "range": [lo, hi],
                                          "valid_range": list(curve.valid_range) if curve.valid_range else None})
