"""Fit of Hill's law, Klute et al. (2002) eq (2), and of the eccentric branch's asymptote.

Two stages (the project README, "Fitting"):

1. **Algebraic, convex.** Eq (2) at the isometric force F0 rearranges to ``F V = c - b F - a V`` with
   ``c = b F0``, linear in ``(a, b, c)``: a least-squares problem solved from sufficient statistics
   (one O(n) pass, then a 2-3 variable problem in cvxpy/Clarabel when bounded). With F0 given the
   unknowns are ``(a, b)`` and ``c = b F0``. Bounds: ``a_rel = a/F0`` in ``[lo, hi]`` is
   ``a in F0 [lo, hi]``; ``b_rel = b/VLo`` with VLo given is ``b in VLo [lo, hi]``. When F0 is
   fitted *and* bounded, ``a >= lo c / b`` is not convex, so the algebraic stage holds F0 at its
   unconstrained estimate ``c/b`` (the refinement frees it again).
2. **Refined, force residual.** ``sum w (F - F_hill(V))^2`` is minimized under the same bounds in the
   variables ``(F0, a_rel, b)``, whose bounds are a box, by a small exact bounded Gauss-Newton /
   Levenberg-Marquardt (:mod:`.box_gauss_newton`; relative step tolerance 1e-12), starting from the
   algebraic solution. The residual is not reducible to fixed sufficient statistics; it is evaluated
   (:mod:`.hill_residual`) on the samples themselves up to ``EXACT_REFINEMENT_SAMPLES`` concentric
   samples (O(n) per iteration, negligible at that size) and above on the velocity bins the reduction
   keeps in the same pass (O(bins) per iteration, a second-order Taylor expansion per bin whose
   error bound is checked at the solution: beyond ``BINNED_TAYLOR_TOLERANCE`` the refinement is
   finished on the samples). With bins, the runs test uses the bins' mean residuals ordered by velocity.

b_rel is ``b/VLo`` when VLo is given; otherwise VLo is taken as the fitted ``V0 = b F0 / a`` and
``b_rel == a_rel`` by construction (the result flags this), so a ``b_rel`` bound then acts on a_rel.

Samples with ``V < 0`` (lengthening) are kept out of the Hill fit; their asymptote is fitted
separately with :func:`actuator_design.models.force_velocity.eccentric_force` at the concentric
``a_rel, b_rel`` and a fixed slope ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actuator_design.domain.fit_result import (
    ActiveBound,
    EccentricFit,
    FitQuality,
    ForceVelocityFit,
    HillSolution,
)
from actuator_design.errors import FitError, ValidationError
from actuator_design.models.force_velocity import DEFAULT_SLOPE_RATIO, eccentric_force
from actuator_design.work.blas_threads import single_blas_thread
from actuator_design.work.fitting.bounds import FORCE_VELOCITY_PARAMS, ResolvedBounds, resolve_bounds
from actuator_design.work.fitting.box_gauss_newton import BoxResult, minimize_box_least_squares
from actuator_design.work.fitting.dpp import cholesky_factor, solve_constrained_lsq
from actuator_design.work.fitting.hill_residual import BinnedResidual, SampleResidual
from actuator_design.work.fitting.quality import propagate_covariance, runs_warning, t_intervals, t_quantile_975
from actuator_design.work.fitting.samples import as_samples, check_finite_samples, positive_or_none
from actuator_design.work.fitting.sufficient_stats import (
    VELOCITY_BINS,
    SufficientStats,
    reduce_force_velocity_checked,
    sample_extremes,
)

LEAST_SQUARES_TOL = 1e-12
#: Lower bound of the scaled b and of F0 in the refinement (keeps the hyperbola defined at V = 0).
POSITIVE_FLOOR = 1e-9
#: Concentric samples up to which the refinement is evaluated on the samples; above, on velocity bins.
EXACT_REFINEMENT_SAMPLES = 16 * VELOCITY_BINS
#: Largest Taylor error bound (:meth:`.hill_residual.BinnedResidual.taylor_bound`) at the binned
#: solution; beyond it the refinement is finished on the samples when they are at hand.
BINNED_TAYLOR_TOLERANCE = 1e-6
#: Typical magnitude of the scaled variables (F0/f_scale, a_rel, b/v_scale) in the step test.
TYPICAL_SCALED = 1e-3


@dataclass(frozen=True)
class _Box:
    """Effective bounds of the Hill fit in physical terms."""

    a_rel: tuple
    b_m_s: tuple          # bounds on b [m/s] (from b_rel and VLo), or (0, inf)
    resolved: ResolvedBounds
    a_rel_from: tuple     # params that contributed to the a_rel box


def _effective_box(resolved: ResolvedBounds, v_lo) -> _Box:
    a_box = resolved.limits.get("a_rel", (-math.inf, math.inf))
    b_box = resolved.limits.get("b_rel", (-math.inf, math.inf))
    sources = ("a_rel",) if "a_rel" in resolved.limits else ()
    if v_lo is None:
        if "b_rel" in resolved.limits:
            lo, hi = max(a_box[0], b_box[0]), min(a_box[1], b_box[1])
            if lo > hi:
                raise FitError(f"{resolved.describe()} cannot be met: with VLo taken as the fitted V0, "
                               "b_rel equals a_rel by construction and the two intervals do not overlap; "
                               "give v_lo (--v-lo) or widen the bounds")
            a_box = (lo, hi)
            sources = sources + ("b_rel",)
        return _Box(a_box, (0.0, math.inf), resolved, sources)
    b_phys = (b_box[0] * v_lo, b_box[1] * v_lo) if "b_rel" in resolved.limits else (0.0, math.inf)
    return _Box(a_box, b_phys, resolved, sources)


def _check_design(stats: SufficientStats, n_params: int, source) -> None:
    if stats.n < n_params:
        raise ValidationError(f"fewer concentric force-velocity samples ({stats.n}) than parameters "
                              f"({n_params}); measure at least {n_params} distinct velocities", source=source)
    if stats.x_max == stats.x_min:
        raise ValidationError(f"all {stats.n} concentric velocities are equal ({stats.x_min:g} m/s); a Hill "
                              "fit needs several shortening velocities", source=source)


def solve_force_velocity_algebraic(stats: SufficientStats, *, f0=None, v_lo=None, bounds=None,
                                   source=None) -> HillSolution:
    """Convex fit of ``F V = c - b F - a V`` from force-velocity :class:`SufficientStats`.

    Parameters
    ----------
    stats : SufficientStats
        From :func:`reduce_force_velocity` over concentric samples (``V >= 0``).
    f0 : float, optional
        Isometric force F0 [N]; fitted when None.
    v_lo : float, optional
        VLo [m/s] for ``b_rel``; None takes VLo = V0.
    bounds : None, str or mapping
        As in :func:`fit_force_velocity`.
    source : str, optional

    Returns
    -------
    HillSolution
        ``objective="algebraic"``; ``rms_n`` is NaN (the force residual needs the samples).

    Raises
    ------
    ValidationError, FitError
    """
    if stats.kind != "force_velocity":
        raise ValidationError(f"expected force-velocity statistics, got {stats.kind!r}")
    f0 = positive_or_none(f0, "f0", source)
    v_lo = positive_or_none(v_lo, "v_lo", source)
    box = _effective_box(resolve_bounds(bounds, FORCE_VELOCITY_PARAMS), v_lo)
    return _solve_algebraic(stats, f0, v_lo, box, source)


def _solve_algebraic(stats, f0, v_lo, box: _Box, source) -> HillSolution:
    _check_design(stats, 2 if f0 is not None else 3, source)
    vs, fs = stats.x_scale, stats.y_scale
    moments = stats.moments / stats.sum_w
    m33, m3y = moments[:3, :3], moments[:3, 3]
    f0_fixed = f0
    bounded = not (math.isinf(box.a_rel[0]) and math.isinf(box.a_rel[1])) or box.b_m_s != (0.0, math.inf)
    if f0 is None:
        C = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])      # theta = (c', b', a')
        gram, target = C.T @ m33 @ C, C.T @ m3y
        R = cholesky_factor(gram, what="velocities and forces")
        theta = np.linalg.solve(R, np.linalg.solve(R.T, target))
        if not bounded:
            c, b, a = theta[0] * fs * vs, theta[1] * vs, theta[2] * fs
            f0_hat = c / b if b != 0 else math.nan
            return _hill("algebraic", a, b, f0_hat, v_lo, math.nan, "optimal", "closed-form", ())
        f0_fixed = theta[0] / theta[1] * fs if theta[1] != 0 else math.nan
        if not (math.isfinite(f0_fixed) and f0_fixed > 0):
            raise FitError(f"the unconstrained algebraic fit gives F0 = {f0_fixed:.4g} N, so the bounds on "
                           "a_rel cannot be applied; give f0 (--f0)", source=source)
    f0s = f0_fixed / fs
    C = np.array([[f0s, 0.0], [0.0, -1.0], [-1.0, 0.0]])                           # theta = (b', a')
    gram, target = C.T @ m33 @ C, C.T @ m3y
    R = cholesky_factor(gram, what="velocities and forces")
    q = np.linalg.solve(R.T, target)
    rows, rhs, labels = [], [], []
    for side, sign, a_bound in (("lower", -1.0, box.a_rel[0]), ("upper", 1.0, box.a_rel[1])):
        if not math.isinf(a_bound):
            rows.append([0.0, sign])
            rhs.append(sign * a_bound * f0s)
            labels.append(("a_rel", side, a_bound))
    for index, (side, sign) in enumerate((("lower", -1.0), ("upper", 1.0))):
        b_bound = box.b_m_s[index]
        if box.b_m_s != (0.0, math.inf) and not math.isinf(b_bound):
            rows.append([sign, 0.0])
            rhs.append(sign * b_bound / vs)
            labels.append(("b_rel", side, box.resolved.limits["b_rel"][index]))
    solution = solve_constrained_lsq(R, q, np.array(rows) if rows else None,
                                     np.array(rhs) if rows else None, describe_bounds=box.resolved.describe())
    b, a = solution.theta[0] * vs, solution.theta[1] * fs
    active = _active_from_labels(labels, solution, box)
    return _hill("algebraic", a, b, f0_fixed, v_lo, math.nan, solution.status, solution.solver, active)


def _active_from_labels(labels, solution, box):
    out = []
    for i, (param, side, bound) in enumerate(labels):
        if solution.active[i]:
            for name in (box.a_rel_from if param == "a_rel" else (param,)):
                lim = box.resolved.limits.get(name)
                if lim is not None and lim[0 if side == "lower" else 1] == bound:
                    out.append(ActiveBound(name, side, float(bound), float(solution.duals[i])))
    return tuple(out)


def _hill(objective, a, b, f0, v_lo, rms_n, status, solver, active, a_rel=None) -> HillSolution:
    """Solution record; ``a_rel`` defaults to ``a / f0`` (pass it when it is the fitted variable)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if a_rel is None:
            a_rel = a / f0 if f0 else math.nan
        v0 = b * f0 / a if a else math.nan
        b_rel = b / v_lo if v_lo is not None else a_rel      # b / V0 = a / F0 identically
    return HillSolution(float(a), float(b), float(f0), float(a_rel), float(b_rel), float(v0), float(rms_n),
                        objective, status, solver, tuple(active))


