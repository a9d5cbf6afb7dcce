"""The fused blocked reductions: moments against direct sums, reference choice, NaN/inf, BLAS threads."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear
from threadpoolctl import threadpool_info

import actuator_design.work.fitting.sufficient_stats as sufficient_stats
from actuator_design.errors import ValidationError
from actuator_design.work.blas_threads import MIN_LIMITED_SAMPLES, single_blas_thread
from actuator_design.work.fitting import fit_force_length, fit_force_velocity, reduce_force_length, reduce_force_velocity
from fit_data import force_length_samples, force_velocity_samples

LO, FLO = 0.027, 0.29


def _rig_force_length(n, seed=3):
    """A length ramp with servo wobble and noisy forces, as a bench rig streams it [m, N]."""
    rng = np.random.default_rng(seed)
    ramp = np.linspace(0.7, 1.2, n) + 0.002 * np.sin(np.arange(n) * 0.37)
    force = FLO * (-6.79 * ramp * ramp + 14.69 * ramp - 6.88) + 0.004 * FLO * rng.standard_normal(n)
    return ramp * LO, force


def _direct_moments(stats, length, force, weights):
    t = (length - stats.x_ref) / stats.x_scale
    y = (force - stats.y_ref) / stats.y_scale
    Z = np.column_stack([t ** k for k in range(5)] + [y])
    w = np.ones_like(t) if weights is None else weights
    return (Z * w[:, None]).T @ Z


@pytest.mark.parametrize("n", [7, 1000, 3 * sufficient_stats.POWER_BLOCK_ROWS + 11])
@pytest.mark.parametrize("weighted", [False, True])
def test_force_length_moments_equal_direct_sums(n, weighted):
    length, force = _rig_force_length(n)
    weights = np.random.default_rng(1).uniform(0.0, 2.0, n) if weighted else None
    if weighted:
        weights[::5] = 0.0                  # zero-weight samples are left out of sums and extremes
    stats = reduce_force_length(length, force, weights)
    keep = slice(None) if weights is None else weights > 0
    L, F = length[keep], force[keep]
    W = None if weights is None else weights[keep]
    expected = _direct_moments(stats, L, F, W)
    np.testing.assert_allclose(stats.moments, expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())
    assert (stats.x_min, stats.x_max, stats.y_min, stats.y_max) == (L.min(), L.max(), F.min(), F.max())
    half = 0.5 * (L.max() - L.min())
    assert 0.5 * half <= stats.x_scale <= 2.0 * half
    assert np.log2(stats.x_scale).is_integer() and np.log2(stats.y_scale).is_integer()


def test_subsample_that_misrepresents_the_data_is_redone_with_exact_means():
    stride = 50
    n = sufficient_stats.REFERENCE_SAMPLES * stride
    phase = (np.arange(n) % stride) / (stride - 1)           # every strided sample sees phase 0
    l = 0.7 + 0.5 * phase
    rng = np.random.default_rng(5)
    force = FLO * (-6.79 * l * l + 14.69 * l - 6.88) + 0.003 * FLO * rng.standard_normal(n)
    length = l * LO
    stats = reduce_force_length(length, force)
    half = 0.5 * (length.max() - length.min())
    assert 0.5 * half <= stats.x_scale <= 2.0 * half
    assert abs(stats.x_ref - length.mean()) < 1e-12 * LO
    fit = fit_force_length(length, force, lo=LO, f0=FLO)
    X = np.column_stack([l * l, l, np.ones_like(l)])
    reference = lsq_linear(X, force / FLO, method="bvls", tol=1e-15).x
    np.testing.assert_allclose([fit.k1, fit.k2, fit.k3], reference, rtol=1e-9)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_sample_past_the_first_block_is_named(bad):
    length, force = _rig_force_length(100_000)
    force[70_001] = bad                  # off the reference subsample's stride, in a later block
    with pytest.raises(ValidationError, match=r"force has 1 NaN/inf value\(s\), first at sample 70001"):
        reduce_force_length(length, force)


def test_non_finite_eccentric_velocity_is_refused_before_the_concentric_selection():
    V, F = force_velocity_samples(300.0, 0.3, 0.5, n=50_000, eccentric=500)
    V[-3] = np.nan                       # dropped silently by a V >= 0 selection
    with pytest.raises(ValidationError, match=r"velocity has 1 NaN/inf value\(s\), first at sample 50497"):
        fit_force_velocity(V, F, f0=300.0)


def test_force_velocity_moments_equal_direct_sums():
    V, F = force_velocity_samples(300.0, 0.3, 0.5, n=200_003, noise=0.01)
    stats = reduce_force_velocity(V, F)
    v, f = V / stats.x_scale, F / stats.y_scale
    Z = np.column_stack([np.ones_like(v), v, f, f * v])
    expected = Z.T @ Z
    np.testing.assert_allclose(stats.moments, expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())
    assert stats.x_scale == np.abs(V).max() and stats.y_scale == np.abs(F).max()


def _blas_threads():
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def test_single_blas_thread_limits_inside_and_restores_after():
    before = _blas_threads()
    assert before, "numpy links a BLAS that threadpoolctl sees"
    with single_blas_thread():
        assert set(_blas_threads()) == {1}
    with single_blas_thread(MIN_LIMITED_SAMPLES - 1):
        assert _blas_threads() == before            # small problems are left alone
    assert _blas_threads() == before


def test_reduction_runs_its_blocks_on_one_blas_thread(monkeypatch):
    seen = []
    original = sufficient_stats._force_length_pass

    def spy(*args):
        seen.append(set(_blas_threads()))
        return original(*args)

    monkeypatch.setattr(sufficient_stats, "_force_length_pass", spy)
    length, force = force_length_samples((-6.79, 14.69, -6.88), LO, FLO, n=MIN_LIMITED_SAMPLES)
    reduce_force_length(length, force)
    assert seen == [{1}]
