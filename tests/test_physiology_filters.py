"""R's zero-state filtfilt and pracma's findpeaks, against independent re-statements."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from actuator_design.work.physiology.cycles import find_peaks_pracma
from actuator_design.work.physiology.filters import butterworth, workloopr_smooth, zero_state_filtfilt


def _butter2(w: float):
    """Second-order Butterworth low-pass by the bilinear transform with prewarping, written out."""
    k = math.tan(math.pi * w / 2)
    norm = 1 / (1 + math.sqrt(2) * k + k * k)
    b = [k * k * norm, 2 * k * k * norm, k * k * norm]
    a = [1.0, 2 * (k * k - 1) * norm, (1 - math.sqrt(2) * k + k * k) * norm]
    return b, a


def _difference_equation(b, a, x):
    """Direct-form filtering from a zero state, one sample at a time (R's signal::filter with no init)."""
    y = []
    for n in range(len(x)):
        acc = sum(b[k] * x[n - k] for k in range(len(b)) if n - k >= 0)
        acc -= sum(a[k] * y[n - k] for k in range(1, len(a)) if n - k >= 0)
        y.append(acc / a[0])
    return y


def _r_filtfilt(b, a, x):
    """signal 0.7's filtfilt: y = filter(c(x, zeros(2·max(la, lb)))); rev(filter(rev(y)))[seq_along(x)]."""
    y = _difference_equation(b, a, list(x) + [0.0] * (2 * max(len(a), len(b))))
    return _difference_equation(b, a, y[::-1])[::-1][: len(x)]


def test_butterworth_matches_the_written_out_coefficients():
    b, a = butterworth(2, 0.05)
    rb, ra = _butter2(0.05)
    assert np.allclose(b, rb, rtol=1e-12) and np.allclose(a, ra, rtol=1e-12)


def test_zero_state_filtfilt_matches_the_restatement_and_is_not_scipys():
    rng = np.random.default_rng(1)
    t = np.arange(600) / 1000.0
    x = 0.5 + np.sin(2 * np.pi * 7 * t) + rng.normal(0, 0.05, t.size)
    b, a = _butter2(0.05)
    ours = zero_state_filtfilt(np.array(b), np.array(a), x)
    assert np.allclose(ours, _r_filtfilt(b, a, x), rtol=0, atol=1e-12)
    assert np.allclose(workloopr_smooth(x), ours, atol=1e-12)
    # the start is pulled towards zero, unlike scipy's odd-extension filtfilt; the middle agrees
    theirs = signal.filtfilt(b, a, x)
    assert abs(ours[0] - theirs[0]) > 0.05
    assert np.allclose(ours[200:400], theirs[200:400], atol=1e-3)


def _runs_peaks(x, q):
    """Peaks by walking the signal: >= q strict rises then >= q strict falls, greedy, no overlap."""
    steps = [1 if x[i + 1] > x[i] else -1 if x[i + 1] < x[i] else 0 for i in range(len(x) - 1)]
    out, i = [], 0
    while i < len(steps):
        j = i
        while j < len(steps) and steps[j] == 1:
            j += 1
        k = j
        while k < len(steps) and steps[k] == -1:
            k += 1
        if j - i >= q and k - j >= q:
            out.append((i + int(np.argmax(x[i:k + 1])), i, k))
            i = k
        else:
            i = max(i + 1, j if j > i else i + 1)
    return out


@pytest.mark.parametrize("q", [1, 3, 20])
def test_pracma_peaks_match_a_walk_over_the_runs(q):
    rng = np.random.default_rng(q)
    x = workloopr_smooth(np.sin(np.linspace(0, 12 * np.pi, 1500)) + rng.normal(0, 0.02, 1500))
    x[700:703] = x[700]  # a flat stretch breaks a run, as zeros do in pracma
    peaks = find_peaks_pracma(x, q)
    assert list(zip(peaks.peak, peaks.start, peaks.end)) == _runs_peaks(x, q)