@dataclass(frozen=True)
class _Refinement:
    """The refined point in scaled variables with what the quality needs."""

    x: np.ndarray                 # free variables: (F0', a_rel, b') or (a_rel, b')
    full: tuple                   # (F0', a_rel, b')
    gauss_newton: np.ndarray      # J^T W J in the free variables
    residual: object              # SampleResidual or BinnedResidual used at the end


def _start(algebraic: HillSolution, f0, stats: SufficientStats):
    """Start of the refinement: the algebraic solution, or a generic one when it is not physical."""
    f0_start = f0 if f0 is not None else algebraic.f0_n
    a_rel, b = algebraic.a_rel, algebraic.b_m_s
    physical = all(math.isfinite(x) and x > 0 for x in (f0_start, a_rel, b))
    if not physical:
        f0_start = f0 if f0 is not None else stats.y_max
        a_rel = 0.25
        b = a_rel * max(stats.x_max, 1e-12 * stats.x_scale)
    return f0_start, a_rel, b


def _refine(residual, algebraic: HillSolution, f0, v_lo, box: _Box, stats: SufficientStats, source,
            start=None):
    """Bounded Gauss-Newton refinement to the force residual; returns the solution and its _Refinement."""
    vs, fs = stats.x_scale, stats.y_scale
    free_f0 = f0 is None
    f0_start, a_start, b_start = start if start is not None else _start(algebraic, f0, stats)
    lower = [max(box.a_rel[0], 0.0), max(box.b_m_s[0] / vs, POSITIVE_FLOOR)]
    upper = [box.a_rel[1], box.b_m_s[1] / vs]
    x0 = [a_start, b_start / vs]
    if free_f0:
        lower, upper, x0 = [POSITIVE_FLOOR] + lower, [math.inf] + upper, [f0_start / fs] + x0
    f0_const = None if free_f0 else f0 / fs

    def unpack(x):
        return (x[0], x[1], x[2]) if free_f0 else (f0_const, x[0], x[1])

    def evaluate(x):
        cost, grad, gn = residual.evaluate(*unpack(x))
        if grad is None or free_f0:
            return cost, grad, gn
        return cost, grad[1:], gn[1:, 1:]

    x_start = np.clip(np.array(x0, dtype=float), lower, upper)
    cost_scale = 0.5 * (residual.S if not residual.exact else residual.ssr(*unpack(x_start)))
    result = minimize_box_least_squares(evaluate, x_start, lower, upper,
                                        typical=np.full(len(x0), TYPICAL_SCALED), xtol=LEAST_SQUARES_TOL,
                                        ftol_abs=1e-15 * cost_scale if math.isfinite(cost_scale) else 0.0)
    if not result.converged:
        raise FitError(f"refinement of the Hill fit to the force residual did not converge under "
                       f"{box.resolved.describe()} ({result.message}); check the data", source=source)
    refined = _refined_solution(result, unpack, free_f0, v_lo, box, stats, residual)
    return refined, _Refinement(result.x, unpack(result.x), result.gauss_newton, residual)


