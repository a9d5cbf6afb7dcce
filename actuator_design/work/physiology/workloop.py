"""Work-loop analysis: net work and power per length cycle, as workloopR's ``analyze_workloop``.

Per cycle (samples from :mod:`.cycles`), in SI units (workloopR works in mm and mN and converts):

- net work ``W = −Σ ½ (L[i+1] − L[i]) (F[i+1] + F[i])`` [J] (trapezoidal ``−∮F dL``);
- work-rate power ``W · f`` [W];
- workloopR's power: velocity ``v = −ΔL · rate`` (shortening positive) on samples 2..n, filtered by R's
  zero-state ``filtfilt`` with ``butter(2, 0.05)`` (:mod:`.filters`), times the force at the same samples,
  averaged [W]. The filter starts each cycle from zero, so this differs from ``W · f`` (by about 9 % on
  workloopR's own example file);
- the stimulation phase: the onset of the stimulus train that starts in the cycle (a pulse more than a
  quarter cycle after the previous one) as a percentage of the cycle (workloopR's ``Percent_of_Cycle``
  scale, 0 at the first sample and 100 at the last); none when no train starts in the cycle.

Gear ratio and position inversion come from the rig profile (``gear_ratio`` and ``sign`` of the length
and force channels: workloopR's ``fix_GR(GR)`` is a length gear ratio 1/GR and a force gear ratio GR;
``invert_position`` is length sign −1).
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.physiology import CycleTrace, CycleWork, TrialWorkLoops, WorkLoopResult
from actuator_design.domain.physiology.work_loops import POWER_CHOICES
from actuator_design.errors import ValidationError
from actuator_design.work.physiology.cycles import CYCLE_DEFINITIONS, split_cycles
from actuator_design.work.physiology.filters import workloopr_smooth
from actuator_design.work.physiology.recording import Recording, protocol_action, recordings

#: Largest relative difference between the cycle frequency and the length signal's own frequency.
FREQUENCY_TOLERANCE = 0.15


def net_work(length: np.ndarray, force: np.ndarray) -> float:
    """``−∮F dL`` by the trapezoidal rule [J], for length [m] and force [N] over one cycle."""
    return float(-0.5 * np.sum(np.diff(length) * (force[1:] + force[:-1])))


def workloopr_power(length: np.ndarray, force: np.ndarray, rate_hz: float) -> np.ndarray:
    """workloopR's instantaneous power ``F · v_f`` [W] on samples 2..n of one cycle."""
    velocity = -np.diff(length) * rate_hz
    return force[1:] * workloopr_smooth(velocity)


def signal_frequency(rec: Recording) -> float:
    """Frequency [Hz] of the largest spectral peak of the length signal (mean removed, zero-padded FFT)."""
    x = rec.length - rec.length.mean()
    n_fft = 16 * (1 << int(np.ceil(np.log2(x.size))))
    spectrum = np.abs(np.fft.rfft(x, n_fft))
    freqs = np.fft.rfftfreq(n_fft, 1.0 / rec.rate_hz)
    usable = freqs > 2.0 * rec.rate_hz / x.size  # at least two cycles in the record
    return float(freqs[usable][np.argmax(spectrum[usable])])


def cycle_frequency(rec: Recording, frequency_hz: float | None) -> tuple[float, str]:
    """The cycle frequency [Hz] and where it came from: ``frequency_hz``, else the protocol's Sine Wave."""
    if frequency_hz is not None:
        if not np.isfinite(frequency_hz) or frequency_hz <= 0:
            raise rec.fail(f"cycle frequency {frequency_hz!r} Hz is not positive; give the sine frequency")
        return float(frequency_hz), "given"
    step = protocol_action(rec, "sine wave")
    values = (step or {}).get("parameter_values") or []
    if not values or not values[0] > 0:
        raise rec.fail("no cycle frequency: the protocol has no Sine Wave step with a frequency; "
                       "give the frequency (frequency_hz)")
    return float(values[0]), "protocol"


def _protocol_facts(rec: Recording) -> dict:
    facts = {}
    sine = (protocol_action(rec, "sine wave") or {}).get("parameter_values") or []
    if len(sine) > 1:
        facts["amplitude_m"] = sine[1] * 1e-3
    train = (protocol_action(rec, "stimulus-train") or {}).get("parameter_values") or []
    if len(train) > 3:
        facts["stimulus_frequency_hz"], facts["stimulus_pulses"] = train[1], int(train[3])
    return facts


def train_onsets(stim: np.ndarray | None, gap_samples: float) -> np.ndarray:
    """0-based samples where a stimulus train starts: pulse onsets (rising edges through half the maximum)
    more than ``gap_samples`` after the previous pulse onset."""
    if stim is None or not np.any(stim > 0):
        return np.zeros(0, dtype=int)
    high = stim >= 0.5 * np.max(stim)
    onsets = np.flatnonzero(high & ~np.concatenate([[False], high[:-1]]))
    return onsets[np.concatenate([[True], np.diff(onsets) > gap_samples])]


def _stim_phase(onsets: np.ndarray, start: int, stop: int) -> float | None:
    inside = onsets[(onsets >= start) & (onsets < stop)]
    return None if not inside.size else float((inside[0] - start) / (stop - start - 1) * 100.0)


