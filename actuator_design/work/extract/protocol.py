"""The timeline of an Aurora DMC protocol array: when each stimulus and each commanded motion happens.

Timing (Aurora Scientific DMC): each step's ``wait_s`` is waited *before* the step; stimulus steps
(``Stimulus-Twitch``, ``Stimulus-Tetanus``, ``Stimulus-Train``) and ``Step`` take no time on the
protocol clock (their pulses start ``offset_s`` after the step), while ``Sine Wave`` (``cycles /
frequency_hz``) and ``Ramp`` (``duration_s``) run before the next wait starts. So the real
``workloop.ddf`` (train at 0, wait 0.01 s, a 6-cycle 28 Hz sine, train off, wait 0.1 s, stop) ends at
0.01 + 6/28 + 0.1 = 0.324 s, its recorded length.

Stimuli: a twitch is one pulse of ``pulse_width_ms``; a tetanus lasts ``duration_s``; a train is
``pulses`` pulses at ``frequency_hz`` (lasting ``(pulses - 1)/frequency_hz`` plus one pulse width),
repeated at ``cycle_frequency_hz`` until the next ``Stimulus-Train`` step or ``Stop`` (a train with
``pulses = 0`` switches trains off). The parameter layouts are those of
:data:`actuator_design.work.rigs.aurora_ddf.PARAMETER_LABELS`, read from ``parameter_values``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: What each stimulus action is called in a point's evidence.
STIMULUS_KINDS = {"stimulus-twitch": "twitch", "stimulus-tetanus": "tetanus", "stimulus-train": "train"}
#: Commanded length motions: the DMC action (lower case) -> kind.
MOTION_KINDS = {"sine wave": "sine wave", "sum-sine wave": "sine wave", "ramp": "length ramp",
                "step": "length step"}


@dataclass(frozen=True)
class ProtocolEvent:
    """One stimulus or commanded motion of a protocol, on the recording's clock.

    Attributes
    ----------
    kind : str
        ``"twitch"``, ``"tetanus"``, ``"train"``, ``"sine wave"``, ``"length ramp"``, ``"length step"``
        or ``"force step"``.
    start_s, end_s : float
        Start and end [s] (a train: its first pulse to the last pulse of its last repetition).
    action : str
        The DMC action as written (``"Stimulus-Tetanus"``).
    labels : dict
        The step's labelled parameter values (``{"offset_s": 0.1, ...}``).
    pulses_s : tuple of (float, float)
        Stimulus bursts [s]: one per train repetition; the whole stimulus otherwise.
    """

    kind: str
    start_s: float
    end_s: float
    action: str
    labels: dict = field(default_factory=dict)
    pulses_s: tuple = ()

    @property
    def is_stimulus(self) -> bool:
        return self.kind in STIMULUS_KINDS.values()

    def describe(self) -> str:
        """``"Stimulus-Tetanus at 0.1 s (offset 0.1 s, frequency 275 Hz, ...)"`` for evidence strings."""
        from actuator_design.formatting import labelled_values_text

        values = labelled_values_text(self.labels)
        return f"{self.action} at {self.start_s:.4g} s" + (f" ({values})" if values else "")


def _labels(step: dict) -> dict:
    from actuator_design.work.rigs.aurora_ddf import PARAMETER_LABELS

    if step.get("parameter_labels"):
        return dict(step["parameter_labels"])
    names = PARAMETER_LABELS.get(str(step.get("action") or "").lower(), ())
    return dict(zip(names, step.get("parameter_values") or []))


def _train_bursts(start: float, labels: dict, until: float) -> tuple:
    rate, pulses = labels.get("frequency_hz") or 0.0, int(labels.get("pulses") or 0)
    width = (labels.get("pulse_width_ms") or 0.0) * 1e-3
    if pulses <= 0 or rate <= 0:
        return ()
    length = (pulses - 1) / rate + width
    cycle = labels.get("cycle_frequency_hz") or 0.0
    if cycle <= 0:
        return ((start, start + length),)
    count = max(1, int(np.floor((until - start) * cycle - 1e-9)) + 1)
    return tuple((start + k / cycle, start + k / cycle + length) for k in range(count))


def protocol_events(protocol) -> list[ProtocolEvent]:
    """The stimuli and motions of a protocol array, in time order (timing rules in the module doc).

    Parameters
    ----------
    protocol : sequence of dict
        Steps as the DMC reader stores them (``wait_s``, ``action``, ``port``, ``parameter_values``).

    Returns
    -------
    list of ProtocolEvent
    """
    clock, timed = 0.0, []
    for step in protocol or ():
        wait = step.get("wait_s")
        clock += float(wait) if wait is not None and np.isfinite(wait) else 0.0
        action = str(step.get("action") or "")
        name, labels = action.lower(), _labels(step)
        timed.append((clock, action, name, labels, str(step.get("port") or "").lower()))
        if name in ("sine wave", "sum-sine wave") and labels.get("frequency_hz"):
            clock += (labels.get("cycles") or 1.0) / labels["frequency_hz"]
        elif name == "ramp":
            clock += labels.get("duration_s") or 0.0
    events = []
    for k, (at, action, name, labels, port) in enumerate(timed):
        if name in STIMULUS_KINDS:
            event = _stimulus_event(at, action, name, labels, timed[k + 1:], clock)
            if event is not None:
                events.append(event)
        elif name in MOTION_KINDS or "force" in name or "force" in port:
            kind = "force step" if ("force" in name or "force" in port) else MOTION_KINDS[name]
            end = at
            if kind == "sine wave" and labels.get("frequency_hz"):
                end = at + (labels.get("cycles") or 1.0) / labels["frequency_hz"]
            elif kind == "length ramp":
                end = at + (labels.get("duration_s") or 0.0)
            events.append(ProtocolEvent(kind, at, end, action, labels))
    return sorted(events, key=lambda e: e.start_s)


def _stimulus_event(at, action, name, labels, later, end_of_protocol) -> ProtocolEvent | None:
    start = at + (labels.get("offset_s") or 0.0)
    kind = STIMULUS_KINDS[name]
    if kind == "twitch":
        width = (labels.get("pulse_width_ms") or 1.0) * 1e-3
        return ProtocolEvent(kind, start, start + width, action, labels, ((start, start + width),))
    if kind == "tetanus":
        duration = labels.get("duration_s")
        if not duration or duration <= 0:
            return None
        return ProtocolEvent(kind, start, start + duration, action, labels, ((start, start + duration),))
    until = next((t for t, _, n, _, _ in later if n in ("stimulus-train", "stop")), end_of_protocol)
    bursts = _train_bursts(start, labels, until)
    if not bursts:
        return None
    return ProtocolEvent(kind, bursts[0][0], bursts[-1][1], action, labels, bursts)


#: Words of a file's protocol or test-type field -> the protocol they name (first match wins).
_METADATA_WORDS = (("work loop", "work loop"), ("workloop", "work loop"), ("sine", "work loop"),
                   ("quick release", "isotonic"), ("quick-release", "isotonic"), ("isotonic", "isotonic"),
                   ("isovelocity", "isovelocity"), ("isokinetic", "isovelocity"), ("ramp", "isovelocity"),
                   ("isometric", "isometric"), ("tetanus", "isometric"), ("twitch", "isometric"))
#: Header fields (last dotted part, lower case) that state a recording's protocol.
_METADATA_FIELDS = ("protocol", "test type", "test_type", "testtype", "experiment", "mode")


def metadata_protocol(header) -> tuple[str, str] | None:
    """The protocol a file's header states, and the field it comes from.

    Parameters
    ----------
    header : Mapping
        Header fields of the recording (TDMS properties as ``group.name``, CSV parameter lines).

    Returns
    -------
    (str, str) or None
        (``"isometric"`` | ``"isotonic"`` | ``"isovelocity"`` | ``"work loop"``, evidence text), or
        None when no protocol field names a known protocol.
    """
    for key, value in (header or {}).items():
        name = str(key).rsplit(".", 1)[-1].strip().lower()
        if name not in _METADATA_FIELDS or not isinstance(value, str):
            continue
        text = value.lower()
        for word, protocol in _METADATA_WORDS:
            if word in text:
                return protocol, f"file metadata: {key} = '{value}'"
    return None


__all__ = ["ProtocolEvent", "metadata_protocol", "protocol_events", "STIMULUS_KINDS", "MOTION_KINDS"]
