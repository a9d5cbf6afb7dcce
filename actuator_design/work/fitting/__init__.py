"""Fitting Klute et al. (2002) eq (1) and Hill's eq (2) to bench data, convexly and fast.

Each fit reduces its samples to sufficient statistics in one O(n) pass (chunk-able,
:mod:`.sufficient_stats`) and solves a 2-3 variable problem (:mod:`.dpp`, cvxpy with Clarabel,
DPP-cached). The force-velocity fit then refines to the force residual with a small bounded
Gauss-Newton (:mod:`.box_gauss_newton`), on the samples or, for large n, on velocity bins kept by the
same reduction pass (:mod:`.hill_residual`). :mod:`.table` applies both to
a tidy bench table, per activation level.
"""

from actuator_design.work.fitting.bounds import resolve_bounds
from actuator_design.work.fitting.force_length_fit import fit_force_length, solve_force_length
from actuator_design.work.fitting.force_velocity_fit import (
    fit_eccentric_asymptote,
    fit_force_velocity,
    solve_force_velocity,
    solve_force_velocity_algebraic,
)
from actuator_design.work.fitting.sufficient_stats import (
    SufficientStats,
    reduce_chunks,
    reduce_force_length,
    reduce_force_velocity,
)

__all__ = [
    "SufficientStats",
    "fit_eccentric_asymptote",
    "fit_force_length",
    "fit_force_velocity",
    "reduce_chunks",
    "reduce_force_length",
    "reduce_force_velocity",
    "resolve_bounds",
    "solve_force_length",
    "solve_force_velocity",
    "solve_force_velocity_algebraic",
]