def _refined_solution(result: BoxResult, unpack, free_f0, v_lo, box: _Box, stats, residual) -> HillSolution:
    f0x, a_rel, b = unpack(result.x)
    names_free = (["f0"] if free_f0 else []) + ["a_rel", "b"]
    active = []
    for j, name in enumerate(names_free):
        side = {-1: "lower", 1: "upper"}.get(int(result.at_bound[j]))
        if side is None or name == "f0":
            continue
        dual = abs(float(result.gradient[j]))
        if name == "a_rel":
            for param in box.a_rel_from:
                bound = box.resolved.limits[param][0 if side == "lower" else 1]
                if bound == (box.a_rel[0] if side == "lower" else box.a_rel[1]):
                    active.append(ActiveBound(param, side, float(bound), dual))
        elif box.b_m_s != (0.0, math.inf) and v_lo is not None:
            bound = box.resolved.limits["b_rel"][0 if side == "lower" else 1]
            active.append(ActiveBound("b_rel", side, float(bound), dual))
    vs, fs = stats.x_scale, stats.y_scale
    where = "samples" if residual.exact else f"{residual.centres.size} velocity bins"
    return _hill("force", a_rel * f0x * fs, b * vs, f0x * fs, v_lo, math.nan, "optimal",
                 f"bounded Gauss-Newton ({where})", tuple(active), a_rel=a_rel)


