"""Trials of a pneumatic recording from its pressure: one trial per pressure step, at any level.

A pneumatic (McKibben) rig writes a plain table (time, length, force, chamber or supply pressure) with
no stim channel and no trial column: the pressure is the activation, and a trial is a pressure step.
The valve opens, the chamber fills in tens to hundreds of milliseconds, the regulator holds the
level with ripple (and often an overshoot after the fill), then the valve vents. The rules:

- **Unpressurized baseline**: the median of the lowest pressures (those within ``BASE_NOISE`` noise
  standard deviations of the 2nd percentile); the noise ``sigma`` is the robust white-noise level of
  the pressure (:func:`.signals.noise_level`), which regulator ripple and steps hardly move.
- **Pressurized**: the smoothed pressure rises above ``baseline + max(RISE_NOISE sigma,
  RISE_FRACTION x range)`` (``range``: the 99.5th percentile above the baseline) and stays pressurized
  until it falls below half that rise (hysteresis, so ripple about any held level never splits a
  step); dips shorter than ``MIN_VENT_S`` are joined, runs shorter than ``MIN_STEP_S`` dropped. One
  threshold serves steps of 50 kPa and of 600 kPa in one file. A recording that never steps but
  whose lowest pressure lies far above zero gauge (``RISE_NOISE`` sigmas) is pressurized throughout:
  one held step.
- **Held levels**: a level is held where the pressure's ``LEVEL_S`` moving mean changes by less
  than the rise over ``LEVEL_S``; held runs whose levels differ by less than the rise are one level.
  A step's active segment ends where its last held level ends: the vent that follows (the force
  falling as the chamber exhausts) is not driven.
- **Staircase** (the level changes without venting): each held level is its own trial, as rigs
  measure a McKibben's isometric force against pressure by stepping the regulator and reading the
  force once it has settled at each level (Chou & Hannaford 1996; Tondu & Lopez 2000). A later level
  has no vented baseline: its trial starts where the previous level ends.
- **Releases under a held pressure** (a quick-release series with the supply left on): the step
  is split after each *reset*, a lengthening run (the smoothed lengthening velocity above
  ``max(MIN_VELOCITY_M_S, 5 sigma_v)``, as in :mod:`.motion`) that lengthens the muscle by more than
  0.5 % and is followed by a still hold of ``MIN_HOLD_S`` and then by more motion, so each release
  is its own trial (a work loop, never still for that long, is not split).
- **Baseline and tail**: a trial spans from halfway through the vent before it to halfway through
  the vent after it, trimmed to the samples at the step's own length (a length change between two
  holds belongs to neither); its baseline, the samples before the step, starts once the previous
  step has exhausted (the pressure back below half the rise).

References: Chou, C.-P. & Hannaford, B. (1996). Measurement and modeling of McKibben pneumatic
artificial muscles. *IEEE Trans. Robot. Autom.* 12(1), 90–102. Tondu, B. & Lopez, P. (2000).
Modeling and control of McKibben artificial muscle robot actuators. *IEEE Control Syst. Mag.* 20(2),
15–38.
"""

from __future__ import annotations

import numpy as np

from actuator_design.errors import UnitError
from actuator_design.work.extract import motion
from actuator_design.work.extract.isometric import ISOMETRIC_LENGTH_FRACTION
from actuator_design.work.extract.signals import derivative, median, noise_level, runs, smooth

#: Detection label of the trials found here.
DETECTION = "pressure steps"
#: The baseline is the median of the pressures within this many noise sigmas of the 2nd percentile.
BASE_NOISE = 6.0
#: A step rises above the baseline by at least this many noise sigmas ...
RISE_NOISE = 8.0
#: ... and this fraction of the recording's pressure range.
RISE_FRACTION = 0.03
#: Vent dips shorter than this [s] are joined; steps shorter than MIN_STEP_S [s] are dropped.
MIN_VENT_S, MIN_STEP_S = 0.02, 0.05
#: Span [s] of the moving mean that finds held levels (and the shortest held level).
LEVEL_S = 0.1
#: Shortest still hold [s] after a lengthening stroke that separates two releases under one pressure.
MIN_HOLD_S = 0.1


