"""Generators of simulated force-length and force-velocity samples for the fitting tests."""

from __future__ import annotations

import numpy as np

from actuator_design.models.force_length import force_length
from actuator_design.models.force_velocity import eccentric_force, hill_force


def parabola_from_vertex(k1: float, l_peak: float) -> tuple[float, float, float]:
    """Eq (1) constants with curvature ``k1`` and vertex at ``l_peak`` that satisfy f(1) = 1."""
    k2 = -2.0 * k1 * l_peak
    k3 = 1.0 - k1 - k2
    return k1, k2, k3


def force_length_samples(k, lo, f_lo, *, n=200, noise=0.005, seed=0, l_range=(0.7, 1.2)):
    """Lengths [m] and forces [N] from eq (1) with Gaussian noise of ``noise * f_lo``."""
    rng = np.random.default_rng(seed)
    l = rng.uniform(*l_range, n)
    force = f_lo * force_length(l, *k) + rng.normal(0.0, noise * f_lo, n)
    return l * lo, force


def force_velocity_samples(f0, a_rel, v0, *, n=200, noise=0.005, seed=0, eccentric=0, asymptote=1.4):
    """Velocities [m/s] and forces [N] from Hill's law (and the eccentric branch for ``eccentric`` samples)."""
    rng = np.random.default_rng(seed)
    b = a_rel * v0
    V = rng.uniform(0.0, 0.95 * v0, n)
    V[: max(n // 20, 1)] = 0.0                      # some isometric samples anchor F0
    F = hill_force(V, f0, a_rel * f0, b)
    if eccentric:
        Ve = -rng.uniform(0.02 * v0, v0, eccentric)
        Fe = f0 * eccentric_force(Ve / v0, a_rel, a_rel, asymptote)
        V, F = np.concatenate([V, Ve]), np.concatenate([F, Fe])
    return V, F + rng.normal(0.0, noise * f0, V.size)