def _workloopr_phase(rec: Recording, frequency_hz: float) -> float | None:
    if rec.stim is None or not np.any(rec.stim > 0):
        return None
    phase = (np.argmax(rec.stim) - np.argmax(rec.length)) / rec.rate_hz * frequency_hz + 0.25
    return float(((phase + 0.5) % 1.0 - 0.5) * 100.0)


def _checked(rec: Recording, frequency_hz, definition: str):
    if rec.length is None:
        raise rec.fail("no length channel: a work loop needs length; map one (mapping length=CHANNEL)")
    if definition not in CYCLE_DEFINITIONS:
        raise ValidationError(f"unknown cycle definition {definition!r}; use one of {', '.join(CYCLE_DEFINITIONS)}")
    freq, origin = cycle_frequency(rec, frequency_hz)
    measured = signal_frequency(rec)
    if abs(measured / freq - 1.0) > FREQUENCY_TOLERANCE:
        raise rec.fail(f"cycle frequency {freq:g} Hz ({origin}) disagrees with the length signal, which "
                       f"oscillates at {measured:.3g} Hz; give the sine frequency of this trial")
    return freq, origin, measured


def _cycle(rec: Recording, k: int, start: int, stop: int, freq: float, power: str, onsets: np.ndarray):
    length, force = rec.length[start:stop], rec.force[start:stop]
    work = net_work(length, force)
    inst = workloopr_power(length, force, rec.rate_hz)
    by_choice = {"work-rate": work * freq, "workloopr": float(np.mean(inst))}
    cycle = CycleWork(cycle=k, start_sample=int(start), samples=int(stop - start), start_time_s=float(rec.time[start]),
                      work_j=work, power_work_rate_w=by_choice["work-rate"], power_workloopr_w=by_choice["workloopr"],
                      net_power_w=by_choice[power], stim_phase_percent=_stim_phase(onsets, start, stop))
    return cycle, CycleTrace(k, rec.time[start:stop], length, force, np.concatenate([[np.nan], inst]))


def trial_work_loops(rec: Recording, *, cycles: str = "lo", keep=None, frequency_hz=None,
                     power: str = "work-rate") -> TrialWorkLoops:
    """Work loops of one trial (see :func:`analyze_work_loops`)."""
    freq, origin, measured = _checked(rec, frequency_hz, cycles)
    bounds, _ = split_cycles(rec.length, freq, rec.rate_hz, cycles)
    total = max(bounds.size - 1, 0)
    if total < 2:
        raise rec.fail(f"only {total} complete {cycles} cycle(s) found at {freq:g} Hz; a work-loop analysis "
                       "needs at least two: record more cycles or check the cycle frequency")
    wanted = list(range(1, total + 1)) if keep is None else [int(k) for k in keep]
    missing = [k for k in wanted if not 1 <= k <= total]
    if missing or not wanted:
        raise rec.fail(f"cycles {missing or wanted} do not exist: the trial has {cycles} cycles 1 to {total}; "
                       "keep cycles in that range")
    onsets = train_onsets(rec.stim, 0.25 * rec.rate_hz / freq)
    done = [_cycle(rec, k, bounds[k - 1], bounds[k], freq, power, onsets) for k in wanted]
    return TrialWorkLoops(source=rec.source, trial=rec.trial, cycle_definition=cycles, cycle_frequency_hz=freq,
                          cycle_frequency_source=origin, signal_frequency_hz=measured, rate_hz=rec.rate_hz,
                          total_cycles=total, phase_percent=_workloopr_phase(rec, freq),
                          protocol=_protocol_facts(rec), cycles=tuple(c for c, _ in done),
                          traces=tuple(t for _, t in done))


def analyze_work_loops(table_or_path, *, cycles: str = "lo", keep=None, frequency_hz: float | None = None,
                       power: str = "work-rate", format=None, mapping=None, profile=None) -> WorkLoopResult:
    """Net work and power per length cycle of every work-loop trial, as workloopR computes them.

    Parameters
    ----------
    table_or_path : path-like, pandas.DataFrame, or a list of them
        Rig files or tidy tables with ``time``, ``length``, ``force`` (and ``stim`` for the phase).
    cycles : {"lo", "p2p", "t2t"}
        Cycle definition (:mod:`actuator_design.work.physiology.cycles`).
    keep : sequence of int, optional
        Cycles to report, numbered from 1 (default: every complete cycle).
    frequency_hz : float, optional
        Cycle frequency [Hz]; default: the DMC protocol's Sine Wave frequency.
    power : {"work-rate", "workloopr"}
        Which net power fills ``net_power_w``: ``W · f`` (default) or workloopR's filtered ``mean(F·v)``.
        Both are always reported.
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench` (gear ratio and inversion come from the profile).

    Raises
    ------
    ValidationError
        No length channel or cycle frequency, a frequency that disagrees with the length signal by more
        than 15 %, fewer than two complete cycles, or cycles to keep that do not exist (naming the trial).
    """
    if power not in POWER_CHOICES:
        raise ValidationError(f"unknown power {power!r}; use one of {', '.join(POWER_CHOICES)}")
    items = table_or_path if isinstance(table_or_path, (list, tuple)) else [table_or_path]
    trials = [trial_work_loops(rec, cycles=cycles, keep=keep, frequency_hz=frequency_hz, power=power)
              for item in items for rec in recordings(item, format=format, mapping=mapping, profile=profile)]
    return WorkLoopResult(power=power, trials=tuple(trials))
