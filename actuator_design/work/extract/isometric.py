"""Isometric trials: plateau force over a detected steady window (passive force: :mod:`.passive`).

The steady window is the final run of the active segment over which the smoothed force stays within a
tolerance band of its final level, ``tol = max(4 sigma, 0.5 % |F|)`` with ``sigma`` the robust
sensor-noise estimate. It must last at least ``min_window_s`` and its drift (the change of the
least-squares line over the window) must stay inside the band; otherwise the trial never reached a
steady state and no point is made. Holds whose activation is at most a small fraction of the
largest are passive (:func:`assign_roles`).
"""

from __future__ import annotations

from dataclasses import replace

import math

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.errors import ValidationError
from actuator_design.work.extract.signals import drift, mean, median, noise_level, smooth, std

#: Shortest steady plateau accepted [s].
MIN_WINDOW_S = 0.2
#: A hold counts as isometric when its length moves less than this fraction of the length.
ISOMETRIC_LENGTH_FRACTION = 0.005


def plateau_tolerance(level: float, sigma: float) -> float:
    """Half-width [N] of the band the force must stay in to count as steady."""
    return max(4.0 * sigma, 0.005 * abs(level), 1e-12)


def steady_window(t: np.ndarray, force: np.ndarray, rate_hz: float, *, min_window_s: float, label: str,
                  source) -> tuple[int, int, dict]:
    """Final steady run ``[i0, i1)`` of ``force`` and its diagnostics (band, sensor noise and drift [N]).

    Raises
    ------
    ValidationError
        The force is steady for less than ``min_window_s``, or it drifts by more than its band.
    """
    n = len(force)
    need = max(int(np.ceil(min_window_s * rate_hz)), 5)
    if n < need:
        raise ValidationError(f"trial {label} lasts {n / rate_hz:.3g} s, shorter than the {min_window_s:g} s "
                              "plateau needed; record a longer hold or give --window T0:T1", source=source)
    sigma = noise_level(force)
    fs = smooth(force, rate_hz)
    level = median(fs[-need:])
    tol = plateau_tolerance(level, sigma)
    outside = (np.abs(fs - level) > tol).nonzero()[0]
    i0 = int(outside[-1]) + 1 if outside.size else 0
    i1 = n
    steady_s = (i1 - i0) / rate_hz
    if i1 - i0 < need:
        raise ValidationError(f"trial {label} never reaches a steady force: it stays within ±{tol:.3g} N of its "
                              f"final {level:.4g} N for only {steady_s:.3g} s (need {min_window_s:g} s); lengthen "
                              "the hold or give --window T0:T1", source=source)
    change = drift(t[i0:i1], force[i0:i1])
    if abs(change) > tol:
        raise ValidationError(f"trial {label} never reaches a steady force: it drifts by {change:.3g} N over its "
                              f"{steady_s:.3g} s plateau (band ±{tol:.3g} N); check for creep or give --window "
                              "T0:T1", source=source)
    return i0, i1, {"tolerance_n": tol, "sensor_noise_n": sigma, "force_drift_n": change}


def window_diagnostics(t, force, length, i0, i1, extra=None) -> dict:
    """Noise, drift and length spread of a window, with the ``extra`` diagnostics (a ``force_drift_n``
    among them, from :func:`steady_window` over the same window, is not computed again)."""
    f = force[i0:i1]
    noise = std(f, ddof=1) if len(f) > 1 else 0.0
    known = extra or {}
    out = {"window_duration_s": float(t[i1 - 1] - t[i0]) if i1 - i0 > 1 else 0.0, "n_samples": int(i1 - i0),
           "force_noise_n": noise,
           "force_drift_n": known["force_drift_n"] if "force_drift_n" in known else drift(t[i0:i1], f),
           "force_sem_n": noise / math.sqrt(len(f)) if len(f) > 1 else 0.0,
           "length_spread_mm": float(np.ptp(length[i0:i1]) * 1e3)}
    if extra:
        out.update(extra)
    return out


