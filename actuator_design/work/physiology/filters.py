"""The low-pass filter workloopR applies to position and velocity, restated exactly.

workloopR (Baliga & Senthivasan 2019) smooths with ``signal::filtfilt(signal::butter(2, W), x)`` of the R
package *signal* in the version it was published with (0.7-6). That ``filtfilt`` is not scipy's: it
appends ``2·max(len(a), len(b))`` zeros to the signal, filters forwards from a zero initial state, reverses,
filters again from a zero state, reverses and drops the appended samples. There is no odd extension and no
steady-state initial condition (Gustafsson 1996), so the ends of the result start from zero. workloopR's
published power figures depend on this, so it is reproduced here and not replaced by
:func:`scipy.signal.filtfilt`.

References
----------
Baliga VB, Senthivasan S (2019). workloopR: Analysis of work loops and other data from muscle physiology
experiments in R. Journal of Open Source Software 4(43), 1856.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

#: workloopR's filter: Butterworth order and cutoff (fraction of the Nyquist frequency).
WORKLOOPR_ORDER = 2
WORKLOOPR_CUTOFF = 0.05


def butterworth(order: int = WORKLOOPR_ORDER, cutoff: float = WORKLOOPR_CUTOFF) -> tuple[np.ndarray, np.ndarray]:
    """Digital low-pass Butterworth coefficients ``(b, a)``, as ``signal::butter(order, cutoff)`` in R.

    Parameters
    ----------
    order : int
        Filter order.
    cutoff : float
        Cutoff as a fraction of the Nyquist frequency, 0 < cutoff < 1.
    """
    return signal.butter(order, cutoff)


def zero_state_filtfilt(b: np.ndarray, a: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Forward-backward filtering as R's ``signal::filtfilt`` 0.7 does it: zero padding, zero state.

    Parameters
    ----------
    b, a : numpy.ndarray
        Transfer-function coefficients.
    values : numpy.ndarray
        Signal, any unit; the result has the same unit and length.
    """
    values = np.asarray(values, dtype=float)
    padded = np.concatenate([values, np.zeros(2 * max(len(a), len(b)))])
    forward = signal.lfilter(b, a, padded)
    return signal.lfilter(b, a, forward[::-1])[::-1][: values.size]


def workloopr_smooth(values: np.ndarray, cutoff: float = WORKLOOPR_CUTOFF) -> np.ndarray:
    """``signal::filtfilt(signal::butter(2, cutoff), values)``: workloopR's smoothing of a signal."""
    b, a = butterworth(WORKLOOPR_ORDER, cutoff)
    return zero_state_filtfilt(b, a, values)
