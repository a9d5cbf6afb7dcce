"""Find the trials of a tidy bench table: explicit windows, ``trial`` ids, the Aurora protocol array,
the stim channel, or the steps of a pressure activation (:mod:`.pressure_steps`), in that order of
precedence.

A :class:`Trial` is a contiguous slice of the table plus the *active segment* inside it: the interval
over which the muscle is driven (the whole trial for ``trial`` ids and explicit windows; the stimulus
interval for stim- or protocol-found trials; the held pressure for a pressure step). Extractors look
for their steady window inside the active segment; the samples before it (when there are any) are the
trial's unactivated baseline.

Aurora protocol array: its timeline (:mod:`.protocol`) gives one trial per stimulus, or per sine wave
for a work loop, and each trial carries the protocol the array commands (``hint``) with the step it
rests on (``evidence``): a stimulus with no commanded motion is isometric, one during a ``Sine Wave``
a work loop, during a ``Ramp`` isovelocity, during a force step isotonic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.errors import ValidationError
from actuator_design.work.extract import pressure_steps
from actuator_design.work.extract.protocol import STIMULUS_KINDS, protocol_events
from actuator_design.work.extract.signals import median, run_bounds

#: Pulses of the stim channel closer than this [s] belong to one stimulus train (a tetanus).
STIM_MERGE_GAP_S = 0.1


@dataclass(frozen=True)
class Trial:
    """One trial: rows ``[start, stop)`` of the table and the active segment ``[active_start, active_stop)``.

    Attributes
    ----------
    trial : int or str
        Trial id shown to the user.
    start, stop : int
        Row range of the trial in the table.
    active_start, active_stop : int
        Row range over which the muscle is driven (inside ``[start, stop)``).
    detection : str
        ``"trial column"``, ``"protocol array"``, ``"stim channel"``, ``"pressure steps"`` or
        ``"explicit window"``.
    action : str or None
        Protocol action (``"Stimulus-Tetanus"``) when found from the protocol array.
    explicit : bool
        True when the window was given by the user: it is used as is, without steady-state detection.
    hint : str or None
        The protocol the recording's metadata commands for this trial (``"isometric"``,
        ``"isotonic"``, ``"isovelocity"``, ``"work loop"``); None when it says nothing.
    evidence : str
        What ``hint`` rests on (the protocol step and its values, or the metadata field).
    """

    trial: object
    start: int
    stop: int
    active_start: int
    active_stop: int
    detection: str
    action: str | None = None
    explicit: bool = False
    hint: str | None = None
    evidence: str = ""

    @property
    def description(self) -> str:
        """How the trial and its window were found, for the point's ``detection`` field."""
        return "explicit window" if self.explicit else f"{self.detection}; steady window detected"

    @property
    def stimulus(self) -> str | None:
        """``"twitch"``, ``"tetanus"`` or ``"train"`` when the protocol array stimulates this trial."""
        return STIMULUS_KINDS.get((self.action or "").lower())


def parse_window(text: str) -> tuple[float, float]:
    """``"T0:T1"`` (seconds) -> ``(t0, t1)``.

    Raises
    ------
    ValidationError
        Not two numbers separated by ``:``, or ``t1 <= t0``.
    """
    parts = str(text).split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        t0, t1 = float(parts[0]), float(parts[1])
    except ValueError:
        raise ValidationError(f"window '{text}' is not T0:T1 in seconds; write e.g. --window 1.2:1.8") from None
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ValidationError(f"window '{text}' is empty or not finite; give T0 < T1 in seconds")
    return t0, t1