def _window_warnings(t, force, i0, i1) -> tuple[dict, list[str]]:
    """Tolerance and warnings of an explicit window: noise or drift beyond the plateau band."""
    sigma = noise_level(force[i0:i1])
    level = mean(force[i0:i1])
    tol = plateau_tolerance(level, sigma)
    spread = std(force[i0:i1], ddof=1) if i1 - i0 > 1 else 0.0
    change = drift(t[i0:i1], force[i0:i1])
    warnings = []
    if abs(change) > tol or spread > tol:
        warnings.append(f"the force is not steady over the window {t[i0]:.4g}–{t[i1 - 1]:.4g} s: it drifts by "
                        f"{change:.3g} N with a spread of {spread:.3g} N (band ±{tol:.3g} N); the point is the "
                        "window mean")
    return {"tolerance_n": tol, "sensor_noise_n": sigma}, warnings


def extract_isometric(data, trial, rate_hz: float, *, source: str, activation_unit=None,
                      min_window_s: float = MIN_WINDOW_S, baseline_n: float | None = None,
                      evidence: str = "") -> BenchPoint:
    """One isometric point from one hold or explicit window (role decided later by :func:`assign_roles`).

    Parameters
    ----------
    data : dict of numpy.ndarray or TrialData
        The trial's tidy columns (``time``, ``length``, ``force``, optional ``activation``).
    trial : Trial
    rate_hz : float
    source : str
    activation_unit : str, optional
    min_window_s : float
        Shortest plateau of a detected (not explicit) window [s].
    baseline_n : float, optional
        Pre-stimulus force [N] of the stimulated trial an explicit window lies in; subtracted later.
    evidence : str
        How the protocol was decided, kept on the point.

    Returns
    -------
    BenchPoint
        ``force_n`` is the total (measured) force until passive subtraction. An explicit window is
        used as given: its mean, with a warning when its noise or drift exceed the plateau band.

    Raises
    ------
    ValidationError
        A detected hold whose length moves, or one that never reaches a steady force.
    """
    label = str(trial.trial)
    t, force, length = data["time"], data["force"], data["length"]
    a, b = trial.active_start - trial.start, trial.active_stop - trial.start
    warnings = []
    if trial.explicit:
        i0, i1 = a, b
        extra, warnings = _window_warnings(t, force, i0, i1)
    else:
        i0, i1, extra = steady_window(t[a:b], force[a:b], rate_hz, min_window_s=min_window_s, label=label,
                                      source=source)
        i0, i1 = i0 + a, i1 + a
    mean_length = mean(length[i0:i1])
    spread = float(np.ptp(smooth(length[i0:i1], rate_hz)))
    if not trial.explicit and spread > ISOMETRIC_LENGTH_FRACTION * abs(mean_length):
        raise ValidationError(f"trial {label} is not isometric: length changes by {spread * 1e3:.3g} mm over its "
                              "plateau; choose --protocol isotonic or isovelocity", source=source)
    total = mean(force[i0:i1])
    activation = mean(data["activation"][i0:i1]) if "activation" in data else None
    diagnostics = window_diagnostics(t, force, length, i0, i1, extra)
    if baseline_n is not None:
        diagnostics["baseline_force_n"] = baseline_n
    return BenchPoint(protocol="isometric", role="active", source=source, trial=trial.trial,
                      window_s=(float(t[i0]), float(t[i1 - 1])), length_m=mean_length, force_n=total,
                      velocity_m_s=0.0, activation=activation, activation_unit=activation_unit,
                      total_force_n=total, passive_force_n=None, detection=trial.description,
                      diagnostics=diagnostics, warnings=tuple(warnings), evidence=evidence)


def assign_roles(points: list[BenchPoint], passive_fraction: float) -> list[BenchPoint]:
    """Mark points whose activation is at most ``passive_fraction`` of the largest as passive."""
    levels = [p.activation for p in points if p.activation is not None]
    if not levels or max(levels) <= 0:
        return points
    top = max(levels)
    return [replace(p, role="passive") if p.activation is not None and p.activation <= passive_fraction * top
            else p for p in points]
