"""Bounded Gauss-Newton / Levenberg-Marquardt for least-squares problems in a handful of variables.

Each iteration minimizes the damped Gauss-Newton model ``g^T d + 1/2 d^T (G + lambda diag G) d``
over the box ``lower - x <= d <= upper - x`` *exactly*: in <= 3 variables the box-constrained
quadratic program is solved by trying the unconstrained minimizer, then every assignment of the
variables to {free, at lower, at upper} is a candidate (at most 3^p small linear solves), the previous
iteration's first; the candidate that meets the KKT conditions is the minimizer (strictly convex
problem), so usually one or two solves suffice. The step is
accepted when the actual decrease is at least 1e-4 of the predicted one (lambda is then divided by
5, down to pure Gauss-Newton), else lambda grows 4-fold. Iterates stay feasible, so variables sit
exactly on the bounds that bind.

Convergence: an accepted step with ``|d_i| <= xtol (|x_i| + typical_i)`` for every i, or a predicted
decrease below ``ftol_abs`` (the caller's rounding floor of the cost) together with an actual one that
is not worse than that floor. No scipy.optimize: the overhead per iteration is a few microseconds plus
one evaluation of the cost.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BoxResult:
    """Outcome of :func:`minimize_box_least_squares`.

    Attributes
    ----------
    x : numpy.ndarray
        Minimizer (inside the box).
    cost : float
        ``1/2`` weighted residual sum of squares at ``x``.
    gradient : numpy.ndarray
        Gradient of the cost at ``x``.
    gauss_newton : numpy.ndarray
        ``J^T W J`` at ``x``.
    at_bound : numpy.ndarray of int
        -1 where ``x`` is on its lower bound, +1 on its upper bound, 0 inside.
    iterations : int
    converged : bool
    message : str
    """

    x: np.ndarray
    cost: float
    gradient: np.ndarray
    gauss_newton: np.ndarray
    at_bound: np.ndarray
    iterations: int
    converged: bool
    message: str


def _model_value(G, g, d):
    return float(g @ d + 0.5 * d @ G @ d)


def _states(p: int, hint):
    """Active-set assignments (0 free, -1 lower, +1 upper): the hint first, then the rest."""
    if hint is not None:
        yield tuple(hint)
    for state in itertools.product((0, -1, 1), repeat=p):
        if state != hint:
            yield state


def box_quadratic_step(G: np.ndarray, g: np.ndarray, lo: np.ndarray, hi: np.ndarray, hint=None):
    """Exact minimizer of ``g^T d + 1/2 d^T G d`` over ``lo <= d <= hi`` (G positive definite, p <= 3).

    Candidates are the active-set assignments (free / at lower / at upper), the hint first; the
    first candidate meeting the KKT conditions (free part inside the box, multipliers of the fixed
    part of the right sign) is the unique minimizer. If rounding makes none pass, the feasible
    candidate of least model value is returned.

    Parameters
    ----------
    G : numpy.ndarray
        Symmetric positive definite, shape (p, p).
    g : numpy.ndarray
        Shape (p,).
    lo, hi : numpy.ndarray
        Box, ``lo <= 0 <= hi``; infinite sides allowed.
    hint : tuple of int, optional
        Active set to try first (the previous iteration's).

    Returns
    -------
    d : numpy.ndarray
        The step, inside the box.
    state : tuple of int
        Its active set.
    """
    p = g.size
    scale = float(np.abs(g).max(initial=0.0)) + 1e-300
    best, best_state, best_value = np.zeros(p), (0,) * p, math.inf
    for state in _states(p, None if hint is None else tuple(hint)):
        d = np.zeros(p)
        fixed = np.array([s_ != 0 for s_ in state])
        finite = True
        for j, side in enumerate(state):
            if side:
                d[j] = lo[j] if side < 0 else hi[j]
                finite = finite and math.isfinite(d[j])
        if not finite:
            continue
        free = ~fixed
        if free.any():
            rhs = -(g[free] + G[np.ix_(free, fixed)] @ d[fixed])
            try:
                d[free] = np.linalg.solve(G[np.ix_(free, free)], rhs)
            except np.linalg.LinAlgError:
                continue
            if (d[free] < lo[free]).any() or (d[free] > hi[free]).any():
                continue
        q = g + G @ d
        tol = 1e-12 * (scale + float(np.abs(q).max()))
        side = np.array(state)
        if not ((q[side < 0] >= -tol).all() and (q[side > 0] <= tol).all()):
            value = _model_value(G, g, d)
            if value < best_value:
                best, best_state, best_value = d, state, value
            continue
        return d, state
    return best, best_state


def minimize_box_least_squares(evaluate, x0, lower, upper, *, typical, xtol: float = 1e-12,
                               ftol_abs: float = 0.0, max_iter: int = 200) -> BoxResult:
    """Minimize a least-squares cost over a box by bounded Levenberg-Marquardt (module doc).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(x) -> (cost, gradient, gauss_newton)``; cost NaN (others None) where undefined.
    x0 : array_like
        Start (clipped into the box); the cost must be defined there.
    lower, upper : array_like
        Bounds; ``-inf``/``inf`` for open sides.
    typical : array_like
        Typical magnitude of each variable, added to ``|x_i|`` in the step test.
    xtol : float
        Relative step tolerance.
    ftol_abs : float
        Rounding floor of the cost: predicted decreases below it end the iteration.
    max_iter : int
        Iteration limit (accepted and rejected steps).

    Returns
    -------
    BoxResult
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    typical = np.asarray(typical, dtype=float)
    x = np.clip(np.asarray(x0, dtype=float), lower, upper)
    cost, grad, G = evaluate(x)
    if not math.isfinite(cost):
        return BoxResult(x, cost, grad, G, np.zeros(x.size, dtype=int), 0, False,
                         "the cost is not defined at the start")
    lam, converged, message, it, state = 0.0, False, "iteration limit reached", 0, None
    for it in range(1, max_iter + 1):
        diag = np.maximum(np.diag(G), 1e-12 * max(float(np.max(np.diag(G))), 1e-300))
        d, state = box_quadratic_step(G + lam * np.diag(diag), grad, lower - x, upper - x, hint=state)
        predicted = -_model_value(G, grad, d)
        x_new = np.clip(x + d, lower, upper)
        small_step = bool((np.abs(x_new - x) <= xtol * (np.abs(x) + typical)).all())
        if predicted <= 0 or (small_step and lam == 0.0):
            converged, message = True, "Gauss-Newton step below tolerance" if predicted > 0 else "no descent direction"
            break
        new = evaluate(x_new)
        actual = cost - new[0] if math.isfinite(new[0]) else -math.inf
        floor = predicted <= ftol_abs
        if actual >= 1e-4 * predicted or (floor and actual >= -ftol_abs):
            x, (cost, grad, G) = x_new, new
            if small_step or floor:
                converged = True
                message = "step below tolerance" if small_step else "predicted decrease below the cost's rounding"
                break
            lam = 0.0 if lam < 1e-10 else lam / 5.0
        else:
            lam = max(4.0 * lam, 1e-8)
            if lam > 1e16:
                message = "damping diverged: no decrease along any step"
                break
    at_bound = np.where(x <= lower, -1, np.where(x >= upper, 1, 0))
    return BoxResult(x, float(cost), grad, G, at_bound, it, converged, message)