def _protocol_trials(events) -> list[tuple[float, float, str, str | None, str]]:
    """(start [s], end [s], action, protocol hint, evidence) of each trial the protocol commands.

    A stimulus during a sine wave makes one work-loop trial spanning the sine wave (a sine wave without
    a stimulus is a passive work loop); a stimulus during a length ramp is an isovelocity trial, during
    a force step an isotonic one; a stimulus alone, with no commanded motion, is isometric.
    """
    motions = [e for e in events if not e.is_stimulus and e.end_s > e.start_s]
    stimuli = [e for e in events if e.is_stimulus]
    out, used = [], set()
    for stim in stimuli:
        motion = next((m for m in motions if m.start_s <= stim.end_s and stim.start_s <= m.end_s), None)
        if motion is None:
            out.append((stim.start_s, stim.end_s, stim.action, "isometric",
                        f"protocol array: {stim.describe()}, no commanded length change"))
            continue
        hint = {"sine wave": "work loop", "length ramp": "isovelocity", "force step": "isotonic"}.get(motion.kind)
        if id(motion) in used:
            continue
        used.add(id(motion))
        start, end = (motion.start_s, motion.end_s) if hint == "work loop" else (stim.start_s, stim.end_s)
        out.append((start, end, stim.action, hint, f"protocol array: {motion.describe()} during {stim.describe()}"))
    for motion in motions:
        if motion.kind == "sine wave" and id(motion) not in used:
            out.append((motion.start_s, motion.end_s, motion.action, "work loop",
                        f"protocol array: {motion.describe()}, unstimulated"))
    return sorted(out)


def _index(time: np.ndarray, t: float) -> int:
    return int(np.searchsorted(time, t, side="left"))


def _window_rows(time, t0, t1, offset, label, source) -> tuple[int, int]:
    t_min, t_max = float(time[0]), float(time[-1])
    if t0 < t_min or t1 > t_max:
        raise ValidationError(f"window {t0:g}:{t1:g} s lies outside the data{label} ({t_min:g} to {t_max:g} s); "
                              "give a window inside the recording", source=source)
    i0, i1 = _index(time, t0), int(np.searchsorted(time, t1, side="right"))
    if i1 - i0 < 3:
        raise ValidationError(f"window {t0:g}:{t1:g} s holds {i1 - i0} samples{label}; give a longer window",
                              source=source)
    return offset + i0, offset + i1


def _from_windows(time, windows, trial_ids, source) -> list[Trial]:
    """Windows in absolute table time; when time restarts in each trial, in every trial's own time."""
    trials = []
    if trial_ids is not None and np.any(np.diff(time) <= 0):
        change = np.flatnonzero(np.diff(trial_ids) != 0) + 1
        for a, b in zip(np.concatenate(([0], change)), np.concatenate((change, [len(trial_ids)]))):
            tid = int(trial_ids[a])
            for t0, t1 in windows:
                i0, i1 = _window_rows(time[a:b], t0, t1, int(a), f" of trial {tid}", source)
                trials.append(Trial(tid if len(windows) == 1 else f"{tid} window {t0:g}:{t1:g}", i0, i1, i0, i1,
                                    "explicit window", explicit=True))
        return trials
    for k, (t0, t1) in enumerate(windows, start=1):
        i0, i1 = _window_rows(time, t0, t1, 0, "", source)
        label = f"window {k}"
        if trial_ids is not None:
            ids = np.unique(trial_ids[i0:i1])
            if len(ids) > 1:
                raise ValidationError(f"window {t0:g}:{t1:g} s spans trials {', '.join(map(str, ids))}; give "
                                      "a window inside one trial", source=source)
            label = int(ids[0])
        trials.append(Trial(label, i0, i1, i0, i1, "explicit window", explicit=True))
    return trials


