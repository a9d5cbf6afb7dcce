"""The assessment of one candidate actuator: everything a design report shows, as frozen data.

An :class:`Assessment` is what :func:`actuator_design.work.pipeline.assess` returns and what both the
CLI and the report renderer consume: the candidate and its :class:`~actuator_design.domain.score.Score`
against an :class:`~actuator_design.domain.envelope.Envelope`, the fits it came from (when it came
from bench data), the measured points behind those fits, the peak mechanical power, the key findings
in plain words, the extraction diagnostics of each trial, and the provenance of every input file.
``to_dict()`` is JSON-ready (floats, lists, dicts, None for missing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from actuator_design.domain.candidate import Candidate
from actuator_design.domain.envelope import Envelope
from actuator_design.domain.presentation import Reporting
from actuator_design.domain.fit_result import FitReport
from actuator_design.domain.score import Score

#: Roles an input file can play in an assessment.
ROLES = ("candidate", "fit", "bench")


def _num(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class InputFile:
    """Provenance of one input file.

    Attributes
    ----------
    path : str
        The path as given on the command line.
    name : str
        File name.
    role : str
        ``"candidate"`` (parameters or sampled curves), ``"fit"`` (a fit JSON) or ``"bench"`` (a rig
        file or tidy table).
    sha256 : str
        Hex SHA-256 of the file's bytes.
    size : int
        Size [bytes].
    reader : str or None
        The reader that parsed it (``"bluehill_csv"``, ``"tdms"``, ``"candidate_toml"``, …).
    metadata : Mapping[str, Any]
        Rig metadata (header fields, sample rate, calibration, protocol), JSON-ready.
    units : Mapping[str, str]
        Tidy column -> the unit it came in (``{"length": "mm", "force": "N"}``).
    """

    path: str
    name: str
    role: str
    sha256: str
    size: int
    reader: str | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        if self.role not in ROLES:
            raise ValueError(f"role must be one of {ROLES}, not {self.role!r}")
        object.__setattr__(self, "metadata", dict(self.metadata))
        object.__setattr__(self, "units", dict(self.units))

    def to_dict(self) -> dict:
        return {"path": self.path, "name": self.name, "role": self.role, "sha256": self.sha256,
                "size": int(self.size), "reader": self.reader, "metadata": dict(self.metadata),
                "units": dict(self.units)}


@dataclass(frozen=True)
class MeasuredPoints:
    """Normalized measured points behind one fit, as drawn in the figures.

    Attributes
    ----------
    kind : str
        ``"force_length"`` (``x = L/Lo``) or ``"force_velocity"`` (``x = V/VLo``, shortening positive).
    x, f : tuple of float
        Abscissae and forces ``F/FLo`` [dimensionless].
    trial : tuple of int or None
        Trial id of each point (None when unknown).
    label : str
        Legend text ("bench points, 600 kPa").
    """

    kind: str
    x: tuple[float, ...]
    f: tuple[float, ...]
    trial: tuple[int | None, ...] = ()
    label: str = "bench points"

    def __post_init__(self):
        object.__setattr__(self, "x", tuple(float(v) for v in self.x))
        object.__setattr__(self, "f", tuple(float(v) for v in self.f))
        object.__setattr__(self, "trial", tuple(self.trial) or (None,) * len(self.x))
        if not (len(self.x) == len(self.f) == len(self.trial)):
            raise ValueError("x, f and trial must have the same length")

    def to_dict(self) -> dict:
        return {"kind": self.kind, "label": self.label, "n": len(self.x),
                "points": [{"x": _num(x), "f": _num(f), "trial": t}
                           for x, f, t in zip(self.x, self.f, self.trial)]}


@dataclass(frozen=True)
class PeakPower:
    """Peak concentric power of the candidate's force-velocity curve, ``P = F·V``.

    Attributes
    ----------
    v_rel : float
        Velocity of the peak [V/VLo].
    p_rel : float
        Peak power [FLo·VLo].
    velocity_mm_s : float or None
        The same velocity [mm/s] when VLo is known.
    power_w : float or None
        Peak power [W] when FLo and VLo are known.
    method : str
        ``"closed form"`` (parametric Hill law) or ``"samples"`` (maximum over the samples).
    """

    v_rel: float
    p_rel: float
    velocity_mm_s: float | None = None
    power_w: float | None = None
    method: str = "closed form"

    def to_dict(self) -> dict:
        return {"v_rel": _num(self.v_rel), "p_rel": _num(self.p_rel),
                "velocity_mm_s": _num(self.velocity_mm_s), "power_w": _num(self.power_w),
                "method": self.method}


@dataclass(frozen=True)
class TrialTrace:
    """A decimated time series of one trial, for the extraction small multiples.

    Attributes
    ----------
    source : str
        File name of the trial.
    trial : int or str
        Trial id, as in the extracted points.
    protocol : str
        ``isometric``, ``isotonic`` or ``isovelocity``.
    time_s : tuple of float
        Time [s].
    force_n, length_mm : tuple of float
        Force [N] and length [mm] at those times.
    window_s : tuple of float
        The window the point was taken over [s].
    point : int
        Index of the extracted point in :attr:`Assessment.extraction`.
    """

    source: str
    trial: object
    protocol: str
    time_s: tuple[float, ...]
    force_n: tuple[float, ...]
    length_mm: tuple[float, ...]
    window_s: tuple[float, float]
    point: int = 0

    def to_dict(self) -> dict:
        return {"point": self.point, "source": self.source, "trial": self.trial if isinstance(self.trial, (int, str)) else str(self.trial),
                "protocol": self.protocol, "n": len(self.time_s), "window_s": [_num(v) for v in self.window_s]}


@dataclass(frozen=True)
class Finding:
    """One of the key findings of the summary, in plain words.

    Attributes
    ----------
    status : str
        ``"fail"``, ``"not assessed"`` or ``"pass"``.
    criterion : str or None
        Name of the criterion it is about (None for a general statement).
    text : str
        One sentence: which criterion, by how much, where.
    """

    status: str
    criterion: str | None
    text: str

    def to_dict(self) -> dict:
        return {"status": self.status, "criterion": self.criterion, "text": self.text}


@dataclass(frozen=True, repr=False)
class Assessment(Reporting):
    """A candidate assessed against an envelope, with everything needed to report it.

    Attributes
    ----------
    title : str
        Report title.
    candidate : Candidate
    envelope : Envelope
    score : Score
    fit : FitReport or None
        The fits the candidate came from (bench data or a fit JSON); None for parameter files.
    points : tuple of MeasuredPoints
        Normalized measured points behind the fits (empty for a fit JSON or parameter file).
    peak_power : PeakPower or None
        None without a force-velocity part.
    findings : tuple of Finding
        The (at most three) most important findings, worst first.
    inputs : tuple of InputFile
        Provenance of every input file, in command-line order.
    extraction : tuple of BenchPoint
        The points extracted from raw time series, with their windows and diagnostics (see
        :class:`actuator_design.domain.points.BenchPoint`); empty when the inputs held no time series.
    traces : tuple of TrialTrace
        The trials those points were taken from, decimated for plotting.
    notes : tuple of str
        How the inputs were interpreted.
    tool_version : str
        Version of actuator_design that made the assessment.
    """

    title: str
    candidate: Candidate
    envelope: Envelope
    score: Score
    fit: FitReport | None = None
    points: tuple[MeasuredPoints, ...] = ()
    peak_power: PeakPower | None = None
    findings: tuple[Finding, ...] = ()
    inputs: tuple[InputFile, ...] = ()
    extraction: tuple = ()
    traces: tuple[TrialTrace, ...] = ()
    notes: tuple[str, ...] = ()
    tool_version: str = ""

    @property
    def verdict(self) -> str:
        """``pass``, ``fail`` or ``incomplete`` (see :class:`~actuator_design.domain.score.Score`)."""
        return self.score.verdict

    def points_of(self, kind: str) -> tuple[MeasuredPoints, ...]:
        """The measured points of one kind (``force_length`` or ``force_velocity``)."""
        return tuple(p for p in self.points if p.kind == kind)

    def citation_keys(self) -> tuple[str, ...]:
        """Citation keys of the literature the assessment rests on: the envelope's, then Hill (1938)."""
        keys = list(self.envelope.citation_keys())
        if self.candidate.force_velocity is not None and "hill1938" not in keys:
            keys.append("hill1938")
        return tuple(keys)

    def __repr__(self) -> str:
        return (f"<Assessment {self.candidate.name!r} against {self.envelope.name}: {self.verdict.upper()} "
                f"{self.score.score:.1f}/100, {len(self.inputs)} inputs>")

    def presentation(self) -> tuple:
        """Summary (what ``report`` prints), then the fit and the criteria (:mod:`.assessment_presentation`)."""
        from actuator_design.domain.assessment_presentation import assessment_items

        return assessment_items(self)

    def to_frame(self):
        """One row per criterion (as :meth:`Score.to_frame`), with the candidate's name."""
        frame = self.score.to_frame()
        frame.insert(0, "candidate", self.candidate.name)
        return frame

    def plot(self, ax=None, *, part: str = "force_length"):
        """The candidate's ``part`` curve, its measured points and the envelope's band.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from actuator_design.domain.assessment_presentation import plot_assessment

        return plot_assessment(self, ax, part)

    def to_dict(self) -> dict:
        """JSON-ready dict of the whole assessment."""
        return {"title": self.title, "verdict": self.verdict, "score": self.score.to_dict(),
                "candidate": self.candidate.to_dict(), "envelope": self.envelope.to_dict(),
                "fit": None if self.fit is None else self.fit.to_dict(),
                "points": [p.to_dict() for p in self.points],
                "peak_power": None if self.peak_power is None else self.peak_power.to_dict(),
                "findings": [f.to_dict() for f in self.findings],
                "inputs": [i.to_dict() for i in self.inputs],
                "extraction": [d.to_dict() for d in self.extraction],
                "traces": [t.to_dict() for t in self.traces],
                "notes": list(self.notes), "tool_version": self.tool_version}


__all__ = ["Assessment", "Finding", "InputFile", "MeasuredPoints", "PeakPower", "ROLES", "TrialTrace"]