def _unrefined(residual, algebraic: HillSolution, f0, stats, source):
    """The algebraic solution as the result (no iterations), with its Gauss-Newton matrix for the quality."""
    physical = all(math.isfinite(x) and x > 0 for x in (algebraic.f0_n, algebraic.a_rel, algebraic.b_m_s))
    if not physical:
        raise FitError(f"the algebraic Hill fit is not physical (F0 = {algebraic.f0_n:.4g} N, a_rel = "
                       f"{algebraic.a_rel:.4g}, b = {algebraic.b_m_s:.4g} m/s); refine it", source=source)
    full = (algebraic.f0_n / stats.y_scale, algebraic.a_rel, algebraic.b_m_s / stats.x_scale)
    _, _, gn = residual.evaluate(*full)
    if gn is None:
        raise FitError("the algebraic Hill fit has its pole inside the velocity range; refine it", source=source)
    x = np.array(full if f0 is None else full[1:])
    return _with_rms(algebraic, math.nan), _Refinement(x, full, gn if f0 is None else gn[1:, 1:], residual)


def hill_findings(algebraic: HillSolution, refined: HillSolution) -> tuple[str, ...]:
    """What the solutions say about the data, in words.

    - The refined solution is Hill's linear limit (:data:`~actuator_design.domain.fit_result.LINEAR_LIMIT_REL`):
      no convex hyperbola fits better than a straight line, so Hill's law does not apply; its constants
      ran off and are not reported, only the line's F0 and V0.
    - The algebraic step (unbounded) found ``a < 0``: a *concave* hyperbola, the force falling faster
      than linearly with velocity (Hill's is convex, ``a > 0``).
    """
    out = []
    concave = math.isfinite(algebraic.a_rel) and algebraic.a_rel < 0
    if refined.linear_limit:
        shape = "concave" if concave else "not convex"
        out.append(f"Hill's law does not apply: the data are {shape}; the best Hill member is its linear limit, "
                   f"F0 = {refined.f0_n:.4g} N, V0 = {refined.v0_m_s * 1e3:.4g} mm/s (a, b -> infinity; "
                   f"force RMS {refined.rms_n:.4g} N)")
    if concave:
        out.append(f"the algebraic step found a concave hyperbola (a_rel = {algebraic.a_rel:.3g} < 0, F0 = "
                   f"{algebraic.f0_n:.4g} N, V0 = {algebraic.v0_m_s * 1e3:.4g} mm/s): the force falls faster "
                   "than linearly with velocity, unlike Hill's convex law")
    return tuple(out)


