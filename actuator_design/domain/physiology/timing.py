"""Isometric twitch and tetanus timing results (workloopR-compatible definitions).

Dict layout (``schema_version`` 1)::

    {"schema_version": 1, "kind": "isometric_timing", "clock": ..., "trials": [
        {"source": ..., "trial": 1, "type": "twitch", "rate_hz": 10000.0,
         "points": [{"name": "stimulus", "percent": null, "sample": 1001, "time_s": 0.1001,
                     "time_workloopr_s": 0.1002, "force_n": 0.224067}, ...],
         "intervals_s": {"time_to_peak": ..., "rise_10_90": ..., "peak_to_relax_50": ...},
         "peak_force_n": ..., "active_force_n": ...}]}
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from actuator_design.domain.physiology.reporting import SCHEMA_VERSION, SelfReporting, new_axes, plain

CLOCK = ("time_s is the recording's own clock (an Aurora DMC file: sample index / rate, the first sample "
         "at 0 s); time_workloopr_s is workloopR's clock, which counts samples from 1: (index + 1) / rate")


def interval_label(name: str) -> str:
    """``"rise_10_90"`` -> ``"10-90 % rise"``, ``"peak_to_relax_50"`` -> ``"peak to 50 % relaxation"``."""
    parts = name.split("_")
    if parts[0] == "rise":
        return f"{parts[1]}-{parts[2]} % rise"
    if "relax" in parts:
        start = "peak" if parts[0] == "peak" else "stimulus end"
        return f"{start} to {parts[-1]} % relaxation"
    return name.replace("_", " ")


@dataclass(frozen=True)
class TimingPoint:
    """One marked sample: ``name`` is stimulus, peak, rising, relaxing or stimulus_end.

    Attributes
    ----------
    percent : float or None
        Set point [%] of a rising or relaxing point.
    sample : int
        0-based index of the sample within the trial.
    time_s, force_n : float
        Time [s] on the recording's clock and force [N] at that sample.
    time_workloopr_s : float
        The same time on workloopR's 1-based clock, ``(sample + 1) / rate``.
    """

    name: str
    percent: float | None
    sample: int
    time_s: float
    force_n: float
    time_workloopr_s: float

    @property
    def label(self) -> str:
        """``"rising 10 %"``, ``"peak"``."""
        return self.name if self.percent is None else f"{self.name} {self.percent:g} %"

    def to_dict(self) -> dict:
        return {"name": self.name, "percent": self.percent, "sample": int(self.sample), "time_s": self.time_s,
                "time_workloopr_s": self.time_workloopr_s, "force_n": self.force_n}


@dataclass(frozen=True)
class TrialTiming:
    """Timing of one isometric trial (a twitch or a tetanus).

    Attributes
    ----------
    type : {"twitch", "tetanus"}
        From the protocol action, else from the number of stimulus pulses.
    intervals_s : dict
        ``time_to_peak``, ``rise_A_B`` (first to last rising set point), ``peak_to_relax_P`` and, for a
        tetanus, ``stimulus_end_to_relax_P`` [s].
    peak_force_n, active_force_n : float
        Peak force (the peak tetanic force of a tetanus) and peak minus the force at the stimulus [N].
    """

    source: str
    trial: object
    type: str
    rate_hz: float
    points: tuple
    intervals_s: dict
    peak_force_n: float
    active_force_n: float
    trace: tuple = field(default=(), repr=False, compare=False)

    def point(self, name: str, percent: float | None = None) -> TimingPoint:
        """The point called ``name`` (at set point ``percent``)."""
        for p in self.points:
            if p.name == name and (percent is None or p.percent == percent):
                return p
        raise KeyError(f"no timing point {name!r} at {percent!r} %")

    def to_dict(self) -> dict:
        return {"source": self.source, "trial": plain(self.trial), "type": self.type, "rate_hz": self.rate_hz,
                "points": [p.to_dict() for p in self.points], "intervals_s": dict(self.intervals_s),
                "peak_force_n": self.peak_force_n, "active_force_n": self.active_force_n}


@dataclass(frozen=True)
class TimingResult(SelfReporting):
    """Isometric timing of every trial of one or more recordings."""

    trials: tuple

    def __repr__(self) -> str:
        kinds = ", ".join(f"{t.type} {t.intervals_s['time_to_peak'] * 1e3:.1f} ms to peak" for t in self.trials)
        return f"<TimingResult {len(self.trials)} trial(s): {kinds}>"

    def to_dict(self) -> dict:
        return {"schema_version": SCHEMA_VERSION, "kind": "isometric_timing", "clock": CLOCK,
                "trials": [t.to_dict() for t in self.trials]}

    def to_frame(self):
        """One row per trial and point: source, trial, type, point, percent, sample, times [s], force [N]."""
        import pandas as pd

        rows = [{"source": t.source, "trial": plain(t.trial), "type": t.type, "point": p.name,
                 "percent": p.percent, "sample": p.sample, "time_s": p.time_s,
                 "time_workloopr_s": p.time_workloopr_s, "force_n": p.force_n}
                for t in self.trials for p in t.points]
        return pd.DataFrame(rows)

    def report(self) -> str:
        """Text: per trial, each point's time (both clocks) and force, then the intervals."""
        lines = ["Isometric timing. Clock: " + CLOCK + "."]
        for t in self.trials:
            lines.append(f"{t.source}, trial {plain(t.trial)} ({t.type}, {t.rate_hz:g} Hz): peak force "
                         f"{t.peak_force_n * 1e3:.4g} mN, active {t.active_force_n * 1e3:.4g} mN")
            for p in t.points:
                lines.append(f"  {p.label:<18} {p.time_s:9.4f} s  (workloopR {p.time_workloopr_s:.4f} s)  "
                             f"{p.force_n * 1e3:10.4f} mN")
            lines += [f"  {interval_label(name):<32} {value * 1e3:8.2f} ms" for name, value in t.intervals_s.items()]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Force [mN] against time [s] of each trial with its timing points marked; returns the Axes."""
        ax = new_axes(ax)
        for t in self.trials:
            time, force = t.trace
            line, = ax.plot(time, np.asarray(force) * 1e3, lw=1, label=f"{t.source} trial {plain(t.trial)}")
            for p in t.points:
                ax.plot(p.time_s, p.force_n * 1e3, "o", ms=4, color=line.get_color())
                ax.annotate(p.label, (p.time_s, p.force_n * 1e3), fontsize=7, xytext=(4, 2),
                            textcoords="offset points")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [mN]")
        ax.legend(fontsize=7)
        return ax
