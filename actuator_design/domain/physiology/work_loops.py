"""Work-loop results: net work and power per length cycle (Josephson 1985), workloopR-compatible.

Dict layout (``schema_version`` 1)::

    {"schema_version": 1, "kind": "work_loops", "power": "work-rate", "trials": [
        {"source": ..., "trial": 1, "cycle_definition": "lo", "cycle_frequency_hz": 28.0,
         "cycle_frequency_source": "protocol", "signal_frequency_hz": 27.9, "total_cycles": 6,
         "phase_percent": -24.9, "cycles": [{"cycle": 2, "work_j": 0.00226, "net_power_w": ...,
         "power_work_rate_w": ..., "power_workloopr_w": ..., "stim_phase_percent": 3.1, ...}]}]}

References
----------
Josephson RK (1985). Mechanical power output from striated muscle during cyclic contraction. J Exp Biol
114, 493–512. Baliga VB, Senthivasan S (2019). workloopR, J Open Source Softw 4(43), 1856.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from actuator_design.domain.physiology.reporting import SCHEMA_VERSION, SelfReporting, new_axes, plain

POWER_CHOICES = ("work-rate", "workloopr")
POWER_TEXT = {"work-rate": "net work × cycle frequency",
              "workloopr": "workloopR's mean of force × filtered velocity"}


@dataclass(frozen=True)
class CycleWork:
    """One length cycle.

    Attributes
    ----------
    cycle : int
        Cycle number, from 1, in the numbering of the whole recording.
    start_sample, samples : int
        0-based index of the cycle's first sample within the trial, and its number of samples.
    start_time_s : float
        Time of the first sample [s] (recording clock).
    work_j : float
        Net work ``W = −∮F dL`` [J] (trapezoidal; positive when the actuator does work on the rig).
    power_work_rate_w : float
        ``W · f`` [W].
    power_workloopr_w : float
        workloopR's net power: mean of ``F · v_f`` over the cycle [W], ``v_f`` the shortening velocity
        filtered by R's zero-state ``filtfilt`` (Butterworth, order 2, W = 0.05).
    net_power_w : float
        The one of the two chosen by the analysis' ``power`` setting.
    stim_phase_percent : float or None
        Onset of the stimulus train that starts in the cycle [% of the cycle]; None when none starts in it.
    """

    cycle: int
    start_sample: int
    samples: int
    start_time_s: float
    work_j: float
    power_work_rate_w: float
    power_workloopr_w: float
    net_power_w: float
    stim_phase_percent: float | None

    def to_dict(self) -> dict:
        return {"cycle": self.cycle, "start_sample": self.start_sample, "samples": self.samples,
                "start_time_s": self.start_time_s, "work_j": self.work_j, "net_power_w": self.net_power_w,
                "power_work_rate_w": self.power_work_rate_w, "power_workloopr_w": self.power_workloopr_w,
                "stim_phase_percent": self.stim_phase_percent}


@dataclass(frozen=True)
class CycleTrace:
    """Samples of one cycle for the figures: time [s], length [m], force [N], workloopR power [W]."""

    cycle: int
    time: np.ndarray
    length: np.ndarray
    force: np.ndarray
    power: np.ndarray


@dataclass(frozen=True)
class TrialWorkLoops:
    """The cycles of one work-loop trial and how they were found.

    Attributes
    ----------
    cycle_frequency_source : {"protocol", "given"}
        The DMC protocol's ``Sine Wave`` step, or the caller's ``frequency_hz``.
    signal_frequency_hz : float
        Frequency at which the length signal oscillates (spectral peak), checked against the cycle frequency.
    phase_percent : float or None
        workloopR's stimulation phase attribute: (first stim maximum − first length maximum) in cycles,
        plus a quarter cycle (L0-based), wrapped to −50..50 %.
    protocol : dict
        Amplitude [m], stimulus pulses and frequency [Hz] from the protocol, where present.
    """

    source: str
    trial: object
    cycle_definition: str
    cycle_frequency_hz: float
    cycle_frequency_source: str
    signal_frequency_hz: float
    rate_hz: float
    total_cycles: int
    phase_percent: float | None
    protocol: dict
    cycles: tuple
    traces: tuple = field(default=(), repr=False, compare=False)

    @property
    def mean_work_j(self) -> float:
        return float(np.mean([c.work_j for c in self.cycles]))

    @property
    def mean_power_w(self) -> float:
        return float(np.mean([c.net_power_w for c in self.cycles]))

    def to_dict(self) -> dict:
        return {"source": self.source, "trial": plain(self.trial), "cycle_definition": self.cycle_definition,
                "cycle_frequency_hz": self.cycle_frequency_hz,
                "cycle_frequency_source": self.cycle_frequency_source,
                "signal_frequency_hz": self.signal_frequency_hz, "rate_hz": self.rate_hz,
                "total_cycles": self.total_cycles, "phase_percent": self.phase_percent,
                "protocol": dict(self.protocol), "mean_work_j": self.mean_work_j,
                "mean_power_w": self.mean_power_w, "cycles": [c.to_dict() for c in self.cycles]}


@dataclass(frozen=True)
class WorkLoopResult(SelfReporting):
    """Work loops of every trial analysed; ``power`` says which net power ``net_power_w`` holds."""

    power: str
    trials: tuple

    def __repr__(self) -> str:
        parts = ", ".join(f"{len(t.cycles)} cycles, mean {t.mean_work_j * 1e3:.3g} mJ" for t in self.trials)
        return f"<WorkLoopResult {len(self.trials)} trial(s): {parts}; power {self.power}>"

    def to_dict(self) -> dict:
        return {"schema_version": SCHEMA_VERSION, "kind": "work_loops", "power": self.power,
                "power_definition": POWER_TEXT[self.power], "trials": [t.to_dict() for t in self.trials]}

    def to_frame(self):
        """One row per trial and cycle (the columns of :meth:`CycleWork.to_dict` plus source and trial)."""
        import pandas as pd

        rows = [{"source": t.source, "trial": plain(t.trial), "cycle_definition": t.cycle_definition,
                 "cycle_frequency_hz": t.cycle_frequency_hz, **c.to_dict()} for t in self.trials for c in t.cycles]
        return pd.DataFrame(rows)

    def report(self) -> str:
        """Text: per trial, how cycles were found, then work and both powers per cycle."""
        lines = [f"Work loops. Net power: {POWER_TEXT[self.power]} ({self.power})."]
        for t in self.trials:
            lines.append(f"{t.source}, trial {plain(t.trial)}: {t.cycle_definition} cycles at "
                         f"{t.cycle_frequency_hz:g} Hz ({t.cycle_frequency_source}; the length signal oscillates "
                         f"at {t.signal_frequency_hz:.3g} Hz), {t.total_cycles} complete cycles")
            for c in t.cycles:
                phase = "no stimulus" if c.stim_phase_percent is None else f"stim at {c.stim_phase_percent:.1f} %"
                lines.append(f"  cycle {c.cycle}: W = {c.work_j * 1e3:.6f} mJ, W·f = {c.power_work_rate_w * 1e3:.4f} "
                             f"mW, workloopR power {c.power_workloopr_w * 1e3:.4f} mW, {phase}")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Force [mN] against length [mm], one loop per cycle, arrows for the direction of travel."""
        ax = new_axes(ax)
        for t in self.trials:
            for trace in t.traces:
                x, y = trace.length * 1e3, trace.force * 1e3
                line, = ax.plot(x, y, lw=1, label=f"trial {plain(t.trial)} cycle {trace.cycle}")
                for k in np.linspace(0, x.size - 2, 5, dtype=int)[1:]:
                    ax.annotate("", xy=(x[k + 1], y[k + 1]), xytext=(x[k], y[k]),
                                arrowprops={"arrowstyle": "->", "color": line.get_color()})
        ax.set_xlabel("length [mm]")
        ax.set_ylabel("force [mN]")
        ax.legend(fontsize=7)
        return ax

    def plot_power(self, ax=None):
        """workloopR's instantaneous power [mW] against time [s], one line per cycle."""
        ax = new_axes(ax)
        for t in self.trials:
            for trace in t.traces:
                ax.plot(trace.time, trace.power * 1e3, lw=1, label=f"trial {plain(t.trial)} cycle {trace.cycle}")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("instantaneous power [mW]")
        ax.legend(fontsize=7)
        return ax