def _force_rms(residual, solution: HillSolution, stats: SufficientStats) -> float:
    """Weighted force RMS [N] of a solution; NaN where the hyperbola is not defined on the data."""
    ssr = residual.ssr(solution.f0_n / stats.y_scale, solution.a_rel, solution.b_m_s / stats.x_scale)
    return stats.y_scale * math.sqrt(ssr / residual.sum_w) if math.isfinite(ssr) and ssr >= 0 else math.nan


def _refined_quality(refinement: _Refinement, refined: HillSolution, f0, v_lo, stats: SufficientStats):
    vs, fs = stats.x_scale, stats.y_scale
    residual = refinement.residual
    ssr = residual.ssr(*refinement.full)                  # scaled units
    n = residual.n
    p = refinement.x.size
    dof = n - p
    rms_n = fs * math.sqrt(ssr / residual.sum_w)
    free_f0 = f0 is None
    names = (["f0_n"] if free_f0 else []) + ["a_rel", "b_rel" if v_lo is not None else "b_mm_s", "v0_mm_s"]

    def derived(x):
        f0x, a_rel, b = (x[0], x[1], x[2]) if free_f0 else (f0 / fs, x[0], x[1])
        out = ([f0x * fs] if free_f0 else []) + [a_rel]
        out.append(b * vs / v_lo if v_lo is not None else b * vs * 1e3)
        out.append(b / a_rel * vs * 1e3)
        return np.array(out)

    cov = None
    if dof > 0 and not refined.linear_limit:
        try:
            cov_x = ssr / dof * np.linalg.inv(refinement.gauss_newton)
            cov = propagate_covariance(derived, refinement.x, cov_x)
        except np.linalg.LinAlgError:
            cov = None
    values = derived(refinement.x)
    warnings = []
    text = runs_warning(residual.ordered_residuals(*refinement.full), residual.sst,
                        law="Hill's hyperbola (eq 2)", variable="velocity")
    if text:
        warnings.append(text)
    if refined.linear_limit:
        warnings.append("Hill's a and b ran off to the linear limit: the force falls linearly or faster than "
                        "linearly with velocity (no convex hyperbola fits), so Hill's law does not describe "
                        "these data; judge the measured points instead (no confidence intervals)")
    sst = residual.sst
    return FitQuality(n=n, dof=dof, rms_n=rms_n, rms=rms_n / refined.f0_n,
                      r2=1.0 - ssr / sst if sst > 0 else math.nan, parameters=tuple(names),
                      covariance=None if cov is None else tuple(tuple(float(v) for v in row) for row in cov),
                      ci95=t_intervals(names, values, cov, dof), warnings=tuple(warnings)), rms_n


