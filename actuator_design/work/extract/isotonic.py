"""Isotonic (quick-release) trials: shortening velocity over the constant-force phase.

The muscle is held isometric, then released against a constant load. Shortening velocity is
``v = -dL/dt`` from a Savitzky–Golay derivative (:mod:`.savgol`). The derivative and
the force smoothing span only ``SPAN_S`` (a release lasts tens of milliseconds).

- **Release**: the first sustained run of ``v`` above a threshold (5 times the velocity noise of the
  hold, and at least 1 mm/s), searched from the trigger when the trial was found from one (the samples
  before it are the previous trial's tail and this trial's hold).
- **Recoil**: a release may begin with a recoil, faster than the shortening that follows: the series
  elasticity (in a pneumatic muscle the compressed air) gives up the force the load does not take,
  before the force settles at the load. The shortening phase is looked for from half a smoothing span
  after the first sample where the smoothed force has settled at the load level (the median force
  of the run, within ``max(4 sigma, RECOIL_BAND |F|)``) for ``MIN_WINDOW_S``; without a recoil that
  is the release itself.
- **Shortening phase**: inside that run, after the recoil, from the first to the last sample faster than
  ``FAST_FRACTION`` of the fastest shortening after the recoil; it ends where shortening ends (the muscle
  reaching the length where it carries the load, or a stop), not where the velocity first dips into
  the noise, and half a smoothing window is kept off its end (the derivative is biased there).
- **Constant-force window**: the first run after the recoil, before the end of the shortening phase, where the smoothed
  force stays within ``max(4 sigma, 2 % |F|)`` of the load level (the median force from ``SPAN_S``
  after the release to the end of the shortening phase), at most ``window_s`` long; velocity, force and length are averaged over it.
  A velocity that drifts by more than ``MAX_VELOCITY_DRIFT`` of its mean over the window is a warning.
- **Hold force** (``isometric_force_n``): the mean over the steady window *just before* the release:
  walking back from ``GUARD_S`` before the release while the smoothed force stays within the plateau
  band of its level there and the length does not move (velocity within 5 robust standard deviations
  of the pre-release part, and at least 1 mm/s), for at most ``HOLD_S``. It never reaches into
  a previous trial (its re-stretch ramp or its shortened tail moves the length or the force).

A McKibben's static force falls as it shortens, so its velocity keeps changing slowly: the window is
short and the point records the mean length at which the velocity was taken, with the velocity drift
over the window.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.points import BenchPoint
from actuator_design.errors import ValidationError
from actuator_design.work.extract.isometric import plateau_tolerance
from actuator_design.work.extract.signals import derivative, drift, mean, median, noise_level, runs, savgol_window, smooth, std
from actuator_design.work.extract.trialdata import TrialData

#: Longest constant-force window [s] (velocity changes with length during a release).
WINDOW_S = 0.03
#: Shortest constant-force window accepted [s].
MIN_WINDOW_S = 0.008
#: Savitzky–Golay span [s] of the velocity and force during a release.
SPAN_S = 0.011
#: Slowest shortening taken as motion [m/s].
MIN_VELOCITY_M_S = 1e-3
#: The shortening phase is where the velocity exceeds this fraction of the release's fastest.
FAST_FRACTION = 0.5
#: Relative force band [fraction of the load] within which the force has settled after a recoil.
RECOIL_BAND = 0.005
#: The hold window ends this long before the release [s] and lasts at most HOLD_S [s].
GUARD_S, HOLD_S = 0.02, 0.2
#: A velocity drifting by more than this fraction of its mean over the window is a warning.
MAX_VELOCITY_DRIFT = 0.1


def release_index(v: np.ndarray, rate_hz: float, label: str, source, after: int = 0) -> tuple[int, int, float]:
    """Start and end of the first sustained shortening run from ``after`` (the trigger of a stimulus-
    or protocol-found trial: what precedes it belongs to the previous trial), and the threshold used
    (5 times the velocity noise of the hold just before ``after``, or of the trial's first tenth)."""
    span = max(10, len(v) // 10)
    hold = v[after - span:after] if after >= span else v[:span]
    threshold = max(5.0 * std(hold), MIN_VELOCITY_M_S)
    need = max(5, int(0.005 * rate_hz))
    moving = [(a + after, b + after) for a, b in runs(v[after:] > threshold) if b - a >= need]
    if not moving:
        raise ValidationError(f"trial {label} never shortens: velocity stays below {threshold * 1e3:.3g} mm/s; "
                              "it is not an isotonic release (choose --protocol isometric)", source=source)
    return moving[0][0], moving[0][1], threshold


def shortening_phase(v: np.ndarray, r0: int, r1: int, rate_hz: float) -> tuple[int, int]:
    """``[s0, s1)``: the fast part of the release run ``[r0, r1)``, its biased end trimmed."""
    fast = (v[r0:r1] >= FAST_FRACTION * float(v[r0:r1].max())).nonzero()[0] + r0
    s0, s1 = int(fast[0]), int(fast[-1]) + 1
    trim = savgol_window(len(v), rate_hz, SPAN_S) // 2
    return s0, max(s1 - trim, s0 + min(5, s1 - s0))


def recoil_end(force, fs, sigma: float, r0: int, r1: int, rate_hz: float, min_window_s: float = MIN_WINDOW_S) -> int:
    """Half a smoothing span after the first sample of the release run ``[r0, r1)`` from which the smoothed
    force ``fs`` stays at the run's load level for ``min_window_s`` (the end of the recoil, where the
    smoothed velocity no longer sees it; ``r0`` when the force never settles there); ``sigma``: the
    force noise [N] (:func:`.signals.noise_level`)."""
    skip = min(int(SPAN_S * rate_hz), (r1 - r0) // 2)
    level = median(force[r0 + skip:r1])
    tol = max(4.0 * sigma, RECOIL_BAND * abs(level), 1e-12)
    need = max(int(np.ceil(min_window_s * rate_hz)), 5)
    settled = [a + r0 for a, b in runs(np.abs(fs[r0:r1] - level) <= tol) if b - a >= need]
    if not settled:
        return r0
    return min(settled[0] + savgol_window(len(force), rate_hz, SPAN_S), max(r1 - need, r0))


def hold_window(t, force, length, r0: int, rate_hz: float) -> tuple[int, int]:
    """``[h0, h1)``: the steady isometric window just before the release at ``r0`` (module doc)."""
    h1 = max(r0 - max(int(GUARD_S * rate_hz), 1), 1)
    fs = smooth(force[:h1], rate_hz, SPAN_S) if h1 >= 5 else force[:h1]
    tail = max(1, min(h1, int(0.02 * rate_hz)))
    level = median(fs[h1 - tail:h1])
    tol = plateau_tolerance(level, noise_level(force[:h1]))
    v = -derivative(length[:h1], rate_hz, SPAN_S) if h1 >= 5 else np.zeros(h1)
    spread = 1.4826 * median(np.abs(v - median(v))) if h1 else 0.0   # robust: the hold is most of it
    still = (np.abs(fs - level) <= tol) & (np.abs(v) <= max(MIN_VELOCITY_M_S, 5.0 * spread))
    moved = (~still[:h1]).nonzero()[0]
    h0 = int(moved[-1]) + 1 if moved.size else 0
    return max(h0, h1 - int(HOLD_S * rate_hz), 0) if h1 - h0 >= 3 else max(h1 - 3, 0), h1


def _constant_force_window(force, fs, sigma, r0, s0, s1, rate_hz, window_s, min_window_s, label, source):
    """First run ``[i0, i1)`` in ``[s0, s1)`` within the band of the load level (median while shortening
    from the release ``r0``; ``sigma`` the force noise [N])."""
    skip = min(int(SPAN_S * rate_hz), (s1 - r0) // 2)
    level = median(force[r0 + skip:s1])
    tol = max(4.0 * sigma, 0.02 * abs(level), 1e-12)
    need = max(int(np.ceil(min_window_s * rate_hz)), 5)
    settled = [(a + s0, b + s0) for a, b in runs(np.abs(fs[s0:s1] - level) <= tol) if b - a >= need]
    if not settled:
        raise ValidationError(f"trial {label} never reaches a constant force while shortening: the force "
                              f"stays within ±{tol:.3g} N of {level:.4g} N for less than {min_window_s:g} s; "
                              "check the load or give --window T0:T1", source=source)
    i0 = settled[0][0]
    return i0, min(settled[0][1], i0 + max(int(round(window_s * rate_hz)), need)), tol, sigma


def extract_isotonic(data, trial, rate_hz: float, *, source: str, activation_unit=None,
                     window_s: float = WINDOW_S, min_window_s: float = MIN_WINDOW_S, evidence: str = "") -> BenchPoint:
    """One (force, shortening velocity) point from one quick-release trial (rules in the module doc).

    Parameters
    ----------
    data : dict of numpy.ndarray or TrialData
        The trial's tidy columns (``time``, ``length``, ``force``, optional ``activation``).
    trial : Trial
    rate_hz : float
    source : str
    activation_unit : str, optional
    window_s, min_window_s : float
        Longest and shortest constant-force window [s].
    evidence : str
        How the protocol was decided, kept on the point.

    Returns
    -------
    BenchPoint
        ``diagnostics`` holds the isometric force before the release (``isometric_force_n``) and its
        window (``hold_window_s``), the release time, the end of shortening, the velocity drift and
        noise over the window; ``warnings`` a velocity drift beyond ``MAX_VELOCITY_DRIFT``.

    Raises
    ------
    ValidationError
        The muscle never shortens, or the force never settles to a constant level while it does.
    """
    label = str(trial.trial)
    data = TrialData.of(data, rate_hz)
    t, force, length = data["time"], data["force"], data["length"]
    v, fs = data.shortening(SPAN_S), data.smooth("force", SPAN_S)
    if trial.explicit:
        i0, i1 = trial.active_start - trial.start, trial.active_stop - trial.start
        extra = {"release_s": None, "isometric_force_n": None}
    else:
        after = trial.active_start - trial.start if trial.detection in ("stim channel", "protocol array") else 0
        r0, r1, threshold = release_index(v, rate_hz, label, source, after=max(after - int(GUARD_S * rate_hz), 0))
        start = recoil_end(force, fs, data.noise("force"), r0, r1, rate_hz, min_window_s)
        s0, s1 = shortening_phase(v, start, r1, rate_hz)
        i0, i1, tol, sigma = _constant_force_window(force, fs, data.noise("force"), r0, start, s1, rate_hz, window_s,
                                                    min_window_s, label, source)
        h0, h1 = hold_window(t, force, length, r0, rate_hz)
        extra = {"release_s": float(t[r0]), "shortening_end_s": float(t[s1 - 1]),
                 "isometric_force_n": mean(force[h0:h1]), "hold_window_s": [float(t[h0]), float(t[h1 - 1])],
                 "velocity_threshold_mm_s": threshold * 1e3, "tolerance_n": tol, "sensor_noise_n": sigma}
    f, vw = force[i0:i1], v[i0:i1]
    mean_v = mean(vw)
    diagnostics = {"window_duration_s": float(t[i1 - 1] - t[i0]), "n_samples": int(i1 - i0),
                   "force_noise_n": std(f, ddof=1), "force_drift_n": drift(t[i0:i1], f),
                   "velocity_drift_mm_s": drift(t[i0:i1], vw) * 1e3,
                   "velocity_noise_mm_s": std(vw, ddof=1) * 1e3,
                   "length_change_mm": float((length[i0] - length[i1 - 1]) * 1e3), **extra}
    warnings = []
    if abs(diagnostics["velocity_drift_mm_s"]) > MAX_VELOCITY_DRIFT * abs(mean_v) * 1e3:
        warnings.append(f"the velocity drifts by {diagnostics['velocity_drift_mm_s']:.3g} mm/s over the window "
                        f"(more than {MAX_VELOCITY_DRIFT:.0%} of its mean {mean_v * 1e3:.4g} mm/s): no steady "
                        "shortening")
    activation = mean(data["activation"][i0:i1]) if "activation" in data else None
    return BenchPoint(protocol="isotonic", role="active", source=source, trial=trial.trial,
                      window_s=(float(t[i0]), float(t[i1 - 1])), length_m=mean(length[i0:i1]),
                      force_n=mean(f), velocity_m_s=mean_v, activation=activation,
                      activation_unit=activation_unit, detection=trial.description, diagnostics=diagnostics,
                      warnings=tuple(warnings), evidence=evidence)
