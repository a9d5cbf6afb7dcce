"""Numerical robustness of the fits (property tests): the normalized parameters do not depend on the
units of the data (scaled by 1e-6 or 1e6: µm vs m, mN vs kN), nor on the order of the samples;
duplicated samples count as separate samples, i.e. like weight 2 (work/fitting/sufficient_stats.py);
and length ranges too narrow to fit eq (1) (all samples within 0.1 % of Lo) are refused.

Tolerances: unit scaling and reordering change the sums only by rounding, so parameters agree to
1e-7 relative (force-length) and 1e-6 (force-velocity, iteratively refined); duplicate-vs-weight
agrees to the same.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from actuator_design.errors import ValidationError
from actuator_design.work.fitting import fit_force_length, fit_force_velocity
from fit_data import force_length_samples, force_velocity_samples, parabola_from_vertex

PROPERTY = settings(max_examples=25, deadline=None)
SCALES = st.sampled_from([1e-6, 1.0, 1e6])
FL_RTOL, FV_RTOL = 1e-7, 1e-6


@st.composite
def force_length_data(draw):
    """Noisy eq (1) samples [m, N] from random constants, Lo, FLo and noise."""
    k = parabola_from_vertex(draw(st.floats(-8.0, -3.0)), draw(st.floats(0.9, 1.1)))
    lo, f_lo = draw(st.floats(0.02, 0.5)), draw(st.floats(1.0, 2000.0))
    n, noise, seed = draw(st.integers(12, 80)), draw(st.floats(0.0, 0.01)), draw(st.integers(0, 2**16))
    return force_length_samples(k, lo, f_lo, n=n, noise=noise, seed=seed)


@st.composite
def force_velocity_data(draw):
    """Noisy Hill samples [m/s, N], some isometric, optionally with eccentric samples."""
    f0, a_rel, v0 = draw(st.floats(1.0, 2000.0)), draw(st.floats(0.1, 0.6)), draw(st.floats(0.05, 2.0))
    n, seed = draw(st.integers(20, 80)), draw(st.integers(0, 2**16))
    eccentric = draw(st.sampled_from([0, 10]))
    return force_velocity_samples(f0, a_rel, v0, n=n, noise=draw(st.floats(0.0, 0.01)), seed=seed,
                                  eccentric=eccentric)


def _fl(fit) -> np.ndarray:
    return np.array([fit.k1, fit.k2, fit.k3, fit.l_peak, fit.f_peak])


def _fv(fit) -> np.ndarray:
    values = [fit.refined.a_rel, fit.refined.b_rel, fit.algebraic.a_rel]
    if fit.eccentric is not None:
        values.append(fit.eccentric.asymptote)
    return np.array(values)


def _close(a, b, rtol) -> None:
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.max(np.abs(a)))


@PROPERTY
@given(data=force_length_data(), length_scale=SCALES, force_scale=SCALES)
def test_force_length_parameters_do_not_depend_on_units(data, length_scale, force_scale):
    L, F = data
    base = fit_force_length(L, F)
    scaled = fit_force_length(L * length_scale, F * force_scale)
    _close(_fl(scaled), _fl(base), FL_RTOL)
    assert scaled.lo_m == pytest.approx(base.lo_m * length_scale, rel=FL_RTOL)
    assert scaled.f0_n == pytest.approx(base.f0_n * force_scale, rel=FL_RTOL)


@PROPERTY
@given(data=force_velocity_data(), velocity_scale=SCALES, force_scale=SCALES)
def test_force_velocity_parameters_do_not_depend_on_units(data, velocity_scale, force_scale):
    V, F = data
    base = fit_force_velocity(V, F)
    scaled = fit_force_velocity(V * velocity_scale, F * force_scale)
    _close(_fv(scaled), _fv(base), FV_RTOL)
    assert scaled.refined.f0_n == pytest.approx(base.refined.f0_n * force_scale, rel=FV_RTOL)
    assert scaled.refined.b_m_s == pytest.approx(base.refined.b_m_s * velocity_scale, rel=FV_RTOL)


@PROPERTY
@given(data=force_length_data(), seed=st.integers(0, 2**16))
def test_reordering_force_length_samples_does_not_change_the_fit(data, seed):
    L, F = data
    order = np.random.default_rng(seed).permutation(L.size)
    _close(_fl(fit_force_length(L[order], F[order])), _fl(fit_force_length(L, F)), FL_RTOL)


@PROPERTY
@given(data=force_velocity_data(), seed=st.integers(0, 2**16))
def test_reordering_force_velocity_samples_does_not_change_the_fit(data, seed):
    V, F = data
    order = np.random.default_rng(seed).permutation(V.size)
    _close(_fv(fit_force_velocity(V[order], F[order])), _fv(fit_force_velocity(V, F)), FV_RTOL)


@PROPERTY
@given(data=force_length_data(), picks=st.lists(st.integers(0, 10**6), min_size=1, max_size=10, unique=True))
def test_a_duplicated_force_length_sample_counts_as_weight_two(data, picks):
    L, F = data
    chosen = np.unique(np.array(picks) % L.size)
    weights = np.ones(L.size)
    weights[chosen] = 2.0
    duplicated = fit_force_length(np.concatenate([L, L[chosen]]), np.concatenate([F, F[chosen]]))
    weighted = fit_force_length(L, F, weights=weights)
    plain = fit_force_length(L, F)
    _close(_fl(duplicated), _fl(weighted), FL_RTOL)
    assert duplicated.quality.n == L.size + chosen.size
    # Duplicating every sample doubles every weight, which leaves the fit unchanged.
    _close(_fl(fit_force_length(np.tile(L, 2), np.tile(F, 2))), _fl(plain), FL_RTOL)


@PROPERTY
@given(data=force_velocity_data(), picks=st.lists(st.integers(0, 10**6), min_size=1, max_size=10, unique=True))
def test_a_duplicated_force_velocity_sample_counts_as_weight_two(data, picks):
    V, F = data
    chosen = np.unique(np.array(picks) % V.size)
    weights = np.ones(V.size)
    weights[chosen] = 2.0
    duplicated = fit_force_velocity(np.concatenate([V, V[chosen]]), np.concatenate([F, F[chosen]]))
    weighted = fit_force_velocity(V, F, weights=weights)
    _close(_fv(duplicated), _fv(weighted), FV_RTOL)
    _close(_fv(fit_force_velocity(np.tile(V, 2), np.tile(F, 2))), _fv(fit_force_velocity(V, F)), FV_RTOL)


@PROPERTY
@given(lo=st.floats(1e-6, 1e3), relative_span=st.floats(1e-9, 9.9e-4), n=st.integers(3, 200),
       f_lo=st.floats(1e-3, 1e6), seed=st.integers(0, 2**16))
def test_lengths_within_a_tenth_of_a_percent_of_lo_are_refused(lo, relative_span, n, f_lo, seed):
    rng = np.random.default_rng(seed)
    l_rel = 1.0 + relative_span * (rng.permutation(np.linspace(-0.5, 0.5, n)))
    force = f_lo * (-6.25 * l_rel**2 + 12.5 * l_rel - 5.25) * (1 + 1e-3 * rng.standard_normal(n))
    with pytest.raises(ValidationError, match=r"within 0\.1%.*measure over a wider length range") as info:
        fit_force_length(l_rel * lo, force, source="narrow.csv")
    assert info.value.one_line().startswith("narrow.csv: ")


@pytest.mark.parametrize("relative_span", [0.02, 0.5])
def test_a_wide_enough_length_range_is_fitted(relative_span):
    """The refusal above is about the range, not the data: noise-free samples over 2 % or 50 % fit."""
    l_rel = 1.0 + relative_span * np.linspace(-0.5, 0.5, 21)
    fit = fit_force_length(l_rel * 0.15, 400.0 * (-6.25 * l_rel**2 + 12.5 * l_rel - 5.25))
    np.testing.assert_allclose([fit.k1, fit.k2, fit.k3], [-6.25, 12.5, -5.25], rtol=1e-6)