def fit_eccentric_asymptote(velocity, force, *, f0, v_lo, a_rel, b_rel, slope_ratio=DEFAULT_SLOPE_RATIO,
                            weights=None, source=None) -> EccentricFit:
    """Fit the asymptote of the eccentric branch to lengthening samples.

    Parameters
    ----------
    velocity : array_like
        Velocity [m/s], negative (lengthening).
    force : array_like
        Force [N].
    f0 : float
        Isometric force F0 [N] the forces are normalized by.
    v_lo : float
        VLo [m/s] the velocities are normalized by (the given VLo, or the fitted V0).
    a_rel, b_rel : float
        Concentric Hill constants, which fix the slope at ``v = 0`` together with ``slope_ratio``.
    slope_ratio : float
        Eccentric/concentric slope ratio at ``v = 0`` (held fixed).
    weights : array_like, optional
    source : str, optional

    Returns
    -------
    EccentricFit
        ``f = f_asym - (f_asym - 1) b_e/(b_e - v)`` with ``f_asym >= 1`` fitted
        (:func:`actuator_design.models.force_velocity.eccentric_force`).
    """
    from scipy.optimize import least_squares

    V, F, w = as_samples(("velocity", "force"), (velocity, force), weights, source=source)
    if (V >= 0).any():
        raise ValidationError("eccentric samples must have negative velocity (lengthening)", source=source)
    v, y = V / v_lo, F / f0
    sw = np.ones_like(v) if w is None else np.sqrt(w)

    def residual(x):
        return sw * (y - eccentric_force(v, a_rel, b_rel, x[0], slope_ratio))

    result = least_squares(residual, [1.3], bounds=([1.0], [math.inf]), method="trf",
                           ftol=LEAST_SQUARES_TOL, xtol=LEAST_SQUARES_TOL, gtol=LEAST_SQUARES_TOL)
    if result.status <= 0:
        raise FitError(f"fit of the eccentric asymptote did not converge ({result.message})", source=source)
    n = v.size
    rms_n = f0 * math.sqrt(float(result.fun @ result.fun) / float((sw ** 2).sum()))
    ci = (math.nan, math.nan)
    if n > 1:
        jtj = float(result.jac[:, 0] @ result.jac[:, 0])
        if jtj > 0:
            half = t_quantile_975(n - 1) * math.sqrt(float(result.fun @ result.fun) / (n - 1) / jtj)
            ci = (float(result.x[0] - half), float(result.x[0] + half))
    return EccentricFit(float(result.x[0]), float(slope_ratio), n, rms_n, ci)


