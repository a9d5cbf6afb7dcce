"""Signal helpers shared by the protocol extractors: noise level, smoothing, derivative, steady runs.

The statistics (:func:`median`, :func:`percentiles`, :func:`mean`, :func:`std`) give numpy's values bit
for bit on 1-D float data, with the same arithmetic in the same order, without numpy's general-axis
machinery: on a trial's few hundred samples that machinery costs several times the arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.work.extract.savgol import savgol

#: Savitzky–Golay window [s] used for smoothing and derivatives (odd sample count enforced).
SMOOTHING_S = 0.021
_SQRT2 = math.sqrt(2.0)


def median(values) -> float:
    """The median of a 1-D array, as :func:`numpy.median` gives it (NaN when any value is NaN), from one
    partition: the same order statistics without its general-axis machinery, which costs several
    times the partition on a trial's few hundred samples."""
    a = np.asarray(values, dtype=float)
    n = a.size
    if n == 0:
        return float(np.median(a))             # NaN, with numpy's warning
    k = n // 2
    part = a.copy()
    if n % 2:
        part.partition((k, n - 1))
        middle = part[k]
    else:
        part.partition((k - 1, k, n - 1))
        middle = (part[k - 1] + part[k]) / 2
    return float("nan") if np.isnan(part[-1]) else float(middle)


def mean(values) -> float:
    """The mean of a 1-D array, as :func:`numpy.mean` gives it: numpy's (pairwise) sum over the count
    (of a mask: the share of True; NaN, with numpy's warning, when empty)."""
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return float(np.mean(a))
    return float(np.add.reduce(a)) / a.size


def std(values, ddof: int = 0) -> float:
    """The standard deviation of a 1-D float array, as :func:`numpy.std` gives it (``ddof`` as there):
    the square root of the summed squared deviations from :func:`mean` over ``n - ddof`` (NaN, with
    numpy's warning, when ``n <= ddof``)."""
    a = np.asarray(values, dtype=float)
    n = a.size
    if n <= ddof:
        return float(np.std(a, ddof=ddof))
    d = a - float(np.add.reduce(a)) / n
    return math.sqrt(float(np.add.reduce(d * d)) / (n - ddof))


def percentiles(values, q) -> tuple[float, ...]:
    """Percentiles ``q`` [%] of a 1-D array, as :func:`numpy.percentile` gives them with its default
    ``"linear"`` method (NaN when any value is NaN), from one partition.

    The virtual index of ``q`` is ``(n - 1) q / 100``; the result interpolates between the order
    statistics below and above it with numpy's own two-sided rule (from the lower one when the
    fraction is below 0.5, from the upper one otherwise), so the values are numpy's bit for bit,
    without its general-axis machinery (tens of microseconds a call on a trial's samples).

    Parameters
    ----------
    values : array_like
        1-D data [any unit].
    q : sequence of float
        Percentiles in ``[0, 100]``.

    Returns
    -------
    tuple of float
        One value per percentile [unit of ``values``].
    """
    a = np.asarray(values, dtype=float)
    n = a.size
    if n == 0:
        return tuple(float(v) for v in np.percentile(a, q))    # NaN, with numpy's warning
    last = n - 1
    spots = []
    for p in q:
        at = last * (p / 100)
        below = math.floor(at)
        spots.append((last, last, 1.0) if at >= last else (below, below + 1, at - below))
    part = np.partition(a, sorted({k for s in spots for k in s[:2]} | {last}))
    if np.isnan(part[last]):
        return (float("nan"),) * len(spots)
    out = []
    for i, j, gamma in spots:
        lo, hi = float(part[i]), float(part[j])
        step = hi - lo
        out.append(hi - step * (1 - gamma) if gamma >= 0.5 else lo + step * gamma)
    return tuple(out)


def noise_level(values: np.ndarray) -> float:
    """Robust white-noise standard deviation from first differences: ``1.4826 MAD(diff)/sqrt(2)``."""
    if len(values) < 3:
        return 0.0
    a = np.asarray(values, dtype=float)
    d = a[1:] - a[:-1]
    return 1.4826 * median(np.abs(d - median(d))) / _SQRT2


def savgol_window(n: int, rate_hz: float, span_s: float = SMOOTHING_S) -> int:
    """Odd Savitzky–Golay window length for ``span_s`` at ``rate_hz``, at least 5 and at most ``n``."""
    w = max(5, int(round(span_s * rate_hz)) | 1)
    if w > n:
        w = n if n % 2 else n - 1
    return w


def smooth(values: np.ndarray, rate_hz: float, span_s: float = SMOOTHING_S) -> np.ndarray:
    """Savitzky–Golay smoothing (cubic) of a uniformly sampled signal."""
    w = savgol_window(len(values), rate_hz, span_s)
    if w < 5:
        return np.asarray(values, dtype=float)
    return savgol(values, w, 3)


def derivative(values: np.ndarray, rate_hz: float, span_s: float = SMOOTHING_S) -> np.ndarray:
    """Savitzky–Golay first derivative [unit/s] (cubic fit over ``span_s``)."""
    w = savgol_window(len(values), rate_hz, span_s)
    if w < 5:
        return np.gradient(values) * rate_hz
    return savgol(values, w, 3, deriv=1, delta=1.0 / rate_hz)


def run_bounds(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and stops of the contiguous runs of True (half-open ``[start, stop)``), as index arrays."""
    m = np.asarray(mask, dtype=bool)
    if m.size == 0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    edges = (m[1:] != m[:-1]).nonzero()[0] + 1
    if m[0] or m[-1]:
        edges = np.concatenate(([0] if m[0] else [], edges, [m.size] if m[-1] else [])).astype(np.intp)
    return edges[::2], edges[1::2]


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Contiguous runs of True as half-open index ranges ``[start, stop)``."""
    starts, stops = run_bounds(mask)
    return list(zip(starts.tolist(), stops.tolist()))


def drift(t: np.ndarray, values: np.ndarray) -> float:
    """Change of the least-squares line through ``values`` over the span of ``t`` [unit]."""
    if len(t) < 2 or t[-1] == t[0]:
        return 0.0
    x = t - mean(t)
    slope = np.dot(x, values - mean(values)) / np.dot(x, x)      # least-squares slope, closed form
    return float(slope * (t[-1] - t[0]))
