"""Force-velocity fit (eq 2): algebraic and refined solutions, bounds, eccentric branch, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import curve_fit, least_squares, lsq_linear

from actuator_design.errors import FitError, ValidationError
from actuator_design.models.force_velocity import hill_force
from actuator_design.work.fitting import fit_force_velocity, reduce_force_velocity, solve_force_velocity_algebraic
from fit_data import force_velocity_samples


def _reference_refined(V, F, *, f0=None, a_rel_box=(0.0, np.inf), b_box=None, start):
    """Independent force-residual fit: variables (F0, a_rel, V0), dogbox, finite-difference Jacobian."""
    f0_start, a_start, v0_start = start

    def model(x):
        F0, a_rel, v0 = (x if f0 is None else (f0, *x))
        return hill_force(V, F0, a_rel * F0, a_rel * v0)

    x0 = [a_start, v0_start] if f0 is not None else [f0_start, a_start, v0_start]
    lower = [a_rel_box[0], 1e-12] if f0 is not None else [1e-12, a_rel_box[0], 1e-12]
    upper = [a_rel_box[1], np.inf] if f0 is not None else [np.inf, a_rel_box[1], np.inf]
    x0 = np.clip(x0, np.array(lower) + 1e-9, np.array(upper) - 1e-9)
    res = least_squares(lambda x: F - model(x), x0, bounds=(lower, upper), method="dogbox", jac="3-point",
                        x_scale=np.abs(x0), ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=5000)
    F0, a_rel, v0 = (res.x if f0 is None else (f0, *res.x))
    return F0, a_rel, v0


@settings(max_examples=25, deadline=None)
@given(a_rel=st.floats(0.05, 0.8), v0=st.floats(0.01, 1.0), f0=st.floats(1.0, 1000.0),
       seed=st.integers(0, 2**16))
def test_refined_fit_recovers_parameters_and_agrees_with_an_independent_solver(a_rel, v0, f0, seed):
    V, F = force_velocity_samples(f0, a_rel, v0, seed=seed)
    fit = fit_force_velocity(V, F)
    r = fit.refined
    sd = dict(zip(fit.quality.parameters, np.sqrt(np.diag(np.array(fit.quality.covariance)))))
    assert abs(r.a_rel - a_rel) <= 6 * sd["a_rel"]
    assert abs(r.f0_n - f0) <= 6 * sd["f0_n"]
    assert abs(r.v0_m_s * 1e3 - v0 * 1e3) <= 6 * sd["v0_mm_s"]
    F0_ref, a_ref, v0_ref = _reference_refined(V, F, start=(r.f0_n * 1.01, r.a_rel * 1.05, r.v0_m_s * 0.97))
    np.testing.assert_allclose([r.f0_n, r.a_rel, r.v0_m_s], [F0_ref, a_ref, v0_ref], rtol=1e-6)
    assert r.b_rel == r.a_rel and fit.b_rel_equals_a_rel


@settings(max_examples=25, deadline=None)
@given(a_rel=st.floats(0.03, 0.8), v0=st.floats(0.01, 1.0), seed=st.integers(0, 2**16))
def test_bounded_fits_agree_with_scipy(a_rel, v0, seed):
    f0 = 50.0
    V, F = force_velocity_samples(f0, a_rel, v0, seed=seed)
    fit = fit_force_velocity(V, F, f0=f0, bounds="klute2002")
    # algebraic stage: F V = b (F0 - F) - a V, a in F0 [0.12, 0.41]
    A = np.column_stack([f0 - F, -V])
    ref = lsq_linear(A, F * V, bounds=([-np.inf, 0.12 * f0], [np.inf, 0.41 * f0]), method="bvls", tol=1e-15)
    np.testing.assert_allclose([fit.algebraic.b_m_s, fit.algebraic.a_n], ref.x, rtol=1e-6)
    assert {b.side for b in fit.algebraic.active_bounds} == {("lower", "upper")[int(m > 0)] for m in ref.active_mask if m}
    # refined stage
    r = fit.refined
    _, a_ref, v0_ref = _reference_refined(V, F, f0=f0, a_rel_box=(0.12, 0.41),
                                          start=(f0, min(max(r.a_rel, 0.13), 0.40), r.v0_m_s * 0.97))
    np.testing.assert_allclose([r.a_rel, r.v0_m_s], [a_ref, v0_ref], rtol=1e-6)
    assert 0.12 <= r.a_rel <= 0.41
    inside = 0.12 < a_rel < 0.41
    if not inside and abs(a_rel - 0.265) > 0.2:   # far outside: the bound must bind
        # with VLo = V0, b_rel == a_rel, so the b_rel bound binds together with the a_rel bound
        assert sorted(b.param for b in fit.active_bounds) == ["a_rel", "b_rel"]


def test_given_v_lo_makes_b_rel_independent_of_a_rel():
    V, F = force_velocity_samples(20.0, 0.3, 0.2, seed=3)
    fit = fit_force_velocity(V, F, f0=20.0, v_lo=0.25)
    assert not fit.b_rel_equals_a_rel
    assert fit.b_rel == pytest.approx(fit.refined.b_m_s / 0.25, rel=1e-12)
    assert fit.to_dict()["b_rel_reference"] == "v_lo"
    assert fit.refined.a_rel == pytest.approx(0.3, abs=0.02)


def test_b_rel_bound_with_v_lo_binds_on_b():
    V, F = force_velocity_samples(20.0, 0.3, 0.2, seed=3)          # b = 0.06 m/s
    fit = fit_force_velocity(V, F, f0=20.0, v_lo=0.1, bounds={"b_rel": (0.7, 0.9)})
    assert fit.b_rel == pytest.approx(0.7, abs=1e-9)
    assert [(b.param, b.side) for b in fit.active_bounds] == [("b_rel", "lower")]
    assert [(b.param, b.side) for b in fit.algebraic.active_bounds] == [("b_rel", "lower")]


def test_algebraic_solution_matches_linear_least_squares_and_differs_from_refined():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, noise=0.02, seed=4)
    fit = fit_force_velocity(V, F)
    A = np.column_stack([np.ones_like(V), -F, -V])
    c, b, a = np.linalg.lstsq(A, F * V, rcond=None)[0]
    np.testing.assert_allclose([fit.algebraic.a_n, fit.algebraic.b_m_s, fit.algebraic.f0_n], [a, b, c / b],
                               rtol=1e-9)
    assert fit.refined.rms_n <= fit.algebraic.rms_n
    assert fit.refined.a_n != pytest.approx(fit.algebraic.a_n, rel=1e-6)


def test_reduction_and_solve_are_callable_separately():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, seed=4)
    stats = reduce_force_velocity(V, F)
    bounds = {"a_rel": (0.3, 0.41)}                      # binds: the data have a_rel = 0.25
    alg = solve_force_velocity_algebraic(stats, f0=10.0, bounds=bounds)
    assert alg.objective == "algebraic" and alg.solver == "CLARABEL"
    assert alg.a_rel == pytest.approx(0.3, abs=1e-12)
    assert alg.a_n == pytest.approx(fit_force_velocity(V, F, f0=10.0, bounds=bounds).algebraic.a_n, rel=1e-12)


def test_covariance_matches_curve_fit():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, n=80, noise=0.02, seed=5)
    fit = fit_force_velocity(V, F, f0=10.0, v_lo=0.1)
    popt, pcov = curve_fit(lambda v, a_rel, b_rel: hill_force(v, 10.0, a_rel * 10.0, b_rel * 0.1), V, F,
                           p0=[0.3, 0.3])
    np.testing.assert_allclose([fit.a_rel, fit.b_rel], popt, rtol=1e-6)
    cov = np.array(fit.quality.covariance)[:2, :2]
    np.testing.assert_allclose(cov, pcov, rtol=1e-4)


def test_eccentric_samples_fit_the_asymptote_separately():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, n=200, eccentric=100, asymptote=1.5, noise=0.002, seed=6)
    fit = fit_force_velocity(V, F)
    assert fit.quality.n == 200                       # concentric samples only
    assert fit.eccentric.n == 100
    assert fit.eccentric.asymptote == pytest.approx(1.5, abs=0.01)
    assert fit.eccentric.ci95[0] < fit.eccentric.asymptote < fit.eccentric.ci95[1]
    assert fit.velocity_min_m_s == 0.0


def test_linear_force_velocity_warns_about_residual_structure():
    rng = np.random.default_rng(2)
    V = np.linspace(0, 0.1, 100)
    F = 10.0 * (1 - V / 0.12) ** 0.5 + rng.normal(0, 0.01, V.size)      # concave: not a Hill hyperbola
    fit = fit_force_velocity(V, F)
    assert any("residuals are systematic" in w for w in fit.quality.warnings)


def test_hill_data_gives_no_warning():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, seed=7)
    assert fit_force_velocity(V, F).quality.warnings == ()


def test_non_overlapping_a_and_b_bounds_without_v_lo_are_a_fit_error():
    V, F = force_velocity_samples(10.0, 0.25, 0.1)
    with pytest.raises(FitError, match=r"a_rel in \[0.1, 0.2\].*b_rel in \[0.3, 0.4\].*--v-lo"):
        fit_force_velocity(V, F, bounds={"a_rel": (0.1, 0.2), "b_rel": (0.3, 0.4)})


@pytest.mark.parametrize("V, F, kwargs, match", [
    ([0.01, 0.02], [5.0, 4.0], {}, "fewer concentric"),
    ([0.02] * 6, [5.0, 4.0, 5.0, 4.0, 5.0, 4.0], {}, "all 6 concentric velocities are equal"),
    ([-0.01, -0.02, -0.03], [11.0, 12.0, 12.5], {}, "no shortening"),
    ([0.0, 0.01, np.nan], [10.0, 8.0, 6.0], {}, "NaN/inf"),
    ([0.0, 0.01, 0.02], [10.0, 8.0, 6.0], {"f0": -1.0}, "f0 must be positive"),
])
def test_invalid_input_is_a_validation_error(V, F, kwargs, match):
    with pytest.raises(ValidationError, match=match):
        fit_force_velocity(V, F, **kwargs)


@pytest.mark.parametrize("factor", [1e-6, 1e6])
def test_rescaled_units_give_the_same_normalized_parameters(factor):
    V, F = force_velocity_samples(10.0, 0.25, 0.1, seed=8)
    base = fit_force_velocity(V, F, bounds="klute2002")
    scaled = fit_force_velocity(V * factor, F * factor, bounds="klute2002")
    np.testing.assert_allclose([scaled.a_rel, scaled.b_rel], [base.a_rel, base.b_rel], rtol=1e-7)
    assert scaled.refined.f0_n == pytest.approx(base.refined.f0_n * factor, rel=1e-7)


def test_unrefined_result_is_the_algebraic_solution():
    V, F = force_velocity_samples(10.0, 0.25, 0.1, seed=9)
    fit = fit_force_velocity(V, F, refine=False)
    assert fit.refined.a_n == fit.algebraic.a_n and "not refined" in " ".join(fit.notes)
    assert fit.refined.rms_n == pytest.approx(fit.algebraic.rms_n, rel=1e-12)