def fit_force_velocity(velocity, force, *, f0=None, v_lo=None, bounds=None, weights=None, refine=True,
                       slope_ratio=DEFAULT_SLOPE_RATIO, activation=None, source=None) -> ForceVelocityFit:
    """Fit Hill's law (eq 2) to force-velocity samples; eccentric samples fit the branch's asymptote.

    Parameters
    ----------
    velocity : array_like
        Velocity [m/s], shortening positive. ``V >= 0`` samples (isometric included, they anchor F0)
        fit Hill's law; ``V < 0`` samples the eccentric asymptote.
    force : array_like
        Force [N].
    f0 : float, optional
        Isometric force F0 [N] (FLo when the data are at Lo). Fitted when None.
    v_lo : float, optional
        VLo [m/s] for ``b_rel = b/VLo``. None: VLo = V0 and ``b_rel == a_rel`` by construction.
    bounds : None, str or mapping, optional
        None/``"none"``, an envelope name (``"klute2002"``: eq 3d-3e) or ``{"a_rel": (lo, hi), ...}``.
    weights : array_like, optional
        Relative weights (duplicated samples count as separate samples).
    refine : bool
        Refine the algebraic solution to the force residual (default). False reports the algebraic
        solution as the result.
    slope_ratio : float
        Eccentric/concentric slope ratio at ``v = 0`` held fixed in the eccentric fit.
    activation : float, optional
        Activation level label stored in the result.
    source : str, optional

    Returns
    -------
    ForceVelocityFit

    Raises
    ------
    ValidationError
        NaN/inf, too few or all-equal concentric velocities, non-positive ``f0``/``v_lo``.
    FitError
        Bounds that cannot be met, solver failure, no convergence.
    """
    V, F, w = as_samples(("velocity", "force"), (velocity, force), weights, source=source, check_finite=False)
    f0 = positive_or_none(f0, "f0", source)
    v_lo = positive_or_none(v_lo, "v_lo", source)
    box = _effective_box(resolve_bounds(bounds, FORCE_VELOCITY_PARAMS), v_lo)
    extremes = sample_extremes(V, F) if V.size else None
    if extremes is not None and not extremes.finite():
        for name, values in (("velocity", V), ("force", F)):
            check_finite_samples(name, values, source=source)
    all_concentric = w is None and extremes is not None and extremes.x_min >= 0
    if all_concentric:
        Vc, Fc, wc = V, F, None
    else:
        extremes = None
        concentric = V >= 0 if w is None else (V >= 0) & (w > 0)
        Vc, Fc = V[concentric], F[concentric]
        wc = None if w is None else w[concentric]
    if Vc.size == 0:
        raise ValidationError("no shortening (V >= 0) samples; Hill's law needs concentric data", source=source)
    with single_blas_thread(Vc.size):
        stats = reduce_force_velocity_checked(Vc, Fc, wc, bins=Vc.size > EXACT_REFINEMENT_SAMPLES,
                                              extremes=extremes, source=source)
        fit = _fit_concentric(stats, (Vc, Fc, wc), f0, v_lo, box, refine, activation, source)
    if all_concentric:
        return fit
    ecc = (V < 0) if w is None else (V < 0) & (w > 0)
    if not ecc.any():
        return fit
    refined = fit.refined
    vlo_ecc = v_lo if v_lo is not None else refined.v0_m_s
    eccentric = fit_eccentric_asymptote(V[ecc], F[ecc], f0=refined.f0_n, v_lo=vlo_ecc, a_rel=refined.a_rel,
                                        b_rel=refined.b_rel, slope_ratio=slope_ratio,
                                        weights=None if w is None else w[ecc], source=source)
    notes = fit.notes
    if not 1.2 <= eccentric.asymptote <= 1.8:
        notes = notes + (f"eccentric asymptote {eccentric.asymptote:.3g} F0 is outside the 1.2-1.8 F0 of the "
                         "muscle literature (1.3 in Klute et al. 2002)",)
    from dataclasses import replace

    return replace(fit, eccentric=eccentric, notes=notes)


