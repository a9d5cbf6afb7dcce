"""Hill refinement on velocity bins (large n), the bounded Gauss-Newton step, streaming statistics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import curve_fit, least_squares, lsq_linear

from actuator_design.models.force_velocity import hill_force
from actuator_design.work.fitting import fit_force_velocity, reduce_chunks, reduce_force_velocity
from actuator_design.work.fitting.box_gauss_newton import box_quadratic_step
from actuator_design.work.fitting.force_velocity_fit import EXACT_REFINEMENT_SAMPLES, solve_force_velocity
from fit_data import force_velocity_samples

LARGE = 200_000


def _scipy_force_fit(V, F, *, f0=None, a_box=(0.0, np.inf), start):
    """Independent refinement on the full data: least_squares (trf) in (F0, a_rel, b), analytic Jacobian."""
    def unpack(x):
        return (x[0], x[1], x[2]) if f0 is None else (f0, x[0], x[1])

    def residual(x):
        F0, a_rel, b = unpack(x)
        return hill_force(V, F0, a_rel * F0, b) - F

    def jacobian(x):
        F0, a_rel, b = unpack(x)
        d = V + b
        cols = [F0 * (b / d - 1.0), F0 * (1 + a_rel) * V / d ** 2]
        if f0 is None:
            cols = [(1 + a_rel) * b / d - a_rel] + cols
        return np.stack(cols, axis=1)

    lower = [a_box[0], 1e-12] if f0 is not None else [1e-12, a_box[0], 1e-12]
    upper = [a_box[1], np.inf] if f0 is not None else [np.inf, a_box[1], np.inf]
    x0 = np.clip(start if f0 is None else start[1:], np.array(lower) + 1e-9, np.array(upper) - 1e-9)
    res = least_squares(residual, x0, jac=jacobian, bounds=(lower, upper), method="trf", x_scale=np.abs(x0),
                        ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=2000)
    return unpack(res.x)


@pytest.mark.parametrize("f0, bounds, a_rel, a_box", [
    (None, None, 0.25, (0.0, np.inf)),
    (50.0, "klute2002", 0.25, (0.12, 0.41)),     # bounds inactive
    (50.0, "klute2002", 0.08, (0.12, 0.41)),     # a_rel bound binds
])
def test_binned_refinement_agrees_with_scipy_on_the_full_data(f0, bounds, a_rel, a_box):
    V, F = force_velocity_samples(50.0, a_rel, 0.3, n=LARGE, noise=0.01, seed=11)
    fit = fit_force_velocity(V, F, f0=f0, bounds=bounds)
    r = fit.refined
    assert "velocity bins" in r.solver                        # the binned path ran
    F0_ref, a_ref, b_ref = _scipy_force_fit(V, F, f0=f0, a_box=a_box,
                                            start=np.array([r.f0_n * 1.01, min(max(r.a_rel * 1.05, 0.125), 0.4),
                                                            r.b_m_s * 0.97]))
    np.testing.assert_allclose([r.f0_n, r.a_rel, r.b_m_s], [F0_ref, a_ref, b_ref], rtol=1e-8)
    binding = a_rel < a_box[0]
    assert [(b.param, b.side) for b in fit.active_bounds][:1] == ([("a_rel", "lower")] if binding else [])


def test_binned_quality_matches_the_full_data():
    V, F = force_velocity_samples(10.0, 0.3, 0.2, n=LARGE, noise=0.01, seed=12)
    fit = fit_force_velocity(V, F, f0=10.0, v_lo=0.2)
    popt, pcov = curve_fit(lambda v, a_rel, b_rel: hill_force(v, 10.0, a_rel * 10.0, b_rel * 0.2), V, F,
                           p0=[0.3, 0.3])
    np.testing.assert_allclose([fit.a_rel, fit.b_rel], popt, rtol=1e-6)
    np.testing.assert_allclose(np.array(fit.quality.covariance)[:2, :2], pcov, rtol=1e-4)
    resid = F - hill_force(V, 10.0, popt[0] * 10.0, popt[1] * 0.2)
    assert fit.quality.rms_n == pytest.approx(np.sqrt(np.mean(resid ** 2)), rel=1e-6)
    assert fit.quality.r2 == pytest.approx(1 - np.sum(resid ** 2) / np.sum((F - F.mean()) ** 2), rel=1e-8)
    assert fit.quality.n == LARGE and fit.quality.warnings == ()
    assert any("velocity bins" in n for n in fit.notes)


def test_binned_runs_test_flags_a_curve_that_is_not_a_hyperbola():
    rng = np.random.default_rng(2)
    V = rng.uniform(0, 0.1, LARGE)
    F = 10.0 * (1 - V / 0.12) ** 0.5 + rng.normal(0, 0.01, V.size)
    fit = fit_force_velocity(V, F)
    assert "velocity bins" in fit.refined.solver
    assert any("residuals are systematic" in w for w in fit.quality.warnings)


def test_small_b_is_refined_on_the_samples():
    V, F = force_velocity_samples(10.0, 0.01, 0.5, n=EXACT_REFINEMENT_SAMPLES + 5000, noise=0.002, seed=13)
    fit = fit_force_velocity(V, F)
    assert fit.refined.solver == "bounded Gauss-Newton (samples)"
    assert any("refined on the samples" in n for n in fit.notes)
    r = fit.refined
    ref = _scipy_force_fit(V, F, start=np.array([r.f0_n * 1.01, r.a_rel * 1.05, r.b_m_s * 0.97]))
    np.testing.assert_allclose([r.f0_n, r.a_rel, r.b_m_s], ref, rtol=1e-6)


def test_chunked_bins_merge_to_the_whole():
    V, F = force_velocity_samples(10.0, 0.3, 0.2, n=30_000, seed=14)
    w = np.random.default_rng(0).uniform(0.5, 2.0, V.size)
    first = reduce_force_velocity(V[:1000] * 0.5, F[:1000], w[:1000])       # a smaller first chunk: grid grows
    whole = reduce_force_velocity(np.r_[V[:1000] * 0.5, V[1000:]], F, w, reference=first)
    merged = first.merge(reduce_force_velocity(V[1000:], F[1000:], w[1000:], reference=first))
    np.testing.assert_allclose(merged.bins.moments, whole.bins.moments, rtol=1e-12, atol=1e-12)
    assert merged.bins.first == whole.bins.first
    plain = reduce_force_velocity(np.r_[V[:1000] * 0.5, V[1000:]], F, w, reference=first, bins=False)
    np.testing.assert_allclose(whole.moments, plain.moments, rtol=1e-12)        # moment matrix from the bins


def test_solve_from_streamed_statistics_matches_the_fit_on_samples():
    V, F = force_velocity_samples(20.0, 0.3, 0.2, n=LARGE, noise=0.01, seed=15)
    chunks = [(V[i:i + 50_000], F[i:i + 50_000]) for i in range(0, V.size, 50_000)]
    streamed = solve_force_velocity(reduce_chunks(chunks, reduce_force_velocity), bounds="klute2002")
    direct = fit_force_velocity(V, F, bounds="klute2002")
    np.testing.assert_allclose([streamed.refined.f0_n, streamed.a_rel, streamed.refined.v0_m_s],
                               [direct.refined.f0_n, direct.a_rel, direct.refined.v0_m_s], rtol=1e-8)
    assert streamed.quality.n == direct.quality.n == LARGE


def test_solve_needs_binned_concentric_statistics():
    from actuator_design.errors import ValidationError

    V, F = force_velocity_samples(20.0, 0.3, 0.2, n=500, eccentric=20, seed=16)
    with pytest.raises(ValidationError, match="bins=True"):
        solve_force_velocity(reduce_force_velocity(V, F, bins=False))
    with pytest.raises(ValidationError, match="lengthening"):
        solve_force_velocity(reduce_force_velocity(V, F))


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**16), p=st.integers(1, 3))
def test_box_quadratic_step_is_the_exact_box_minimizer(seed, p):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(p + 2, p))
    G = M.T @ M + 1e-3 * np.eye(p)
    g = rng.normal(size=p) * 3
    lo = -rng.uniform(0, 1, p)
    hi = rng.uniform(0, 1, p)
    lo[rng.uniform(size=p) < 0.3] = -np.inf
    hi[rng.uniform(size=p) < 0.3] = np.inf
    d, state = box_quadratic_step(G, g, lo, hi)
    R = np.linalg.cholesky(G).T                       # g^T d + 1/2 d^T G d = 1/2 |R d + R^-T g|^2 + const
    ref = lsq_linear(R, -np.linalg.solve(R.T, g), bounds=(lo, hi), method="bvls", tol=1e-14)
    np.testing.assert_allclose(d, ref.x, rtol=1e-8, atol=1e-10)
    assert all((s < 0) == np.isclose(d[j], lo[j]) for j, s in enumerate(state) if s < 0)
