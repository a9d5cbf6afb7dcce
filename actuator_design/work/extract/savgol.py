"""Savitzky–Golay smoothing and differentiation with cached kernels, in numpy alone.

The filter of Savitzky & Golay (1964) fits a polynomial of order ``p`` by least squares to each
window of ``w`` samples and takes its value (or ``d``-th derivative) at the window's centre. With
``V`` the ``w x (p + 1)`` Vandermonde matrix of the offsets ``t = -h .. h`` (``h = w // 2``) and
``P = pinv(V)``, the fitted coefficients of a window ``x`` are ``c = P x``, so

- the interior samples are one correlation with the kernel ``d! P[d] / delta^d`` (each output one dot
  product of the kernel and its window, so a sample's value does not depend on the rest of the signal);
- the first and last ``h`` samples take the polynomial fitted to the first or last window, evaluated
  at their own offsets: a fixed ``h x w`` matrix each (the ``mode="interp"`` edges of
  :func:`scipy.signal.savgol_filter`, which this reproduces to rounding).

Both depend only on ``(w, p, d, delta)`` and are computed once and cached, so a trial costs one
convolution and two small matrix products instead of a polynomial fit per edge and per call.

Reference: Savitzky, A. & Golay, M. J. E. (1964). Smoothing and differentiation of data by
simplified least squares procedures. *Anal. Chem.* 36(8), 1627–1639.
"""

from __future__ import annotations

from functools import lru_cache
from math import factorial

import numpy as np


@lru_cache(maxsize=64)
def _kernels(window: int, order: int, deriv: int, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(centre, head, tail)``: the interior correlation kernel (``w``), and the ``h x w`` matrices
    giving the first and last ``h`` outputs from the first and last ``w`` samples."""
    half = window // 2
    offsets = np.arange(window, dtype=float) - half
    fit = np.linalg.pinv(np.vander(offsets, order + 1, increasing=True))       # (p + 1, w)
    powers = np.arange(order + 1)
    scale = np.array([factorial(j) / factorial(j - deriv) if j >= deriv else 0.0 for j in powers])
    scale /= delta ** deriv

    def at(t: np.ndarray) -> np.ndarray:
        """Rows evaluating the ``deriv``-th derivative of the fitted polynomial at offsets ``t``."""
        exponents = np.clip(powers - deriv, 0, None)
        return (scale * t[:, None] ** exponents) @ fit

    centre, head, tail = at(np.zeros(1))[0], at(offsets[:half]), at(offsets[window - half:])
    for array in (centre, head, tail):
        array.setflags(write=False)
    return centre, head, tail


def savgol(values, window: int, order: int, deriv: int = 0, delta: float = 1.0) -> np.ndarray:
    """Savitzky–Golay filter of a 1-D signal with polynomial edges (module doc).

    Parameters
    ----------
    values : array_like
        Uniformly sampled signal, ``n >= window`` samples [any unit].
    window : int
        Odd window length [samples], greater than ``order``.
    order : int
        Polynomial order.
    deriv : int
        Order of the derivative (0: smoothing).
    delta : float
        Sample spacing [s] (used when ``deriv > 0``).

    Returns
    -------
    numpy.ndarray
        The smoothed signal or its derivative [unit / s^deriv], the same length as ``values``.

    Raises
    ------
    ValueError
        An even window, one not longer than the order, or one longer than the signal.
    """
    x = np.asarray(values, dtype=float)
    n = x.size
    if window % 2 == 0 or window <= order or window > n:
        raise ValueError(f"savgol: window {window} must be odd, > order {order} and <= {n} samples")
    centre, head, tail = _kernels(int(window), int(order), int(deriv), float(delta))
    half = window // 2
    out = np.empty(n)
    out[half:n - half] = np.correlate(x, centre, mode="valid")
    out[:half] = head @ x[:window]
    out[n - half:] = tail @ x[n - window:]
    return out


__all__ = ["savgol"]