def solve_force_velocity(stats: SufficientStats, *, f0=None, v_lo=None, bounds=None, refine=True, activation=None,
                         source=None) -> ForceVelocityFit:
    """Fit Hill's law (eq 2) from force-velocity statistics alone (streaming; no eccentric branch).

    Parameters
    ----------
    stats : SufficientStats
        From :func:`~.sufficient_stats.reduce_force_velocity` (with ``bins``, the default) over
        concentric samples (``V >= 0``), chunks merged.
    f0, v_lo, bounds, refine, activation, source
        As in :func:`fit_force_velocity`.

    Returns
    -------
    ForceVelocityFit
        ``eccentric`` is None. The refinement is evaluated on the velocity bins; a note gives the
        bound on its Taylor error at the solution.

    Raises
    ------
    ValidationError
        Statistics without bins, of another kind or with lengthening velocities.
    FitError
        As in :func:`fit_force_velocity`.
    """
    if stats.kind != "force_velocity" or stats.bins is None:
        raise ValidationError("solve_force_velocity needs force-velocity statistics reduced with bins=True",
                              source=source)
    if stats.x_min < 0:
        raise ValidationError(f"the statistics include lengthening velocities (down to {stats.x_min:g} m/s); "
                              "reduce only V >= 0 samples for Hill's law", source=source)
    f0 = positive_or_none(f0, "f0", source)
    v_lo = positive_or_none(v_lo, "v_lo", source)
    box = _effective_box(resolve_bounds(bounds, FORCE_VELOCITY_PARAMS), v_lo)
    return _fit_concentric(stats, None, f0, v_lo, box, refine, activation, source)


def _fit_concentric(stats: SufficientStats, samples, f0, v_lo, box: _Box, refine, activation, source):
    """Algebraic and refined Hill fits of concentric data; ``samples`` (V, F, w) or None (bins only)."""
    algebraic = _solve_algebraic(stats, f0, v_lo, box, source)
    notes = []
    if stats.bins is None:
        Vc, Fc, wc = samples
        residual = SampleResidual(Vc / stats.x_scale, Fc / stats.y_scale, wc)
    else:
        residual = BinnedResidual(stats)
    algebraic = _with_rms(algebraic, _force_rms(residual, algebraic, stats))
    if f0 is None and box.resolved.limits and algebraic.solver != "closed-form":
        notes.append("the algebraic stage held F0 at its unconstrained estimate c/b; the refinement fits it")
    if refine:
        refined, refinement = _refine(residual, algebraic, f0, v_lo, box, stats, source)
        if not residual.exact:
            bound = residual.taylor_bound(refinement.full[2])
            if bound > BINNED_TAYLOR_TOLERANCE and samples is not None:
                Vc, Fc, wc = samples
                exact = SampleResidual(Vc / stats.x_scale, Fc / stats.y_scale, wc)
                refined, refinement = _refine(exact, algebraic, f0, v_lo, box, stats, source,
                                              start=(refined.f0_n, refined.a_rel, refined.b_m_s))
                notes.append(f"b is {refined.b_m_s / stats.x_max:.3g} of the largest velocity, too small for "
                             f"the velocity bins (error bound {bound:.2g}): refined on the samples")
            else:
                notes.append(f"the force residual was evaluated on {residual.centres.size} velocity bins of width "
                             f"max|V|/{VELOCITY_BINS} (relative Taylor error bound {bound:.2g}); the runs test "
                             "uses the bins' mean residuals in velocity order")
    else:
        refined, refinement = _unrefined(residual, algebraic, f0, stats, source)
        notes.append("not refined: the result is the algebraic solution")
    quality, rms_n = _refined_quality(refinement, refined, f0, v_lo, stats)
    refined = _with_rms(refined, rms_n)
    findings = hill_findings(algebraic, refined)
    if refined.a_rel <= POSITIVE_FLOOR * 10:
        notes.append("a_rel reached 0: the data are not hyperbolic in the Hill sense")
    if v_lo is None:
        notes.append("b_rel is b/V0 with V0 = b*F0/a the fitted unloaded velocity, so b_rel equals a_rel by construction")
    if refined.active_bounds:
        notes.append("covariance and intervals ignore the active bounds")
    return ForceVelocityFit(refined=refined, algebraic=algebraic, f0_source="given" if f0 is not None else "fitted",
                            v_lo_m_s=v_lo, b_rel_equals_a_rel=v_lo is None,
                            velocity_min_m_s=stats.x_min, velocity_max_m_s=stats.x_max,
                            quality=quality, eccentric=None, status=refined.status,
                            bounds=box.resolved.to_dict(),
                            activation=None if activation is None else float(activation), notes=tuple(notes),
                            findings=findings)


def _with_rms(solution: HillSolution, rms_n: float) -> HillSolution:
    from dataclasses import replace

    return replace(solution, rms_n=float(rms_n))
