"""Activation-dynamics fits and their comparison with skeletal muscle's cited time constants.

The muscle references are ``data/literature/activation_dynamics.csv`` (one row per source, time constants
as published, BibTeX key into ``references.bib``). Each criterion compares a step-response figure of the
fitted actuator model (10–90 % rise time, 90–10 % fall time) with the same figure of the reference's
first-order muscle (``τ ln 9``), and gives both bandwidths, ``0.35 / t_rise`` (for a first-order lag
exactly ``1 / (2π τ)``). A criterion passes when the actuator is at least as fast as the muscle.

Dict layout (``schema_version`` 1)::

    {"schema_version": 1, "kind": "activation_dynamics", "fits": [
        {"source": ..., "trial": 1, "model": "two-stage", "drive": "stim train",
         "parameters_s": {"tau1_s": 0.008, "tau2_s": 0.03}, "stderr_s": {...}, "delay_s": 0.002,
         "baseline_n": ..., "gain_n": ..., "rms_n": ..., "r_squared": ..., "samples": ...,
         "rise_time_s": ..., "fall_time_s": ..., "criteria": [{"criterion": ..., "reference": ...,
         "citation": ..., "reference_s": ..., "measured_s": ..., "ratio": ..., "passed": ...,
         "actuator_bandwidth_hz": ..., "muscle_bandwidth_hz": ...}]}]}
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from actuator_design.domain.physiology.reporting import SCHEMA_VERSION, SelfReporting, new_axes, plain

LN9 = math.log(9.0)


@dataclass(frozen=True)
class MuscleActivationReference:
    """One cited pair of skeletal-muscle activation and deactivation time constants [s]."""

    id: str
    label: str
    citation_key: str
    activation_time_constant_s: float
    deactivation_time_constant_s: float
    what: str

    @property
    def citation(self) -> str:
        """``"Thelen's Hill-type muscle, Thelen (2003)"``: the label and the BibTeX entry's authors and year."""
        from actuator_design.resources import data_file
        from pybtex.database import parse_string

        entry = parse_string(data_file("literature", "references.bib").read_text("utf-8"),
                             "bibtex").entries[self.citation_key]
        authors = entry.persons["author"]
        names = authors[0].last_names[0] + (" et al." if len(authors) > 2 else
                                            f" & {authors[1].last_names[0]}" if len(authors) == 2 else "")
        return f"{self.label}, {names} ({entry.fields['year']})"


def load_activation_references() -> tuple[MuscleActivationReference, ...]:
    """The shipped skeletal-muscle activation time constants (``activation_dynamics.csv``)."""
    from actuator_design.resources import data_file

    text = data_file("literature", "activation_dynamics.csv").read_text("utf-8")
    return tuple(MuscleActivationReference(id=row["id"], label=row["label"], citation_key=row["citation_key"],
                                           activation_time_constant_s=float(row["activation_time_constant_s"]),
                                           deactivation_time_constant_s=float(row["deactivation_time_constant_s"]),
                                           what=row["what"]) for row in csv.DictReader(io.StringIO(text)))


@dataclass(frozen=True)
class ActivationCriterion:
    """The actuator's rise or fall time against one cited muscle's, with both bandwidths."""

    criterion: str
    reference: str
    citation: str
    reference_tau_s: float
    reference_s: float
    measured_s: float

    @property
    def ratio(self) -> float:
        """Actuator time / muscle time: 2 means twice as slow as muscle."""
        return self.measured_s / self.reference_s

    @property
    def passed(self) -> bool:
        return self.measured_s <= self.reference_s

    def text(self) -> str:
        """One line with the cited value, e.g. ``rise 10-90 %: 95.2 ms against Thelen (2003) 33.0 ms ...``."""
        verdict = "as fast as muscle or faster" if self.passed else f"{self.ratio:.3g}x slower than muscle"
        bandwidth = (f"{0.35 / self.measured_s:.3g} Hz" if self.measured_s > 0
                     else "beyond what the sampling resolves (the time is below one sample)")
        return (f"{self.criterion}: {self.measured_s * 1e3:.1f} ms against {self.citation} "
                f"{self.reference_s * 1e3:.1f} ms (tau {self.reference_tau_s * 1e3:g} ms); {verdict}; bandwidth "
                f"{bandwidth} against {0.35 / self.reference_s:.3g} Hz (0.35 / t)")

    def to_dict(self) -> dict:
        return {"criterion": self.criterion, "reference": self.reference, "citation": self.citation,
                "reference_tau_s": self.reference_tau_s, "reference_s": self.reference_s,
                "measured_s": self.measured_s, "ratio": self.ratio, "passed": self.passed,
                "actuator_bandwidth_hz": 0.35 / self.measured_s if self.measured_s > 0 else None,
                "muscle_bandwidth_hz": 0.35 / self.reference_s}


