"""The small constrained least-squares problem both fits hand to cvxpy, cached and DPP-parametrized.

Problem
-------
.. math:: \\min_\\theta \\|R\\theta - q\\|^2 \\quad \\text{s.t.} \\quad G\\theta \\le h

with ``R`` the upper Cholesky factor of the (scaled) Gram matrix ``X^T W X`` and
``q = R^{-T} X^T W y``; the objective equals the weighted residual sum of squares up to a constant.
``R``, ``q``, ``G`` and ``h`` are :class:`cvxpy.Parameter` objects, so the problem is DPP: cvxpy
canonicalizes it once per shape ``(p, m)`` and later fits only refill the parameters
(README, "Fitting" and "Performance").

When the unconstrained minimizer already satisfies every constraint it is the answer (no bound
binds; ``solver="closed-form (no bound binds)"``). Otherwise the solver is Clarabel with tolerances of
1e-12 (retried at Clarabel's defaults if it reports insufficient progress). Its answer is then *polished*: the constraints
with a positive dual are treated as equalities and the equality-constrained least-squares problem is
solved exactly (KKT system). The polished point is kept when it is feasible and its multipliers are
non-negative, which makes results agree with other exact solvers to ~1e-12 instead of the
interior-point tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from actuator_design.errors import FitError

CLARABEL_SETTINGS = {
    "tol_gap_abs": 1e-12,
    "tol_gap_rel": 1e-12,
    "tol_feas": 1e-12,
    "tol_ktratio": 1e-10,
    "max_iter": 200,
}

#: A dual above this (relative to the objective's scale) marks a constraint as active.
ACTIVE_DUAL_TOLERANCE = 1e-9


@dataclass(frozen=True)
class QPSolution:
    """Solution of the small problem.

    Attributes
    ----------
    theta : numpy.ndarray
        Minimizer in the scaled variables.
    duals : numpy.ndarray
        Multipliers of ``G theta <= h`` (>= 0), zeros when there are no constraints.
    active : numpy.ndarray of bool
        Constraints whose multiplier is positive (the bound binds).
    status : str
        cvxpy status (``"optimal"``), or ``"optimal"`` for the closed-form unconstrained solve.
    solver : str
        ``"CLARABEL"`` or ``"closed-form"``.
    """

    theta: np.ndarray
    duals: np.ndarray
    active: np.ndarray
    status: str
    solver: str


@lru_cache(maxsize=32)
def _problem(p: int, m: int):
    import cvxpy as cp

    theta = cp.Variable(p)
    R = cp.Parameter((p, p))
    q = cp.Parameter(p)
    G = cp.Parameter((m, p))
    h = cp.Parameter(m)
    constraint = G @ theta <= h
    problem = cp.Problem(cp.Minimize(cp.sum_squares(R @ theta - q)), [constraint])
    return problem, theta, R, q, G, h, constraint


def cholesky_factor(gram: np.ndarray, *, what: str) -> np.ndarray:
    """Upper Cholesky factor of a Gram matrix, or ValidationError when it is numerically singular.

    Parameters
    ----------
    gram : numpy.ndarray
        Symmetric positive semidefinite matrix (scaled features).
    what : str
        What the columns stand for, for the message (``"lengths"``).
    """
    from actuator_design.errors import ValidationError

    eig = np.linalg.eigvalsh(gram)
    if eig[-1] <= 0 or eig[0] <= 1e-12 * eig[-1]:
        cond = np.inf if eig[0] <= 0 else eig[-1] / eig[0]
        raise ValidationError(f"the {what} do not determine the parameters (Gram matrix condition "
                              f"{cond:.3g}); measure at more distinct {what}")
    return np.linalg.cholesky(gram).T


def solve_constrained_lsq(R: np.ndarray, q: np.ndarray, G: np.ndarray | None, h: np.ndarray | None,
                          *, describe_bounds: str) -> QPSolution:
    """Minimize ``||R theta - q||^2`` subject to ``G theta <= h``.

    Parameters
    ----------
    R : numpy.ndarray
        Upper-triangular, non-singular, shape (p, p).
    q : numpy.ndarray
        Shape (p,).
    G, h : numpy.ndarray or None
        Linear inequality constraints, shapes (m, p) and (m,); None for an unconstrained solve,
        which is done in closed form.
    describe_bounds : str
        One-line description of the bounds behind ``G, h``, named in a FitError.

    Returns
    -------
    QPSolution

    Raises
    ------
    FitError
        Any status but ``"optimal"`` (infeasible, inaccurate, unbounded, solver error).
    """
    p = R.shape[0]
    theta_free = np.linalg.solve(R, q)
    if G is None or len(G) == 0:
        return QPSolution(theta_free, np.zeros(0), np.zeros(0, dtype=bool), "optimal", "closed-form")
    if (G @ theta_free <= h).all():
        # The unconstrained minimizer is feasible, hence optimal with all multipliers zero.
        return QPSolution(theta_free, np.zeros(len(G)), np.zeros(len(G), dtype=bool), "optimal",
                          "closed-form (no bound binds)")
    import cvxpy as cp

    row_norm = np.linalg.norm(G, axis=1)
    row_norm[row_norm == 0] = 1.0
    problem, theta_var, R_par, q_par, G_par, h_par, constraint = _problem(p, len(G))
    R_par.value, q_par.value, G_par.value, h_par.value = R, q, G / row_norm[:, None], h / row_norm
    try:
        problem.solve(solver=cp.CLARABEL, **CLARABEL_SETTINGS)
    except cp.error.SolverError:
        # Clarabel stops with "insufficient progress" when 1e-12 is below what the data allow;
        # its default tolerances are then polished to an exact active-set solution below.
        try:
            problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise FitError(f"solver Clarabel failed ({exc}) under {describe_bounds}; "
                           "check the bounds and the data") from exc
    status = problem.status
    if status != cp.OPTIMAL:
        hint = ("the bounds cannot be met together; widen or drop them" if "infeasible" in status
                else "the problem is badly scaled or degenerate; check the data and the bounds")
        raise FitError(f"fit status '{status}' under {describe_bounds}: {hint}")
    theta = np.asarray(theta_var.value, dtype=float)
    duals = np.maximum(np.asarray(constraint.dual_value, dtype=float), 0.0) / row_norm
    scale = max(1.0, float(np.abs(q).max()) ** 2)
    active = duals > ACTIVE_DUAL_TOLERANCE * scale
    theta, duals = _polish(R, q, G, h, theta, duals, active)
    return QPSolution(theta, duals, active, status, "CLARABEL")


def _polish(R, q, G, h, theta, duals, active):
    """Exact solution on the active set, kept only when feasible with non-negative multipliers."""
    A = G[active]
    p = R.shape[0]
    if len(A) >= p + 1 or (len(A) and np.linalg.matrix_rank(A) < len(A)):
        return theta, duals
    H = R.T @ R
    g = R.T @ q
    kkt = np.block([[2 * H, A.T], [A, np.zeros((len(A), len(A)))]])
    rhs = np.concatenate([2 * g, h[active]])
    try:
        sol = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        return theta, duals
    candidate, multipliers = sol[:p], sol[p:]
    slack = G @ candidate - h
    tol = 1e-9 * max(1.0, float(np.abs(h).max()))
    if (slack > tol).any() or (multipliers < -1e-9 * max(1.0, float(np.abs(multipliers).max(initial=0)))).any():
        return theta, duals
    polished = np.zeros_like(duals)
    polished[active] = np.maximum(multipliers, 0.0)
    return candidate, polished
