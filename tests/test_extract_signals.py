"""The extraction's signal helpers against numpy's own functions, on trial-shaped signals."""

import warnings

import numpy as np
import pytest

from actuator_design.work.extract.signals import drift, mean, median, percentiles, run_bounds, runs, std

RATE_HZ = 1000.0


def _plateau(rng, n: int) -> np.ndarray:
    """A force plateau [N]: 120 N, a slow creep, load-cell noise and a 35 Hz servo ripple."""
    t = np.arange(n) / RATE_HZ
    return 120.0 + 0.8 * t + 0.05 * np.sin(2 * np.pi * 35.0 * t) + rng.normal(0, 0.05, n)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 21, 250, 251])
def test_median_is_numpys(n):
    rng = np.random.default_rng(n)
    for _ in range(20):
        x = _plateau(rng, n)
        assert median(x) == np.median(x)                  # the same order statistics, bit for bit


@pytest.mark.parametrize("where", [0, 5, -1])
def test_median_of_data_with_nan_is_nan(where):
    x = _plateau(np.random.default_rng(4), 40)
    x[where] = np.nan
    assert np.isnan(median(x)) and np.isnan(np.median(x))


def test_median_of_nothing_is_nan_as_numpy_says():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert np.isnan(median(np.empty(0)))
    assert caught                                          # numpy's "mean of empty slice"


@pytest.mark.parametrize("n", [2, 3, 50, 350])
def test_drift_is_the_least_squares_line_change(n):
    rng = np.random.default_rng(n)
    t = 0.35 + np.arange(n) / RATE_HZ                      # a window that starts mid-trial
    f = _plateau(rng, n)
    want = np.polyfit(t - t[0], f, 1)[0] * (t[-1] - t[0])
    assert drift(t, f) == pytest.approx(want, rel=1e-9, abs=1e-12)


def test_drift_of_a_single_instant_is_zero():
    assert drift(np.array([0.1, 0.1]), np.array([1.0, 2.0])) == 0.0
    assert drift(np.array([0.1]), np.array([1.0])) == 0.0


def _tied(rng, n: int) -> np.ndarray:
    """A servo's length [m] read through a 16-bit converter: few distinct values, many ties."""
    return np.round((0.12 + 2e-4 * rng.standard_normal(n)) / 5e-5) * 5e-5


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 21, 100, 101, 250, 251, 549, 550])
@pytest.mark.parametrize("make", [_plateau, _tied])
def test_percentiles_are_numpys_bit_for_bit(n, make):
    rng = np.random.default_rng(1000 + n)
    qs = [0, 1, 2.5, 25, 50, 75, 97.5, 99, 100] + list(rng.uniform(0, 100, 6))
    for _ in range(25):
        x = make(rng, n)
        got = percentiles(x, qs)
        want = np.percentile(x, qs)
        assert all(g == w for g, w in zip(got, want)), (n, got, want)   # exact, not approximate
        assert percentiles(x, [1, 99]) == tuple(np.percentile(x, [1, 99]))


def test_percentiles_leave_their_input_alone():
    x = _plateau(np.random.default_rng(7), 300)
    before = x.copy()
    percentiles(x, [1, 99])
    assert np.array_equal(x, before)


@pytest.mark.parametrize("where", [0, 17, -1])
def test_percentiles_of_data_with_nan_are_nan(where):
    x = _plateau(np.random.default_rng(5), 60)
    x[where] = np.nan
    assert all(np.isnan(percentiles(x, [1, 50, 99]))) and all(np.isnan(np.percentile(x, [1, 50, 99])))


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8, 9, 100, 127, 128, 129, 350, 551])
def test_mean_and_std_are_numpys_bit_for_bit(n):
    rng = np.random.default_rng(2000 + n)
    for _ in range(25):
        x = _plateau(rng, n + 1)[rng.integers(0, 2):][:n]   # also odd offsets into the buffer
        assert mean(x) == np.mean(x)
        assert std(x) == np.std(x)
        if x.size > 1:
            assert std(x, ddof=1) == np.std(x, ddof=1)
        mask = x > np.median(x)
        assert mean(mask) == np.mean(mask)                # shares of samples, as the classifier takes them


def test_mean_and_std_of_too_few_samples_are_nan_as_numpy_says():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert np.isnan(mean(np.empty(0))) and np.isnan(std(np.ones(1), ddof=1))


@pytest.mark.parametrize("seed", range(6))
def test_runs_are_the_true_stretches(seed):
    rng = np.random.default_rng(seed)
    mask = rng.random(rng.integers(1, 400)) < rng.uniform(0.05, 0.95)
    want, start = [], None
    for i, m in enumerate(list(mask) + [False]):           # a plain loop as the independent reference
        if m and start is None:
            start = i
        elif not m and start is not None:
            want.append((start, i))
            start = None
    assert runs(mask) == want
    assert runs(np.zeros(0, bool)) == [] and runs(np.ones(5, bool)) == [(0, 5)]


def test_run_bounds_are_the_runs_as_arrays():
    mask = np.random.default_rng(11).random(300) < 0.4
    starts, stops = run_bounds(mask)
    assert starts.dtype == stops.dtype == np.intp and list(zip(starts.tolist(), stops.tolist())) == runs(mask)
    assert all(mask[a:b].all() and (a == 0 or not mask[a - 1]) and (b == mask.size or not mask[b])
               for a, b in runs(mask))