def muscle_criteria(rise_s: float, fall_s: float, references=None) -> tuple[ActivationCriterion, ...]:
    """Rise and fall criteria against every reference (first-order muscle: ``t = τ ln 9``)."""
    out = []
    for ref in references if references is not None else load_activation_references():
        for name, measured, tau in (("rise 10-90 %", rise_s, ref.activation_time_constant_s),
                                    ("fall 90-10 %", fall_s, ref.deactivation_time_constant_s)):
            out.append(ActivationCriterion(criterion=name, reference=ref.id, citation=ref.citation,
                                           reference_tau_s=tau, reference_s=tau * LN9, measured_s=measured))
    return tuple(out)


@dataclass(frozen=True)
class ActivationFit:
    """Fitted activation dynamics of one trial: ``F = baseline + gain · q(t − delay)``.

    Attributes
    ----------
    model : {"two-stage", "first-order"}
        ``two-stage``: ``tau1_s`` ≤ ``tau2_s`` (the pair is identified, not which stage is which);
        ``first-order``: ``tau_act_s`` and ``tau_deact_s``.
    drive : str
        What the input u was made from: ``stim pulse``, ``stim train`` or ``activation``.
    rise_time_s, fall_time_s : float
        10–90 % rise and 90–10 % fall of the fitted model's response to a long step [s].
    """

    source: str
    trial: object
    model: str
    drive: str
    parameters_s: dict
    stderr_s: dict
    delay_s: float
    baseline_n: float
    gain_n: float
    rms_n: float
    r_squared: float
    samples: int
    rise_time_s: float
    fall_time_s: float
    criteria: tuple
    trace: tuple = field(default=(), repr=False, compare=False)

    def to_dict(self) -> dict:
        return {"source": self.source, "trial": plain(self.trial), "model": self.model, "drive": self.drive,
                "parameters_s": dict(self.parameters_s), "stderr_s": dict(self.stderr_s), "delay_s": self.delay_s,
                "baseline_n": self.baseline_n, "gain_n": self.gain_n, "rms_n": self.rms_n,
                "r_squared": self.r_squared, "samples": self.samples, "rise_time_s": self.rise_time_s,
                "fall_time_s": self.fall_time_s, "criteria": [c.to_dict() for c in self.criteria]}


@dataclass(frozen=True)
class ActivationResult(SelfReporting):
    """Activation-dynamics fits of every trial."""

    fits: tuple

    def __repr__(self) -> str:
        parts = ", ".join(f"{f.model} " + " ".join(f"{k[:-2]}={v * 1e3:.3g} ms" for k, v in f.parameters_s.items())
                          for f in self.fits)
        return f"<ActivationResult {len(self.fits)} fit(s): {parts}>"

    def to_dict(self) -> dict:
        return {"schema_version": SCHEMA_VERSION, "kind": "activation_dynamics",
                "fits": [f.to_dict() for f in self.fits]}

    def to_frame(self):
        """One row per fit and criterion: the fitted constants [s] and the criterion's numbers."""
        import pandas as pd

        rows = [{"source": f.source, "trial": plain(f.trial), "model": f.model, **f.parameters_s,
                 "delay_s": f.delay_s, "rise_time_s": f.rise_time_s, "fall_time_s": f.fall_time_s,
                 **c.to_dict()} for f in self.fits for c in f.criteria]
        return pd.DataFrame(rows)

    def report(self) -> str:
        """Text: the fitted constants with standard errors, fit quality, and every cited criterion."""
        lines = ["Activation dynamics."]
        for f in self.fits:
            consts = ", ".join(f"{k[:-2]} = {v * 1e3:.3g} ± {f.stderr_s.get(k, float('nan')) * 1e3:.2g} ms"
                               for k, v in f.parameters_s.items())
            lines.append(f"{f.source}, trial {plain(f.trial)}: {f.model} from the {f.drive}: {consts}, delay "
                         f"{f.delay_s * 1e3:.2f} ms; RMS {f.rms_n * 1e3:.3g} mN, R² {f.r_squared:.4f}")
            lines += ["  " + c.text() for c in f.criteria]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Measured and fitted force [mN] against time [s]."""
        ax = new_axes(ax)
        for f in self.fits:
            time, force, fitted = f.trace
            ax.plot(time, np.asarray(force) * 1e3, lw=0.8, alpha=0.6, label=f"trial {plain(f.trial)} measured")
            ax.plot(time, np.asarray(fitted) * 1e3, lw=1.5, label=f"trial {plain(f.trial)} {f.model} fit")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [mN]")
        ax.legend(fontsize=7)
        return ax
