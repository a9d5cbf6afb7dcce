"""Isovelocity ramps: (velocity, force) at a chosen length.

The ramp is the longest run over which the Savitzky–Golay velocity stays within
``max(5 %, 3 noise)`` of its median while moving (shortening positive, lengthening negative). The
velocity is the mean over that run, less half a smoothing window at each end; the force is the smoothed force interpolated at the chosen length
(default: the middle of the ramp's length range), so points from ramps at different speeds compare at
one length.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.errors import ValidationError
from actuator_design.work.extract.signals import drift, mean, median, runs, savgol_window, smooth, std
from actuator_design.work.extract.trialdata import TrialData
from actuator_design.work.extract.isotonic import MIN_VELOCITY_M_S

#: Shortest constant-velocity ramp accepted [s].
MIN_RAMP_S = 0.02


def extract_isovelocity(data, trial, rate_hz: float, *, source: str, activation_unit=None,
                        at_length=None, min_ramp_s: float = MIN_RAMP_S, evidence: str = "") -> BenchPoint:
    """One (velocity, force) point at ``at_length`` from one constant-velocity ramp.

    Parameters
    ----------
    data : dict of numpy.ndarray or TrialData
        The trial's tidy columns (``time``, ``length``, ``force``, optional ``activation``).
    trial : Trial
    rate_hz : float
    source : str
    activation_unit : str, optional
    at_length : float, optional
        Length [m] at which the force is taken; must lie inside the ramp. None: the ramp's mid-length.
    min_ramp_s : float
        Shortest constant-velocity ramp [s].
    evidence : str
        How the protocol was decided, kept on the point.

    Raises
    ------
    ValidationError
        No constant-velocity ramp, or ``at_length`` outside the ramp.
    """
    label = str(trial.trial)
    data = TrialData.of(data, rate_hz)
    t, force, length = data["time"], data["force"], data["length"]
    v = data.shortening()
    if trial.explicit:
        i0, i1 = trial.active_start - trial.start, trial.active_stop - trial.start
    else:
        moving = np.abs(v) > max(MIN_VELOCITY_M_S, 5.0 * std(v[: max(10, len(v) // 10)]))
        if not moving.any():
            raise ValidationError(f"trial {label} never moves: no ramp to take a velocity from", source=source)
        centre = median(v[moving])
        noise = std(np.diff(v[moving])) / math.sqrt(2.0)
        steady = np.abs(v - centre) <= max(0.05 * abs(centre), 3.0 * noise)
        spans = sorted(runs(steady & moving), key=lambda ab: ab[1] - ab[0])
        if not spans or (spans[-1][1] - spans[-1][0]) < max(5, min_ramp_s * rate_hz):
            raise ValidationError(f"trial {label} never reaches a constant velocity (no {min_ramp_s:g} s ramp within "
                                  f"5 % of {centre * 1e3:.3g} mm/s); give --window T0:T1", source=source)
        i0, i1 = spans[-1]
        trim = savgol_window(len(v), rate_hz) // 2  # the derivative is biased within half a window of a corner
        if i1 - i0 > 4 * trim:
            i0, i1 = i0 + trim, i1 - trim
    seg_l = smooth(length[i0:i1], rate_hz)
    seg_f = smooth(force[i0:i1], rate_hz)
    lo, hi = float(seg_l.min()), float(seg_l.max())
    chosen = 0.5 * (lo + hi) if at_length is None else float(at_length)
    if not lo <= chosen <= hi:
        raise ValidationError(f"trial {label}: length {chosen * 1e3:.4g} mm is outside its ramp ({lo * 1e3:.4g} to "
                              f"{hi * 1e3:.4g} mm); choose a length the ramp passes through", source=source)
    order = np.argsort(seg_l)
    f_at = float(np.interp(chosen, seg_l[order], seg_f[order]))
    vw = v[i0:i1]
    diagnostics = {"window_duration_s": float(t[i1 - 1] - t[i0]), "n_samples": int(i1 - i0),
                   "velocity_noise_mm_s": std(vw, ddof=1) * 1e3,
                   "velocity_drift_mm_s": drift(t[i0:i1], vw) * 1e3,
                   "ramp_length_range_mm": [lo * 1e3, hi * 1e3], "at_length": "given" if at_length else "mid-ramp"}
    activation = mean(data["activation"][i0:i1]) if "activation" in data else None
    return BenchPoint(protocol="isovelocity", role="active", source=source, trial=trial.trial,
                      window_s=(float(t[i0]), float(t[i1 - 1])), length_m=chosen, force_n=f_at,
                      velocity_m_s=mean(vw), activation=activation, activation_unit=activation_unit,
                      detection=trial.description, diagnostics=diagnostics, evidence=evidence)
