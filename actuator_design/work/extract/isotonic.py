"""Isotonic (quick-release) trials: shortening velocity over the constant-force phase.

The muscle is held isometric, then released against a constant load. Shortening velocity is
``v = -dL/dt`` from a Savitzky–Golay derivative (:func:`scipy.signal.savgol_filter`). The derivative and
the force smoothing span only ``SPAN_S`` (a release lasts tens of milliseconds). The release is the
first sustained run of ``v`` above a threshold (5 times the velocity noise of the hold, and at least
1 mm/s). The constant-force phase starts where the smoothed force has settled within
``max(4 sigma, 2 % |F|)`` of the load level (the median force while shortening, after the
first ``SPAN_S``) and lasts at most ``window_s``; velocity, force and length are averaged over it. A McKibben's static force falls as
it shortens, so its velocity keeps changing slowly: the window is short and the point records the
mean length at which the velocity was taken, with the velocity drift over the window.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.errors import ValidationError
from actuator_design.work.extract.signals import derivative, drift, noise_level, runs, smooth

#: Longest constant-force window [s] (velocity changes with length during a release).
WINDOW_S = 0.03
#: Shortest constant-force window accepted [s].
MIN_WINDOW_S = 0.008
#: Savitzky–Golay span [s] of the velocity and force during a release.
SPAN_S = 0.011
#: Slowest shortening taken as motion [m/s].
MIN_VELOCITY_M_S = 1e-3


def release_index(v: np.ndarray, rate_hz: float, label: str, source) -> tuple[int, int, float]:
    """Start and end of the first sustained shortening run, and the velocity threshold used."""
    hold = v[: max(10, len(v) // 10)]
    threshold = max(5.0 * float(np.std(hold)), MIN_VELOCITY_M_S)
    need = max(5, int(0.005 * rate_hz))
    moving = [(a, b) for a, b in runs(v > threshold) if b - a >= need]
    if not moving:
        raise ValidationError(f"trial {label} never shortens: velocity stays below {threshold * 1e3:.3g} mm/s; "
                              "it is not an isotonic release (choose --protocol isometric)", source=source)
    return moving[0][0], moving[0][1], threshold


def extract_isotonic(data: dict, trial, rate_hz: float, *, source: str, activation_unit=None,
                     window_s: float = WINDOW_S, min_window_s: float = MIN_WINDOW_S) -> BenchPoint:
    """One (force, shortening velocity) point from one quick-release trial.

    Parameters
    ----------
    data : dict of numpy.ndarray
        The trial's tidy columns (``time``, ``length``, ``force``, optional ``activation``).
    trial : Trial
    rate_hz : float
    source : str
    activation_unit : str, optional
    window_s, min_window_s : float
        Longest and shortest constant-force window [s].

    Returns
    -------
    BenchPoint
        ``diagnostics`` holds the isometric force before the release (``isometric_force_n``), the
        release time, the velocity drift and noise over the window.

    Raises
    ------
    ValidationError
        The muscle never shortens, or the force never settles to a constant level while it does.
    """
    label = str(trial.trial)
    t, force, length = data["time"], data["force"], data["length"]
    v = -derivative(length, rate_hz, SPAN_S)
    fs = smooth(force, rate_hz, SPAN_S)
    if trial.explicit:
        i0, i1 = trial.active_start - trial.start, trial.active_stop - trial.start
        extra = {"release_s": None, "isometric_force_n": None}
    else:
        r0, r1, threshold = release_index(v, rate_hz, label, source)
        guard = max(int(0.02 * rate_hz), 1)
        hold = force[: max(r0 - guard, 1)]
        skip = min(int(SPAN_S * rate_hz), (r1 - r0) // 2)
        level = float(np.median(force[r0 + skip:r1]))
        sigma = noise_level(force)
        tol = max(4.0 * sigma, 0.02 * abs(level), 1e-12)
        inside = np.abs(fs[r0:r1] - level) <= tol
        need = max(int(np.ceil(min_window_s * rate_hz)), 5)
        settled = [(a + r0, b + r0) for a, b in runs(inside) if b - a >= need]
        if not settled:
            raise ValidationError(f"trial {label} never reaches a constant force while shortening: the force "
                                  f"stays within ±{tol:.3g} N of {level:.4g} N for less than {min_window_s:g} s; "
                                  "check the load or give --window T0:T1", source=source)
        i0 = settled[0][0]
        i1 = min(settled[0][1], i0 + max(int(round(window_s * rate_hz)), need))
        extra = {"release_s": float(t[r0]), "isometric_force_n": float(np.mean(hold)),
                 "velocity_threshold_mm_s": threshold * 1e3, "tolerance_n": tol, "sensor_noise_n": sigma}
    f, vw = force[i0:i1], v[i0:i1]
    mean_v = float(np.mean(vw))
    diagnostics = {"window_duration_s": float(t[i1 - 1] - t[i0]), "n_samples": int(i1 - i0),
                   "force_noise_n": float(np.std(f, ddof=1)), "force_drift_n": drift(t[i0:i1], f),
                   "velocity_drift_mm_s": drift(t[i0:i1], vw) * 1e3,
                   "velocity_noise_mm_s": float(np.std(vw, ddof=1)) * 1e3,
                   "length_change_mm": float((length[i0] - length[i1 - 1]) * 1e3), **extra}
    activation = float(np.mean(data["activation"][i0:i1])) if "activation" in data else None
    return BenchPoint(protocol="isotonic", role="active", source=source, trial=trial.trial,
                      window_s=(float(t[i0]), float(t[i1 - 1])), length_m=float(np.mean(length[i0:i1])),
                      force_n=float(np.mean(f)), velocity_m_s=mean_v, activation=activation,
                      activation_unit=activation_unit,
                      detection=trial.description,
                      diagnostics=diagnostics)
