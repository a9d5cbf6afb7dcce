"""Fit of Klute et al. (2002) eq (1), ``F/FLo = k1 l^2 + k2 l + k3`` with ``l = L/Lo``.

The fit is a least-squares problem linear in three coefficients (README, "Fitting"),
solved from sufficient statistics (:mod:`.sufficient_stats`) so its cost after the one O(n)
reduction does not depend on n. In the scaled length ``t = (L - x_ref)/x_scale`` the fitted force is
``F = y_scale (phi_0 + phi_1 t + phi_2 t^2)``; the eq (1) constants are a linear map of ``phi``:

* Lo and FLo given: ``k = (y_scale/FLo) M phi`` and a box on ``k`` is a box of linear constraints;
* FLo not given: FLo is the fitted force at Lo, ``y_scale e^T phi``, so ``k = M phi / e^T phi``
  (hence ``k1 + k2 + k3 = 1``) and ``k_lo <= k <= k_hi`` becomes the homogeneous linear
  constraints ``(k_lo e - M) phi <= 0 <= (k_hi e - M) phi``: still convex;
* Lo not given: Lo is the vertex of the unconstrained raw quadratic, which must be concave, and
  FLo (when not given) its peak; with bounds, Lo is held at that vertex while the bounded fit runs.

``reduce_force_length`` and :func:`solve_force_length` are separate so the reduction can be timed,
streamed over chunks, or reused for several solves.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.domain.fit_result import ActiveBound, FitQuality, ForceLengthFit
from actuator_design.errors import FitError, ValidationError
from actuator_design.work.blas_threads import single_blas_thread
from actuator_design.work.fitting.bounds import FORCE_LENGTH_PARAMS, resolve_bounds
from actuator_design.work.fitting.dpp import cholesky_factor, solve_constrained_lsq
from actuator_design.work.fitting.quality import lack_of_fit_warning, propagate_covariance, t_intervals
from actuator_design.work.fitting.samples import positive_or_none
from actuator_design.work.fitting.sufficient_stats import SufficientStats, reduce_force_length

#: Lengths spanning less than this fraction of their magnitude cannot separate k1, k2, k3.
MIN_RELATIVE_LENGTH_SPAN = 2e-3

#: Lengths closer than this fraction of their magnitude are equal up to rounding.
EQUAL_LENGTHS_RELATIVE = 1e-12


def fit_force_length(length, force, *, lo=None, f0=None, bounds=None, weights=None,
                     activation=None, source=None) -> ForceLengthFit:
    """Fit eq (1) to isometric force-length samples.

    Parameters
    ----------
    length : array_like
        Length [m] (any unit works if ``lo`` is in the same unit; reported as ``lo_mm`` assuming m).
    force : array_like
        Isometric force [N].
    lo : float, optional
        Optimal length Lo [same unit as ``length``]. None: the vertex of the fitted quadratic.
    f0 : float, optional
        Maximal isometric force FLo [N]. None: the fitted force at Lo (the peak when Lo is the vertex).
    bounds : None, str or mapping, optional
        None/``"none"``, an envelope name (``"klute2002"``: eq 3a-3c) or ``{"k1": (lo, hi), ...}``.
    weights : array_like, optional
        Relative weights, one per sample (duplicated samples count as separate samples).
    activation : float, optional
        Activation level label stored in the result.
    source : str, optional
        Data file named in error messages.

    Returns
    -------
    ForceLengthFit

    Raises
    ------
    ValidationError
        NaN/inf, fewer than 3 samples, all lengths equal or within 0.1 % of each other, too few
        distinct lengths, non-positive ``lo``/``f0``.
    FitError
        Data not concave with Lo unknown, bounds that cannot be met, solver failure.
    """
    stats = reduce_force_length(length, force, weights, source=source)
    with single_blas_thread(stats.n):
        return solve_force_length(stats, lo=lo, f0=f0, bounds=bounds, activation=activation, source=source)


def _check_design(stats: SufficientStats, source) -> None:
    if stats.n < 3:
        raise ValidationError(f"fewer force-length samples ({stats.n}) than parameters (3); measure at "
                              "least 3 distinct lengths", source=source)
    if stats.x_min <= 0:
        raise ValidationError(f"length {stats.x_min:g} is not positive; eq 1 needs actuator lengths, not "
                              "displacements: correct the length channel (sign, zero offset)", source=source)
    span = stats.x_max - stats.x_min
    magnitude = max(abs(stats.x_min), abs(stats.x_max))
    if span <= EQUAL_LENGTHS_RELATIVE * magnitude:  # equal up to rounding (e.g. means of equal lengths)
        raise ValidationError(f"all {stats.n} lengths are equal ({stats.x_min:g}); a force-length fit "
                              "needs at least 3 distinct lengths", source=source)
    if span < MIN_RELATIVE_LENGTH_SPAN * magnitude:
        raise ValidationError(f"lengths span only {100 * span / magnitude:.3g}% of their value "
                              f"({stats.x_min:g} to {stats.x_max:g}); all lie within 0.1% of one length, too "
                              "little to fit eq 1; measure over a wider length range", source=source)


def _k_map(lo: float, stats: SufficientStats) -> np.ndarray:
    """Matrix ``M`` with ``(k1, k2, k3) * FLo / y_scale = M phi`` for a given Lo."""
    alpha = lo / stats.x_scale
    beta = -stats.x_ref / stats.x_scale
    return np.array([[0.0, 0.0, alpha * alpha],
                     [0.0, alpha, 2.0 * alpha * beta],
                     [1.0, beta, beta * beta]])


def _at(lo: float, stats: SufficientStats) -> np.ndarray:
    """Row ``e`` with ``F(Lo) / y_scale = e phi``."""
    t = (lo - stats.x_ref) / stats.x_scale
    return np.array([1.0, t, t * t])


def _constraints(limits: dict, M: np.ndarray, e: np.ndarray | None, f_scaled: float | None):
    """Rows of ``G phi <= h`` for the k box and the labels (param, side, bound) of each row."""
    rows, rhs, labels = [], [], []
    for i, param in enumerate(FORCE_LENGTH_PARAMS):
        if param not in limits:
            continue
        lo, hi = limits[param]
        for side, bound, sign in (("lower", lo, -1.0), ("upper", hi, 1.0)):
            if math.isinf(bound):
                continue
            if e is None:          # k_i = M_i phi / f_scaled
                rows.append(sign * M[i])
                rhs.append(sign * bound * f_scaled)
            else:                  # k_i = M_i phi / (e phi), e phi > 0
                rows.append(sign * (M[i] - bound * e))
                rhs.append(0.0)
            labels.append((param, side, bound))
    # With FLo fitted the constraints are a cone through phi = 0; FLo = y_scale e phi > 0 is checked
    # on the solution (a floor constraint e phi >= eps would make the cone's apex a degenerate vertex
    # that stalls the interior-point solver).
    return np.array(rows), np.array(rhs), labels


def _check_sum_feasible(limits, resolved) -> None:
    lows = sum(limits.get(p, (-math.inf, math.inf))[0] for p in FORCE_LENGTH_PARAMS)
    highs = sum(limits.get(p, (-math.inf, math.inf))[1] for p in FORCE_LENGTH_PARAMS)
    if not lows <= 1.0 <= highs:
        raise FitError(f"{resolved.describe()} cannot be met when FLo is the fitted force at Lo, which "
                       f"forces k1 + k2 + k3 = 1 (bounds allow {lows:g} to {highs:g}); give f0 (--f0) or "
                       "widen the bounds")


def solve_force_length(stats: SufficientStats, *, lo=None, f0=None, bounds=None, activation=None,
                       source=None) -> ForceLengthFit:
    """Solve eq (1) from force-length :class:`SufficientStats` (see :func:`fit_force_length`).

    Parameters
    ----------
    stats : SufficientStats
        From :func:`reduce_force_length` (or merged chunks).
    lo, f0, bounds, activation, source
        As in :func:`fit_force_length`.

    Returns
    -------
    ForceLengthFit
    """
    if stats.kind != "force_length":
        raise ValidationError(f"expected force-length statistics, got {stats.kind!r}")
    lo = positive_or_none(lo, "lo", source)
    f0 = positive_or_none(f0, "f0", source)
    _check_design(stats, source)
    resolved = resolve_bounds(bounds, FORCE_LENGTH_PARAMS)
    moments = stats.moments / stats.sum_w
    gram, target = moments[:3, :3], moments[:3, -1]
    R = cholesky_factor(gram, what="lengths")
    q = np.linalg.solve(R.T, target)
    shift = np.array([stats.y_ref / stats.y_scale, 0.0, 0.0])   # phi = theta + shift
    theta_free = np.linalg.solve(R, q)
    notes = []

    lo_source = "given"
    if lo is None:
        phi = theta_free + shift
        if phi[2] >= 0:
            raise FitError(f"force-length data is not concave (fitted curvature {phi[2] * stats.y_scale / stats.x_scale ** 2:.4g} "
                           "N/m^2 >= 0), so Lo cannot be taken at a peak; pass lo (--lo) and f0 (--f0)",
                           source=source)
        lo = stats.x_ref + stats.x_scale * (-phi[1] / (2.0 * phi[2]))
        lo_source = "vertex"
        if lo <= 0:
            raise FitError(f"the vertex of the fitted quadratic is at a non-positive length ({lo:g}); "
                           "pass lo (--lo)", source=source)
        if resolved.limits:
            notes.append("Lo is the vertex of the unconstrained quadratic, held fixed in the bounded fit")
    M = _k_map(lo, stats)
    e = _at(lo, stats)
    f0_source = "given" if f0 is not None else ("peak" if lo_source == "vertex" else "fit at Lo")
    if f0 is None and resolved.limits:
        _check_sum_feasible(resolved.limits, resolved)
    G, h, labels = _constraints(resolved.limits, M, None if f0 is not None else e,
                                None if f0 is None else f0 / stats.y_scale)
    solution = solve_constrained_lsq(R, q, G if len(G) else None, h - G @ shift if len(G) else None,
                                     describe_bounds=resolved.describe())
    theta = solution.theta
    phi = theta + shift
    f_fit = stats.y_scale * float(e @ phi)
    flo = f0 if f0 is not None else f_fit
    if flo <= 0:
        outside = "" if stats.x_min <= lo <= stats.x_max else (
            f", outside the measured lengths {stats.x_min:.4g}–{stats.x_max:.4g} m (lo is in metres; --lo in mm)")
        raise FitError(f"the fitted force at Lo = {lo:g} m is {f_fit:.4g} N, not positive{outside}; check the "
                       "data or pass lo (--lo) and f0 (--f0)", source=source)
    k = stats.y_scale * (M @ phi) / flo
    l_peak = -k[1] / (2 * k[0]) if k[0] != 0 else math.nan
    f_peak = k[2] - k[1] ** 2 / (4 * k[0]) if k[0] != 0 else math.nan

    active = tuple(ActiveBound(label[0], label[1], float(label[2]), float(solution.duals[i]))
                   for i, label in enumerate(labels) if solution.active[i])
    quality = _quality(stats, gram, target, moments, theta, theta_free, shift, lo, f0, lo_source, flo)
    l_min, l_max = stats.x_min / lo, stats.x_max / lo
    if k[0] < 0 and not (l_min <= l_peak <= l_max):
        quality = _with_warning(quality, (
            f"the fitted peak (l = {l_peak:.3g}) lies outside the measured lengths (l = {l_min:.3g} to "
            f"{l_max:.3g}): force rises or falls monotonically over the data, as with McKibben actuators, "
            "and Lo/FLo are extrapolations"))
    if k[0] >= 0:
        notes.append(f"the fitted curve is not concave (k1 = {k[0]:.4g}): not muscle-like")
    if active:
        notes.append("covariance and intervals ignore the active bounds")
    if quality.dof == 0:
        notes.append("as many samples as parameters: the fit is exact and has no uncertainty estimate")
    return ForceLengthFit(
        k1=float(k[0]), k2=float(k[1]), k3=float(k[2]), lo_m=float(lo), f0_n=float(flo),
        lo_source=lo_source, f0_source=f0_source, l_peak=float(l_peak), f_peak=float(f_peak),
        length_min_m=stats.x_min, length_max_m=stats.x_max, quality=quality, status=solution.status,
        solver=solution.solver, active_bounds=active, bounds=resolved.to_dict(),
        activation=None if activation is None else float(activation), notes=tuple(notes))


def _with_warning(quality: FitQuality, text: str) -> FitQuality:
    from dataclasses import replace

    return replace(quality, warnings=quality.warnings + (text,))


def _rss(moments_yy, gram, target, theta):
    return max(float(moments_yy - 2.0 * theta @ target + theta @ gram @ theta), 0.0)


def _quality(stats, gram, target, moments, theta, theta_free, shift, lo, f0, lo_source, flo) -> FitQuality:
    """RMS, R^2, covariance of k (and derived Lo, FLo) and the lack-of-fit test."""
    yy = moments[-1, -1]
    rss = _rss(yy, gram, target, theta)                  # per unit weight, scaled force
    sst = stats.total_sum_of_squares() / stats.sum_w
    n, dof = stats.n, stats.n - 3
    rms_n = stats.y_scale * math.sqrt(rss)
    r2 = 1.0 - rss / sst if sst > 0 else math.nan

    names = ["k1", "k2", "k3"] + (["lo_mm"] if lo_source == "vertex" else []) + (["f0_n"] if f0 is None else [])

    def derived(theta_c):
        phi = theta_c + shift
        lo_c = lo if lo_source == "given" else stats.x_ref + stats.x_scale * (-phi[1] / (2.0 * phi[2]))
        alpha = lo_c / stats.x_scale
        beta = -stats.x_ref / stats.x_scale
        t1 = alpha + beta
        f_c = f0 if f0 is not None else stats.y_scale * (phi[0] + phi[1] * t1 + phi[2] * t1 * t1)
        g = stats.y_scale / f_c
        out = [g * phi[2] * alpha * alpha, g * (phi[1] * alpha + 2 * phi[2] * alpha * beta),
               g * (phi[0] + phi[1] * beta + phi[2] * beta * beta)]
        if lo_source == "vertex":
            out.append(lo_c * 1e3)
        if f0 is None:
            out.append(f_c)
        return np.array(out)

    cov = None
    if dof > 0:
        cov_theta = (rss * stats.sum_w / dof) * np.linalg.inv(gram) / stats.sum_w
        cov = propagate_covariance(derived, theta, cov_theta)
    values = derived(theta)
    warnings = []
    gram5 = moments[:5, :5]
    if n > 5 and np.linalg.eigvalsh(gram5)[0] > 1e-12 * np.linalg.eigvalsh(gram5)[-1]:
        theta5 = np.linalg.solve(gram5, moments[:5, -1])
        rss5 = _rss(yy, gram5, moments[:5, -1], theta5)
        rss2 = _rss(yy, gram, target, theta_free)
        text = lack_of_fit_warning(rss2, rss5, sst, n, 3, 5, law="eq 1's parabola", richer="quartic in length")
        if text:
            warnings.append(text)
    return FitQuality(n=n, dof=dof, rms_n=rms_n, rms=rms_n / flo, r2=r2, parameters=tuple(names),
                      covariance=None if cov is None else tuple(tuple(float(v) for v in row) for row in cov),
                      ci95=t_intervals(names, values, cov, dof), warnings=tuple(warnings))