def is_pressure_unit(unit) -> bool:
    """True when ``unit`` (as written in a file: ``"kPa"``, ``"psi"``, ``"Pa"``) is a pressure."""
    from actuator_design import units

    if not unit:
        return False
    try:
        return units.si_unit_for(units.parse_unit(unit, column="pressure")) == "Pa"
    except UnitError:
        return False


def _baseline_and_rise(pressure):
    """``(baseline, rise, sigma)`` [Pa]: unpressurized level, the rise a step needs, the noise."""
    sigma = noise_level(pressure)
    low = float(np.percentile(pressure, 2))
    baseline = median(pressure[pressure <= low + BASE_NOISE * sigma])
    span = float(np.percentile(pressure, 99.5)) - baseline
    return baseline, max(RISE_NOISE * sigma, RISE_FRACTION * span, 1e-9), sigma


def _pressurized(raw, ps, baseline, rise, rate_hz) -> list[tuple[int, int]]:
    """Runs ``[a, b)`` of the smoothed pressure ``ps`` above the baseline by ``rise`` (with hysteresis),
    ending at the last sample of the raw pressure ``raw`` above half the rise (smoothing blurs a vent)."""
    high, low = ps > baseline + rise, ps > baseline + 0.5 * rise
    out: list[list[int]] = []
    for a, b in runs(low):
        above = np.flatnonzero(high[a:b])
        if not above.size:
            continue
        a1 = a + int(above[0])
        raised = np.flatnonzero(raw[a:b] > baseline + 0.5 * rise)
        b = a + int(raised[-1]) + 1 if raised.size else b
        if out and a - out[-1][1] < MIN_VENT_S * rate_hz:
            out[-1][1] = b
        else:
            out.append([a1, b])
    return [(a, b) for a, b in out if b - a >= MIN_STEP_S * rate_hz]


def _held_levels(pressure, a: int, b: int, rise: float, rate_hz: float) -> list[tuple[int, int, float]]:
    """Held levels ``(start, stop, level [Pa])`` inside the step ``[a, b)``, in time order; held runs
    whose levels differ by less than ``rise`` are one level (module doc)."""
    w = max(int(LEVEL_S * rate_hz), 3)
    if b - a < 3 * w:
        return []
    mean = np.convolve(pressure[a:b], np.ones(w) / w, mode="same")
    h = w // 2
    change = np.full(b - a, np.inf)
    change[h:-h] = np.abs(mean[2 * h:] - mean[:-2 * h])
    levels: list[tuple[int, int, float]] = []
    for s, e in runs(change <= rise):
        if e - s < w:
            continue
        value = median(pressure[a + s:a + e])
        if levels and abs(value - levels[-1][2]) <= rise:
            levels[-1] = (levels[-1][0], a + e, levels[-1][2])
        else:
            levels.append((a + s, a + e, value))
    return levels


def _releases(length, a: int, b: int, rate_hz: float) -> list[int]:
    """Where the step ``[a, b)`` splits into releases: after each reset (module doc)."""
    if length is None or b - a < 7:
        return []
    part = length[a:b]
    v = -derivative(part, rate_hz, motion.SPAN_S)
    threshold = max(motion.MIN_VELOCITY_M_S, 5.0 * noise_level(v))
    hold = max(int(MIN_HOLD_S * rate_hz), 5)
    moved = ISOMETRIC_LENGTH_FRACTION * abs(median(part))
    band = max(6.0 * noise_level(part), 0.2 * moved)
    cuts = []
    for s, e in runs(-v > threshold):
        if e - s < 3 or e + hold >= len(part) or part[e] - part[max(s - 1, 0)] <= moved \
                or np.ptp(part[e:e + hold]) > band:
            continue
        if np.ptp(smooth(part[e:], rate_hz)) > moved:
            cuts.append(a + e)
    return cuts