def _from_stim(time, stim) -> list[Trial]:
    """One trial per stimulus train: pulses of the stim channel (above half its peak) closer than
    ``STIM_MERGE_GAP_S`` from the end of one to the start of the next are one train."""
    starts, stops = run_bounds(stim > 0.5 * float(np.max(stim)))
    gaps = time[starts[1:]] - time[stops[:-1] - 1]
    first = np.concatenate(([0], np.flatnonzero(~(gaps <= STIM_MERGE_GAP_S)) + 1))
    last = np.concatenate((first[1:] - 1, [len(starts) - 1]))
    merged = list(zip(starts[first].tolist(), stops[last].tolist()))
    bounds = [0] + [(merged[k][1] + merged[k + 1][0]) // 2 for k in range(len(merged) - 1)] + [len(time)]
    return [Trial(f"stim {k + 1}", bounds[k], bounds[k + 1], a, b, "stim channel")
            for k, (a, b) in enumerate(merged)]


def _from_protocol(time, steps, source) -> list[Trial]:
    trials = []
    onsets = [_index(time, s[0]) for s in steps]
    bounds = [0] + [(_index(time, steps[k][1]) + onsets[k + 1]) // 2 for k in range(len(steps) - 1)] + [len(time)]
    for k, (t_on, t_off, action, hint, evidence) in enumerate(steps):
        a = onsets[k]
        if a >= len(time):
            raise ValidationError(f"protocol step {k + 1} ({action} at {t_on:g} s) starts after the data end "
                                  f"({time[-1]:g} s); the recording is truncated", source=source)
        b = max(int(np.searchsorted(time, t_off, side="right")), a + 1)
        trials.append(Trial(f"protocol {k + 1}", bounds[k], bounds[k + 1], a, min(b, len(time)), "protocol array",
                            action=action, hint=hint, evidence=evidence))
    return trials


#: The columns extraction reads as float arrays (the rest, ``trial`` and ``stim``, keep their dtype).
FLOAT_COLUMNS = ("time", "length", "force", "activation")


def table_columns(table) -> dict:
    """The columns of a tidy table that trials and extraction read, as numpy arrays, taken once.

    pandas deep-copies a frame's ``attrs`` into every column it hands out, and builds a Series for
    each; for a rig recording's metadata (header, calibration, mapping) that costs more than the
    extraction's arithmetic on the column, so a numeric table's values are taken once, as one array;
    the ``trial`` ids (which keep their integer type), and every column of a table with text,
    nullable or mixed columns (which pandas converts one by one), from a view without its ``attrs``.

    Returns
    -------
    dict of numpy.ndarray
        ``time``, ``length``, ``force``, ``activation`` (float) and ``trial``, ``stim`` (as stored), those
        the table has.
    """
    import pandas as pd

    names = list(table.columns)
    values = table.to_numpy()
    view = pd.DataFrame(table, copy=False) if values.dtype == object or "trial" in names else None
    if values.dtype == object:          # text, nullable or mixed columns: pandas converts each one
        columns = {c: view[c].to_numpy(dtype=float) for c in FLOAT_COLUMNS if c in names}
        columns.update({c: view[c].to_numpy() for c in ("stim",) if c in names})
    else:
        columns = {c: np.asarray(values[:, names.index(c)], dtype=float) for c in FLOAT_COLUMNS if c in names}
        columns.update({c: values[:, names.index(c)] for c in ("stim",) if c in names})
    if "trial" in names:
        columns["trial"] = view["trial"].to_numpy()
    return columns


def find_trials(table, *, windows=None, source=None) -> list[Trial]:
    """Trials of a tidy table.

    Parameters
    ----------
    table : pandas.DataFrame
        Tidy bench table (``time`` required; ``trial``, ``stim`` and protocol metadata optional).
    windows : sequence of (float, float) or str, optional
        Explicit windows [s] (or ``"T0:T1"`` strings); they override detection. Times of the table's
        ``time`` column; when time restarts in each trial, every window applies within every trial.
    source : str, optional
        File named in messages.

    Returns
    -------
    list of Trial

    Raises
    ------
    ValidationError
        No time column; a window outside the data or spanning two trials; a stim channel in a
        pressure unit (the pressure is the activation); nothing to find trials from (no trial ids, no
        stimulus in the protocol, no stim channel, no pressure that steps, no window).
    """
    require_time(table, source)
    return trials_of(table_columns(table), table.attrs.get("actuator_design") or {}, windows=windows, source=source)


def require_time(table, source) -> None:
    """Refuse (ValidationError) a table without a ``time`` column, naming ``source``."""
    if "time" not in table:
        raise ValidationError("the table has no time column; trials and windows need time (give a sample "
                              "rate in a rig profile)", source=source)


def trials_of(columns: dict, meta: dict, *, windows=None, source=None) -> list[Trial]:
    """:func:`find_trials` on the columns of :func:`table_columns` (``time`` among them) and the
    table's metadata ``meta``."""
    time = columns["time"]
    trial_ids = columns.get("trial")
    if windows:
        parsed = [parse_window(w) if isinstance(w, str) else (float(w[0]), float(w[1])) for w in windows]
        if trial_ids is None and np.any(np.diff(time) <= 0):  # pragma: no cover - read_bench refuses it
            raise ValidationError("time is not increasing; windows cannot be placed", source=source)
        return _from_windows(time, parsed, trial_ids, source)
    if trial_ids is not None:
        trials = []
        change = np.flatnonzero(np.diff(trial_ids) != 0) + 1
        for a, b in zip(np.concatenate(([0], change)), np.concatenate((change, [len(trial_ids)]))):
            trials.append(Trial(int(trial_ids[a]), int(a), int(b), int(a), int(b), "trial column"))
        if "activation" in columns and meta.get("activation_unit") == "Pa":
            rate = sample_rate(meta, time, source)
            trials = [_stepped(t, columns, rate) for t in trials]
        return trials
    steps = _protocol_trials(protocol_events(meta.get("protocol")))
    if steps:
        return _from_protocol(time, steps, source)
    if "stim" in columns and pressure_steps.is_pressure_unit((meta.get("units") or {}).get("stim")):
        raise ValidationError(f"the stim channel is a pressure ({meta['units']['stim']}): map that channel as the "
                              "activation (--map activation=<channel>), not as stim; its pressure steps are then "
                              "found as trials", source=source)
    if "stim" in columns and float(np.max(columns["stim"])) > 0:
        return _from_stim(time, np.asarray(columns["stim"], dtype=float))
    if "activation" in columns and meta.get("activation_unit") == "Pa":
        found = _from_pressure(columns, sample_rate(meta, time, source))
        if found:
            return found
    raise ValidationError("no trials found: the table has no trial ids, its protocol has no stimulus step, "
                          "there is no stim channel (or it never fires) and no pressure column that steps; "
                          "map the stim channel with --map stim=<channel>, the pressure with --map "
                          "activation=<channel>, or give --window T0:T1", source=source)


def sample_rate(meta: dict, time: np.ndarray, source) -> float:
    """The sample rate [Hz] extraction uses: the metadata's ``sample_rate_hz``, else one over the median
    positive step of ``time`` [s] (the whole recording's time column).

    Raises
    ------
    ValidationError
        No rate in the metadata and time does not advance.
    """
    rate = meta.get("sample_rate_hz")
    if rate:
        return float(rate)
    dt = np.diff(time)
    dt = dt[dt > 0]
    if not dt.size:
        raise ValidationError("cannot tell the sample rate (time does not advance)", source=source)
    return 1.0 / median(dt)


def _stepped(trial: Trial, columns, rate: float) -> Trial:
    """A trial-column trial of a pneumatic recording whose pressure steps once inside it, after a vented
    start: its active segment is the step, its vented start the baseline (:mod:`.pressure_steps`);
    any other trial as it is (a 0 kPa hold, a pressure held throughout)."""
    a, b = trial.start, trial.stop
    found = _from_pressure({c: columns[c][a:b] for c in ("activation", "length") if c in columns}, rate)
    if len(found) != 1 or found[0].active_start < 5:
        return trial
    step = found[0]
    return Trial(trial.trial, a, b, a + step.active_start, a + step.active_stop,
                 f"{pressure_steps.DETECTION} in a trial column", evidence=step.evidence)


def _from_pressure(columns, rate: float) -> list[Trial]:
    """Trials of a pneumatic recording at ``rate`` [Hz]: one per pressure step (:mod:`.pressure_steps`)."""
    length = np.asarray(columns["length"], dtype=float) if "length" in columns else None
    found = pressure_steps.pressure_steps(np.asarray(columns["activation"], dtype=float), length, float(rate))
    return [Trial(f"pressure {k + 1}", start, stop, a, b, pressure_steps.DETECTION, evidence=evidence)
            for k, (start, stop, a, b, evidence) in enumerate(found)]
