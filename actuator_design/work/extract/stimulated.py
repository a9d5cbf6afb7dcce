"""Isometric points from stimulated contractions (twitch, tetanus, train): peak or plateau, minus baseline.

A stimulated trial has a pre-stimulus part (the unstimulated *baseline*) and a response. Its point is

- the **plateau** mean when the force reaches one during the stimulus: a final run of the stimulus
  over which the smoothed force stays within ``max(4 sigma, 0.5 % |F|)`` of its level without
  drifting out of that band (:func:`.isometric.steady_window`), lasting at least
  ``max(MIN_PLATEAU_S, PLATEAU_FRACTION x stimulus duration)``. The 0.2 s rule of isometric holds
  does not apply: a tetanus of 81 ms can still be fused;
- otherwise the **peak**: the maximum of the force smoothed over ``PEAK_SPAN_S`` (a cubic
  Savitzky–Golay filter, which keeps the peak of a twitch rising over ~10 ms), searched from the
  stimulus onset to the end of the trial (a twitch peaks after its pulse), with its time.

Total force is that value; active force is total minus the baseline (the median force before the
stimulus), subtracted later with the other passive forces (:func:`.passive.subtract_passive`).
The length channel of a DMC rig is the motor's lever position: its servo wobble during the
contraction (tenths of a millimetre on a lever near 0.6 mm) is recorded, not taken as a motion.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.errors import ValidationError
from actuator_design.work.extract.isometric import steady_window, window_diagnostics
from actuator_design.work.extract.signals import mean, median, noise_level, savgol_window, smooth

#: Savitzky–Golay span [s] of the force whose maximum is the peak.
PEAK_SPAN_S = 0.002
#: A plateau lasts at least this fraction of the stimulus ...
PLATEAU_FRACTION = 0.25
#: ... and at least this long [s].
MIN_PLATEAU_S = 0.02
#: Fewest pre-stimulus samples that make a baseline.
MIN_BASELINE_SAMPLES = 5


def _plateau(t, force, a, b, rate_hz, label, source):
    """Plateau ``[i0, i1)`` inside the stimulus ``[a, b)`` and its diagnostics, or None."""
    need = max(MIN_PLATEAU_S, PLATEAU_FRACTION * (b - a) / rate_hz)
    try:
        i0, i1, extra = steady_window(t[a:b], force[a:b], rate_hz, min_window_s=need, label=label, source=source)
    except ValidationError:
        return None
    return i0 + a, i1 + a, extra


def extract_stimulated(data, trial, rate_hz: float, *, source: str, activation_unit=None,
                       evidence: str = "") -> BenchPoint:
    """One isometric point (plateau or peak, rules in the module doc) from one stimulated trial.

    Parameters
    ----------
    data : dict of numpy.ndarray or TrialData
        The trial's tidy columns (``time`` [s], ``length`` [m], ``force`` [N], optional ``activation``).
    trial : Trial
        Found from the protocol array or the stim channel; its active segment is the stimulus.
    rate_hz : float
    source : str
    activation_unit : str, optional
    evidence : str
        How the protocol was decided, kept on the point.

    Returns
    -------
    BenchPoint
        ``force_n`` and ``total_force_n`` are the total force until :func:`.passive.subtract_passive`;
        ``diagnostics`` holds ``peak_force_n``, ``peak_time_s``, ``baseline_force_n`` (when there is a
        pre-stimulus part), ``force_measure`` (``"plateau mean"`` or ``"peak"``) and ``stimulus``.
    """
    label = str(trial.trial)
    t, force, length = data["time"], data["force"], data["length"]
    a, b = trial.active_start - trial.start, max(trial.active_stop - trial.start, trial.active_start - trial.start + 1)
    fs = smooth(force, rate_hz, PEAK_SPAN_S)
    k = a + int(np.argmax(fs[a:]))
    peak = float(fs[k])
    plateau = _plateau(t, force, a, b, rate_hz, label, source)
    if plateau is not None:
        i0, i1, extra = plateau
        total, measure = mean(force[i0:i1]), "plateau mean"
    else:
        half = savgol_window(len(force), rate_hz, PEAK_SPAN_S) // 2
        i0, i1 = max(k - half, 0), min(k + half + 1, len(force))
        total, measure = peak, "peak"
        extra = {"tolerance_n": None, "sensor_noise_n": noise_level(force)}
    diagnostics = window_diagnostics(t, force, length, i0, i1, extra)
    diagnostics.update({"force_measure": measure, "stimulus": trial.stimulus or "stim channel",
                        "stimulus_s": [float(t[a]), float(t[b - 1])], "peak_force_n": peak,
                        "peak_time_s": float(t[k]),
                        "response_length_spread_mm": float(np.ptp(length[a:]) * 1e3)})
    if a >= MIN_BASELINE_SAMPLES:
        diagnostics["baseline_force_n"] = median(force[:a])
        diagnostics["baseline_s"] = [float(t[0]), float(t[a - 1])]
    activation = mean(data["activation"][i0:i1]) if "activation" in data else None
    return BenchPoint(protocol="isometric", role="active", source=source, trial=trial.trial,
                      window_s=(float(t[i0]), float(t[i1 - 1])), length_m=mean(length[i0:i1]),
                      force_n=total, velocity_m_s=0.0, activation=activation, activation_unit=activation_unit,
                      total_force_n=total, detection=f"{trial.detection}; {measure} of the {trial.stimulus or 'stimulus'}",
                      evidence=evidence, diagnostics=diagnostics)


__all__ = ["extract_stimulated", "PEAK_SPAN_S"]