def _same_length(length, i: int, lo: int, hi: int, step: int) -> int:
    """Walk from ``i`` by ``step`` towards ``lo`` or ``hi`` while the length stays at its value at ``i``."""
    if length is None or hi <= lo:
        return lo if step < 0 else hi
    tol = max(6.0 * noise_level(length[lo:hi]), 0.2 * ISOMETRIC_LENGTH_FRACTION * abs(float(length[i])))
    part = length[lo:i] if step < 0 else length[i:hi]
    off = np.flatnonzero(np.abs(part - length[i]) > tol)
    if not off.size:
        return lo if step < 0 else hi
    return lo + int(off[-1]) + 1 if step < 0 else i + int(off[0])


def _pieces(pressure, length, steps, rise, rate_hz) -> list[tuple[int, int, str]]:
    """Each step as its trials' active segments ``(a, b, kind)``, ``kind`` ``"step"`` (vented before
    it), ``"staircase level"`` or ``"release under a held pressure"`` (module doc). The last segment
    of a step ends with its last held level (the vent that follows is not driven)."""
    out = []
    for a, b in steps:
        levels = _held_levels(pressure, a, b, rise, rate_hz)
        b = levels[-1][1] if levels else b
        stairs = {first[1] for first in levels[:-1]}
        cuts = sorted(c for c in stairs | set(_releases(length, a, b, rate_hz)) if a < c < b)
        kinds = ["step"] + ["staircase level" if c in stairs else "release under a held pressure" for c in cuts]
        edges = [a] + cuts + [b]
        out += [(s, e, kind) for s, e, kind in zip(edges, edges[1:], kinds)]
    return out


def _kpa(value_pa: float) -> str:
    return f"{value_pa / 1e3:.4g} kPa"


def pressure_steps(pressure, length, rate_hz: float) -> list[tuple[int, int, int, int, str]]:
    """The trials of a recording whose activation is a pressure (rules in the module doc).

    Parameters
    ----------
    pressure : numpy.ndarray
        The activation column [Pa] (chamber or supply pressure, gauge).
    length : numpy.ndarray or None
        The length column [m], to keep each trial at its step's length and to split releases.
    rate_hz : float
        Sample rate [Hz].

    Returns
    -------
    list of (int, int, int, int, str)
        ``(start, stop, active_start, active_stop, evidence)`` per trial, in time order; empty when
        the pressure never rises clearly above its baseline and is not held throughout.
    """
    pressure = np.asarray(pressure, dtype=float)
    n = len(pressure)
    baseline, rise, sigma = _baseline_and_rise(pressure)
    smoothed = smooth(pressure, rate_hz)
    steps = _pressurized(pressure, smoothed, baseline, rise, rate_hz)
    held = not steps and n > 0 and baseline > RISE_NOISE * sigma       # pressurized throughout, never vented
    pieces = _pieces(pressure, length, [(0, n)] if held else steps, rise, rate_hz)
    out = []
    for k, (a, b, kind) in enumerate(pieces):
        prev_end = pieces[k - 1][1] if k else 0
        next_start, next_kind = (pieces[k + 1][0], pieces[k + 1][2]) if k + 1 < len(pieces) else (n, "step")
        before = (prev_end + a) // 2 if kind == "step" else prev_end
        after = (b + next_start) // 2 if next_kind == "step" else next_start
        if kind == "step":       # the baseline: vented (the previous step exhausted) and at the step's length
            pressed = [r for r in runs(smoothed[before:a] > baseline + 0.5 * rise) if r[1] < a - before]
            before = before + pressed[-1][1] if pressed else before      # (not this step's own rise)
        start = _same_length(length, a, before, a, -1) if kind == "step" else a
        stop = _same_length(length, b - 1, b, after, 1) if b < after else b
        level = _kpa(median(pressure[a:b]))
        evidence = (f"pressure held at {level} throughout the recording" if held and kind == "step" else
                    f"pressure step to {level} from {_kpa(baseline)} (rise threshold {_kpa(rise)})"
                    if kind == "step" else f"{kind} at {level}")
        out.append((start, max(stop, b), a, b, evidence))
    return out
