"""Isometric twitch and tetanus timing with workloopR's ``isometric_timing`` definitions.

For one trial, with force F and stim channel S:

- the stimulus is the first sample with the maximum of S; the peak is the first sample with the
  maximum of F;
- ``level(p) = F_stim + p/100 · (F_peak − F_stim)``;
- rising ``p`` is the first sample with ``F > level(p)``, searched from the stimulus on (workloopR searches
  the whole record: the two agree unless the baseline before the stimulus exceeds the level);
- relaxing ``p`` is the last sample with ``F > level(p)``.

A tetanus (more than one stimulus pulse, or a ``Stimulus-Tetanus``/``Stimulus-Train`` protocol step) also
gets its stimulus end (the last sample with S at half its maximum or above) and the intervals from there
to each relaxing point; workloopR reports no relaxation for a tetanus. Times are on the recording's clock
and also on workloopR's, which counts samples from 1 (one sample later).

References
----------
Baliga VB, Senthivasan S (2019). workloopR, J Open Source Softw 4(43), 1856 (``isometric_timing``).
Ahn AN, Full RJ (2002). A motor and a brake. J Exp Biol 205, 379–389.
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.physiology import TimingPoint, TimingResult, TrialTiming
from actuator_design.errors import ValidationError
from actuator_design.work.physiology.recording import Recording, protocol_action, recordings

DEFAULT_RISE = (10.0, 90.0)
DEFAULT_RELAX = (90.0, 50.0)


def _check_set_points(values, name: str) -> tuple[float, ...]:
    values = tuple(float(v) for v in values)
    bad = [v for v in values if not 0.0 < v < 100.0]
    if bad or not values:
        raise ValidationError(f"{name} set points must lie strictly between 0 and 100 %, got "
                              f"{', '.join(f'{v:g}' for v in values) or 'none'}; give e.g. 10,90")
    return values


def stimulus_pulses(stim: np.ndarray) -> int:
    """Number of pulses: rising edges of ``stim`` through half its maximum."""
    high = stim >= 0.5 * np.max(stim)
    return int(np.count_nonzero(high[1:] & ~high[:-1]) + bool(high[0]))


def trial_type(rec: Recording) -> str:
    """``"twitch"`` or ``"tetanus"``: from the protocol action, else from the number of stimulus pulses."""
    if protocol_action(rec, "stimulus-twitch") is not None:
        return "twitch"
    if protocol_action(rec, "stimulus-tetanus") or protocol_action(rec, "stimulus-train"):
        return "tetanus"
    return "twitch" if stimulus_pulses(rec.stim) == 1 else "tetanus"


def _checked_stim(rec: Recording) -> np.ndarray:
    if rec.stim is None:
        raise rec.fail("no stim channel: timing needs the stimulus; map one (mapping stim=CHANNEL)")
    if not np.any(rec.stim > 0):
        raise rec.fail("the stim channel never goes above 0: no stimulus to time from; map the stim channel")
    return rec.stim


def _point(rec: Recording, name: str, percent, index: int) -> TimingPoint:
    return TimingPoint(name=name, percent=percent, sample=int(index), time_s=float(rec.time[index]),
                       force_n=float(rec.force[index]), time_workloopr_s=(index + 1) / rec.rate_hz)


def _set_points(rec: Recording, stim_i: int, peak_i: int, rise, relax) -> list[TimingPoint]:
    force = rec.force
    base, span = force[stim_i], force[peak_i] - force[stim_i]
    points = []
    for p in rise:
        above = np.flatnonzero(force[stim_i:] > base + p / 100.0 * span)
        points.append(_point(rec, "rising", p, stim_i + above[0]))
    for p in relax:
        points.append(_point(rec, "relaxing", p, np.flatnonzero(force > base + p / 100.0 * span)[-1]))
    return points


def _intervals(points: list[TimingPoint], kind: str, rise, relax) -> dict:
    by = {(p.name, p.percent): p.time_s for p in points}
    out = {"time_to_peak": by[("peak", None)] - by[("stimulus", None)]}
    if len(rise) > 1:
        out[f"rise_{rise[0]:g}_{rise[-1]:g}"] = by[("rising", rise[-1])] - by[("rising", rise[0])]
    for p in relax:
        out[f"peak_to_relax_{p:g}"] = by[("relaxing", p)] - by[("peak", None)]
        if kind == "tetanus":
            out[f"stimulus_end_to_relax_{p:g}"] = by[("relaxing", p)] - by[("stimulus_end", None)]
    return out


def trial_timing(rec: Recording, rise=DEFAULT_RISE, relax=DEFAULT_RELAX) -> TrialTiming:
    """Timing of one isometric trial (see the module docstring).

    Raises
    ------
    ValidationError
        No stim channel, a stim channel that never goes high, or force that does not rise after the
        stimulus; set points outside (0, 100) %.
    """
    rise, relax = _check_set_points(rise, "rising"), _check_set_points(relax, "relaxing")
    stim = _checked_stim(rec)
    stim_i, peak_i = int(np.argmax(stim)), int(np.argmax(rec.force))
    if peak_i <= stim_i:
        raise rec.fail(f"the force peaks at {rec.time[peak_i]:.4f} s, not after the stimulus at "
                       f"{rec.time[stim_i]:.4f} s: not an isometric response to it; check the stim channel")
    kind = trial_type(rec)
    points = [_point(rec, "stimulus", None, stim_i), _point(rec, "peak", None, peak_i)]
    if kind == "tetanus":
        points.append(_point(rec, "stimulus_end", None, np.flatnonzero(stim >= 0.5 * stim.max())[-1]))
    points += _set_points(rec, stim_i, peak_i, rise, relax)
    return TrialTiming(source=rec.source, trial=rec.trial, type=kind, rate_hz=rec.rate_hz, points=tuple(points),
                       intervals_s=_intervals(points, kind, rise, relax),
                       peak_force_n=float(rec.force[peak_i]),
                       active_force_n=float(rec.force[peak_i] - rec.force[stim_i]),
                       trace=(rec.time, rec.force))


def isometric_timing(table_or_path, rise=DEFAULT_RISE, relax=DEFAULT_RELAX, *, format=None, mapping=None,
                     profile=None) -> TimingResult:
    """Twitch and tetanus timing of every trial of rig files or tidy tables, as workloopR defines it.

    Parameters
    ----------
    table_or_path : path-like, pandas.DataFrame, or a list of them
        Rig files (any format the rig readers take) or tidy tables with ``time``, ``force`` and ``stim``.
    rise, relax : sequence of float
        Rising and relaxing set points [%], strictly between 0 and 100 (default 10, 90 and 90, 50).
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench`.

    Returns
    -------
    TimingResult
        One :class:`TrialTiming` per trial.
    """
    items = table_or_path if isinstance(table_or_path, (list, tuple)) else [table_or_path]
    trials = [trial_timing(rec, rise, relax)
              for item in items for rec in recordings(item, format=format, mapping=mapping, profile=profile)]
    return TimingResult(trials=tuple(trials))
