"""Force-length fit (eq 1): recovery, agreement with scipy on the full data, invariances, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import curve_fit, lsq_linear, minimize

from actuator_design.errors import FitError, ValidationError
from actuator_design.work.fitting import fit_force_length, reduce_chunks, reduce_force_length, solve_force_length
from actuator_design.work.fitting.dpp import solve_constrained_lsq
from fit_data import force_length_samples, parabola_from_vertex

KLUTE = {"k1": (-13.5, -4.5), "k2": (9.0, 28.2), "k3": (-14.0, -3.5)}
LO, FLO = 0.027, 0.29           # rat row of Table 1: 27.0 mm, 0.29 N


def _k(fit):
    return np.array([fit.k1, fit.k2, fit.k3])


def _lsq_linear_reference(length, force, lo, f_lo, bounds):
    l = length / lo
    A = np.column_stack([l * l, l, np.ones_like(l)])
    lower = [bounds.get(p, (-np.inf, np.inf))[0] for p in ("k1", "k2", "k3")]
    upper = [bounds.get(p, (-np.inf, np.inf))[1] for p in ("k1", "k2", "k3")]
    return lsq_linear(A, force / f_lo, bounds=(lower, upper), method="bvls", tol=1e-15)


def _close(actual, expected, rtol=1e-6):
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * np.max(np.abs(expected)))


# Curvature and vertex both inside and well outside the eq 3 envelope.
curvatures = st.floats(-25.0, -2.0)
vertices = st.floats(0.85, 1.15)


@settings(max_examples=40, deadline=None)
@given(k1=curvatures, l_peak=vertices, seed=st.integers(0, 2**16))
def test_recovers_parameters_within_six_standard_deviations(k1, l_peak, seed):
    k_true = parabola_from_vertex(k1, l_peak)
    length, force = force_length_samples(k_true, LO, FLO, seed=seed)
    fit = fit_force_length(length, force, lo=LO, f0=FLO)
    sd = np.sqrt(np.diag(np.array(fit.quality.covariance)))
    assert np.all(np.abs(_k(fit) - k_true) <= 6 * sd)
    assert fit.solver == "closed-form" and fit.active_bounds == ()


@settings(max_examples=40, deadline=None)
@given(k1=curvatures, l_peak=vertices, seed=st.integers(0, 2**16))
def test_bounded_fit_agrees_with_lsq_linear_and_reports_its_active_bounds(k1, l_peak, seed):
    k_true = parabola_from_vertex(k1, l_peak)
    length, force = force_length_samples(k_true, LO, FLO, seed=seed)
    fit = fit_force_length(length, force, lo=LO, f0=FLO, bounds="klute2002")
    ref = _lsq_linear_reference(length, force, LO, FLO, KLUTE)
    _close(_k(fit), ref.x)
    expected_active = {(p, "lower" if m < 0 else "upper")
                       for p, m in zip(("k1", "k2", "k3"), ref.active_mask) if m != 0}
    assert {(b.param, b.side) for b in fit.active_bounds} == expected_active
    for b in fit.active_bounds:
        assert b.bound == KLUTE[b.param][0 if b.side == "lower" else 1] and b.dual > 0


def test_outside_envelope_data_hits_the_bounds():
    k_true = parabola_from_vertex(-20.0, 1.0)          # k1 = -20 < -13.5
    length, force = force_length_samples(k_true, LO, FLO, seed=3)
    fit = fit_force_length(length, force, lo=LO, f0=FLO, bounds="klute2002")
    assert fit.k1 == pytest.approx(-13.5, abs=1e-9)
    assert ("k1", "lower") in {(b.param, b.side) for b in fit.active_bounds}
    assert fit.solver == "CLARABEL" and fit.status == "optimal"


def test_unknown_lo_and_flo_match_numpy_polyfit_vertex():
    k_true = parabola_from_vertex(-8.0, 1.05)
    length, force = force_length_samples(k_true, LO, FLO, seed=5)
    fit = fit_force_length(length, force)
    c2, c1, c0 = np.polyfit(length, force, 2)
    lo_ref = -c1 / (2 * c2)
    flo_ref = c0 - c1 * c1 / (4 * c2)
    assert fit.lo_source == "vertex" and fit.f0_source == "peak"
    assert fit.lo_m == pytest.approx(lo_ref, rel=1e-9)
    assert fit.f0_n == pytest.approx(flo_ref, rel=1e-9)
    _close(_k(fit), [c2 * lo_ref**2 / flo_ref, c1 * lo_ref / flo_ref, c0 / flo_ref], rtol=1e-8)
    assert fit.l_peak == pytest.approx(1.0, abs=1e-12) and fit.f_peak == pytest.approx(1.0, abs=1e-12)


def test_covariance_matches_curve_fit():
    k_true = parabola_from_vertex(-8.0, 1.0)
    length, force = force_length_samples(k_true, LO, FLO, n=60, noise=0.02, seed=9)
    fit = fit_force_length(length, force, lo=LO, f0=FLO)
    popt, pcov = curve_fit(lambda l, a, b, c: a * l * l + b * l + c, length / LO, force / FLO)
    _close(_k(fit), popt, rtol=1e-8)
    _close(np.array(fit.quality.covariance), pcov, rtol=1e-6)
    assert fit.quality.dof == 57 and fit.quality.n == 60


def test_fitted_flo_at_given_lo_with_bounds_agrees_with_slsqp():
    # FLo unknown: k1 + k2 + k3 = 1 and the k box become homogeneous linear constraints.
    k_true = parabola_from_vertex(-20.0, 1.02)
    length, force = force_length_samples(k_true, LO, FLO, seed=11)
    fit = fit_force_length(length, force, lo=LO, bounds="klute2002")
    l = length / LO
    A = np.column_stack([l * l, l, np.ones_like(l)])
    scale = np.abs(force).max()

    cons = []
    for i, p in enumerate(("k1", "k2", "k3")):
        lo_b, hi_b = KLUTE[p]
        cons.append({"type": "ineq", "fun": lambda c, i=i, lo_b=lo_b: c[i] - lo_b * c.sum()})
        cons.append({"type": "ineq", "fun": lambda c, i=i, hi_b=hi_b: hi_b * c.sum() - c[i]})
    c0 = np.array(k_true) * FLO / scale
    ref = minimize(lambda c: np.sum((A @ c - force / scale) ** 2), c0, constraints=cons, method="SLSQP",
                   options={"ftol": 1e-16, "maxiter": 1000})
    k_ref = ref.x / ref.x.sum()
    _close(_k(fit), k_ref, rtol=1e-6)
    assert fit.f0_n == pytest.approx(ref.x.sum() * scale, rel=1e-6)
    assert fit.k1 + fit.k2 + fit.k3 == pytest.approx(1.0, abs=1e-12)
    assert fit.f0_source == "fit at Lo"


@pytest.mark.parametrize("factor", [1e-6, 1e6])
def test_rescaled_units_give_the_same_normalized_parameters(factor):
    k_true = parabola_from_vertex(-7.0, 0.97)
    length, force = force_length_samples(k_true, LO, FLO, seed=2)
    base = fit_force_length(length, force, bounds="klute2002")
    scaled = fit_force_length(length * factor, force * factor, bounds="klute2002")
    _close(_k(scaled), _k(base), rtol=1e-9)
    assert scaled.lo_m == pytest.approx(base.lo_m * factor, rel=1e-9)
    assert scaled.f0_n == pytest.approx(base.f0_n * factor, rel=1e-9)


def test_reordering_samples_does_not_change_the_fit():
    length, force = force_length_samples(parabola_from_vertex(-15.0, 1.0), LO, FLO, seed=4)
    perm = np.random.default_rng(0).permutation(length.size)
    a = fit_force_length(length, force, lo=LO, f0=FLO, bounds="klute2002")
    b = fit_force_length(length[perm], force[perm], lo=LO, f0=FLO, bounds="klute2002")
    _close(_k(b), _k(a), rtol=1e-10)


def test_duplicated_samples_count_as_weight_two():
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, n=50, seed=6)
    dup = fit_force_length(np.r_[length, length[:10]], np.r_[force, force[:10]], lo=LO, f0=FLO)
    weights = np.ones(50)
    weights[:10] = 2.0
    weighted = fit_force_length(length, force, lo=LO, f0=FLO, weights=weights)
    _close(_k(dup), _k(weighted), rtol=1e-10)
    assert dup.quality.n == 60 and weighted.quality.n == 50


def test_chunked_reduction_equals_one_pass():
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, n=1000, seed=7)
    chunks = [(length[i:i + 137], force[i:i + 137]) for i in range(0, 1000, 137)]
    whole = solve_force_length(reduce_force_length(length, force), lo=LO, f0=FLO)
    streamed = solve_force_length(reduce_chunks(chunks, reduce_force_length), lo=LO, f0=FLO)
    _close(_k(streamed), _k(whole), rtol=1e-10)
    assert streamed.quality.n == 1000
    assert streamed.quality.rms_n == pytest.approx(whole.quality.rms_n, rel=1e-8)


def test_rms_and_r2_match_direct_residuals():
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, seed=8)
    fit = fit_force_length(length, force, lo=LO, f0=FLO)
    l = length / LO
    resid = force - FLO * (fit.k1 * l * l + fit.k2 * l + fit.k3)
    assert fit.quality.rms_n == pytest.approx(np.sqrt(np.mean(resid**2)), rel=1e-8)
    r2 = 1 - np.sum(resid**2) / np.sum((force - force.mean()) ** 2)
    assert fit.quality.r2 == pytest.approx(r2, rel=1e-10)


def test_monotonic_mckibben_curve_warns_about_residual_structure():
    # Saturating force rise over the length range: a parabola fits it, systematically wrong.
    rng = np.random.default_rng(1)
    length = np.linspace(0.15, 0.20, 80)
    force = 300.0 * (1 - np.exp(-(length - 0.145) / 0.004)) + rng.normal(0, 0.5, length.size)
    fit = fit_force_length(length, force, lo=0.2, f0=300.0)
    assert any("residuals are systematic" in w for w in fit.quality.warnings)


def test_vertex_outside_the_data_warns_that_lo_is_extrapolated():
    k_true = parabola_from_vertex(-5.0, 1.0)
    length, force = force_length_samples(k_true, LO, FLO, seed=1, l_range=(0.7, 0.9))
    fit = fit_force_length(length, force, lo=LO, f0=FLO)
    assert any("outside the measured lengths" in w for w in fit.quality.warnings)


def test_clean_parabola_gives_no_warning():
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, seed=12)
    assert fit_force_length(length, force, lo=LO, f0=FLO).quality.warnings == ()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_samples_are_rejected(bad):
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, n=20)
    force[3] = bad
    with pytest.raises(ValidationError, match="NaN/inf.*sample 3"):
        fit_force_length(length, force)


@pytest.mark.parametrize("length, force, match", [
    ([0.02, 0.03], [0.1, 0.2], "fewer force-length samples"),
    ([0.027] * 5, [0.28, 0.29, 0.3, 0.29, 0.28], "all 5 lengths are equal"),
    (0.027 * (1 + np.linspace(-9e-4, 9e-4, 30)), np.linspace(0.28, 0.29, 30), "within 0.1%"),
    ([0.02, 0.03, 0.02, 0.03, 0.02], [0.1, 0.2, 0.1, 0.2, 0.1], "do not determine"),
])
def test_degenerate_designs_are_validation_errors(length, force, match):
    with pytest.raises(ValidationError, match=match):
        fit_force_length(length, force, lo=0.027, f0=0.29)


def test_convex_data_with_unknown_lo_is_a_fit_error():
    length = np.linspace(0.15, 0.2, 30)
    force = 4000.0 * (length - 0.12) ** 2
    with pytest.raises(FitError, match="not concave.*--lo"):
        fit_force_length(length, force)


def test_bounds_that_contradict_k_sum_are_a_fit_error():
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO, seed=3)
    bounds = {"k1": (-13.5, -4.5), "k2": (9.0, 10.0), "k3": (-14.0, -12.0)}
    with pytest.raises(FitError, match=r"k1 in \[-13.5, -4.5\].*k1 \+ k2 \+ k3 = 1"):
        fit_force_length(length, force, lo=LO, bounds=bounds)


def test_infeasible_solver_status_is_a_fit_error_naming_the_bounds():
    R = np.eye(2)
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    h = np.array([-1.0, -1.0])                       # x <= -1 and x >= 1
    with pytest.raises(FitError, match="infeasible.*my bounds"):
        solve_constrained_lsq(R, np.zeros(2), G, h, describe_bounds="my bounds")


@pytest.mark.parametrize("bounds, match", [
    ({"k9": (0, 1)}, "unknown bound parameter"),
    ({"k1": (1, 0)}, "lo 1 > hi 0"),
    ("nonesuch", "unknown envelope"),
])
def test_malformed_bounds_are_validation_errors(bounds, match):
    length, force = force_length_samples(parabola_from_vertex(-9.0, 1.0), LO, FLO)
    with pytest.raises(ValidationError, match=match):
        fit_force_length(length, force, lo=LO, f0=FLO, bounds=bounds)


def test_open_sided_bound_binds_only_where_given():
    length, force = force_length_samples(parabola_from_vertex(-20.0, 1.0), LO, FLO, seed=2)
    fit = fit_force_length(length, force, lo=LO, f0=FLO, bounds={"k1": (-10.0, None)})
    ref = _lsq_linear_reference(length, force, LO, FLO, {"k1": (-10.0, np.inf)})
    _close(_k(fit), ref.x)
    assert [(b.param, b.side) for b in fit.active_bounds] == [("k1", "lower")]
    assert fit.bounds == {"name": "custom", "bounds": {"k1": [-10.0, None]}}


def _enumerated_homogeneous_fit(length, force, lo, bounds):
    """Exact reference for FLo = F(Lo): enumerate active sets of lo_i S <= c_i <= hi_i S, S = sum(c)."""
    from itertools import combinations

    l = length / lo
    A = np.column_stack([l * l, l, np.ones_like(l)])
    rows = []
    for i, p in enumerate(("k1", "k2", "k3")):
        lo_b, hi_b = bounds[p]
        e_i = np.eye(3)[i]
        rows += [lo_b * np.ones(3) - e_i, e_i - hi_b * np.ones(3)]      # rows @ c <= 0
    rows = np.array(rows)
    best = None
    for size in range(3):
        for active in combinations(range(len(rows)), size):
            if size:
                null = np.linalg.svd(rows[list(active)])[2][size:].T          # basis of {c: B c = 0}
            else:
                null = np.eye(3)
            z = np.linalg.lstsq(A @ null, force, rcond=None)[0]
            c = null @ z
            if (rows @ c <= 1e-9 * np.abs(c).max()).all() and c.sum() > 0:
                cost = np.sum((A @ c - force) ** 2)
                if best is None or cost < best[0]:
                    best = (cost, c)
    return best[1] / best[1].sum(), best[1].sum()


@settings(max_examples=30, deadline=None)
@given(k1=curvatures, l_peak=vertices, seed=st.integers(0, 2**16))
def test_fitted_flo_with_bounds_agrees_with_active_set_enumeration(k1, l_peak, seed):
    length, force = force_length_samples(parabola_from_vertex(k1, l_peak), LO, FLO, seed=seed)
    fit = fit_force_length(length, force, lo=LO, bounds="klute2002")
    k_ref, flo_ref = _enumerated_homogeneous_fit(length, force, LO, KLUTE)
    _close(_k(fit), k_ref)
    assert fit.f0_n == pytest.approx(flo_ref, rel=1e-6)


@settings(max_examples=30, deadline=None)
@given(k1=curvatures, l_peak=vertices, seed=st.integers(0, 2**16))
def test_unknown_lo_and_flo_with_bounds_always_solve_within_the_bounds(k1, l_peak, seed):
    length, force = force_length_samples(parabola_from_vertex(k1, l_peak), LO, FLO, seed=seed)
    fit = fit_force_length(length, force, bounds="klute2002")
    for p, (lo_b, hi_b) in KLUTE.items():
        assert lo_b - 1e-9 <= getattr(fit, p) <= hi_b + 1e-9
    assert fit.k1 + fit.k2 + fit.k3 == pytest.approx(1.0, abs=1e-9)
