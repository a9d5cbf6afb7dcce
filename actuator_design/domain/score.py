"""Scores: the outcome of comparing a candidate with an envelope, criterion by criterion.

Verdict
-------
``"pass"`` only when every criterion that applies was assessed and passed; ``"fail"`` when any
criterion failed; ``"incomplete"`` when none failed but at least one was not assessed (a part the
candidate lacks, samples that cover too little of the operating range, an eccentric asymptote that
cannot be told from the data). "Not assessed" is never a pass.

Ranking score (0–100)
---------------------
Each criterion has a *quality* in [0, 1]: 1 when it passed, 0 when it was not assessed, and
``exp(margin / scale)`` when it failed (``margin < 0`` in the criterion's own normalized unit, the
``scale`` of its kind: 0.25 of the bound width for parameter and asymptote bounds, 0.1 FLo for band
and force criteria, 0.1 L/Lo for the peak location). The score is ``100 × mean(quality)`` over the
criteria that apply. A candidate that passes everything scores 100; every failure or gap lowers it,
a near miss less than a gross one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from actuator_design.domain.presentation import Reporting

PASS, FAIL, INCOMPLETE = "pass", "fail", "incomplete"
NOT_ASSESSED = "not assessed"


def _json_number(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (tuple, list)):
        return [_json_number(v) for v in value]
    return value


def _plain(value):
    """Convert numpy scalars (and containers of them) to plain Python."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return value.item()
    return value


@dataclass(frozen=True)
class Criterion:
    """One assessed (or not assessed) criterion.

    Attributes
    ----------
    name : str
        Dotted name, ``<part>.<group>.<what>``: ``force_length.parameter.k2``,
        ``force_velocity.band``, ``eccentric.asymptote``, ``force_length.sanity.peak``.
    passed : bool or None
        True/False, or None when not assessed.
    value : float or None
        What was measured (parameter value, largest excursion [FLo], …).
    bound : float or tuple of float or None
        What it was compared with (``(min, max)`` or a tolerance).
    margin : float or None
        Signed margin, >= 0 when the criterion passes; its unit is stated in ``unit``.
    where : str or None
        Where the value was found (``"L/Lo = 0.700"``) or the equation (``"eq 3b"``).
    message : str
        One human sentence: what was found, against which bound, and where.
    part : str
        ``force_length``, ``force_velocity`` or ``eccentric``.
    unit : str
        Unit of ``margin`` (``"bound width"``, ``"FLo"``, ``"L/Lo"``).
    quality : float
        Contribution to the ranking score (see the module docstring).
    details : Mapping[str, Any]
        Further JSON-ready facts (fraction inside, RMS excursion, coverage, edge rows, intervals).
    """

    name: str
    passed: bool | None
    value: float | None
    bound: Any
    margin: float | None
    where: str | None
    message: str
    part: str
    unit: str = ""
    quality: float = 0.0
    details: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        # numpy scalars in, plain Python out: the dict must be JSON-ready
        if self.passed is not None:
            object.__setattr__(self, "passed", bool(self.passed))
        for name in ("value", "margin"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, float(v))
        if isinstance(self.bound, (tuple, list)):
            object.__setattr__(self, "bound", tuple(float(b) for b in self.bound))
        elif self.bound is not None:
            object.__setattr__(self, "bound", float(self.bound))
        object.__setattr__(self, "quality", float(self.quality))
        object.__setattr__(self, "details", {k: _plain(v) for k, v in dict(self.details).items()})

    @property
    def status(self) -> str:
        """``"pass"``, ``"fail"`` or ``"not assessed"``."""
        return NOT_ASSESSED if self.passed is None else (PASS if self.passed else FAIL)

    def to_dict(self) -> dict:
        """JSON-ready dict: name, passed, value, bound, margin, where, message and the extras."""
        return {"name": self.name, "passed": self.passed, "status": self.status,
                "value": _json_number(self.value), "bound": _json_number(self.bound),
                "margin": _json_number(self.margin), "where": self.where, "message": self.message,
                "part": self.part, "unit": self.unit, "quality": round(self.quality, 6),
                "details": {k: _json_number(v) for k, v in self.details.items()}}


def quality(passed: bool | None, margin: float | None, scale: float) -> float:
    """Quality of a criterion for the ranking score: 1 pass, 0 not assessed, ``exp(margin/scale)`` fail."""
    if passed is None:
        return 0.0
    if passed:
        return 1.0
    if margin is None or not math.isfinite(margin):
        return 0.0
    return math.exp(min(margin, 0.0) / scale)


def part_status(criteria: tuple[Criterion, ...]) -> str:
    """``fail`` if any failed, ``not assessed`` if any was not assessed, else ``pass``."""
    if any(c.passed is False for c in criteria):
        return FAIL
    if not criteria or any(c.passed is None for c in criteria):
        return NOT_ASSESSED
    return PASS


@dataclass(frozen=True, repr=False)
class Score(Reporting):
    """A candidate compared with an envelope.

    Attributes
    ----------
    candidate : str
        Candidate name.
    envelope : str
        Envelope name (``klute2002``, ``derived``, …).
    criteria : tuple of Criterion
        Every criterion that applies, assessed or not.
    settings : Mapping[str, Any]
        The comparator settings used (precision rule, tolerances).
    notes : tuple of str
        Remarks (e.g. why parameter bounds do not apply to a sampled curve).
    sources : tuple of str
        Files of the candidate.
    """

    candidate: str
    envelope: str
    criteria: tuple[Criterion, ...]
    settings: Mapping[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    sources: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        """``pass``, ``fail`` or ``incomplete`` (see the module docstring)."""
        status = part_status(self.criteria)
        return {PASS: PASS, FAIL: FAIL, NOT_ASSESSED: INCOMPLETE}[status]

    @property
    def score(self) -> float:
        """Ranking score 0–100: ``100 × mean(quality)`` over the criteria, rounded to 0.1."""
        if not self.criteria:
            return 0.0
        return round(100.0 * sum(c.quality for c in self.criteria) / len(self.criteria), 1)

    @property
    def failures(self) -> tuple[Criterion, ...]:
        """The failed criteria."""
        return tuple(c for c in self.criteria if c.passed is False)

    @property
    def not_assessed(self) -> tuple[Criterion, ...]:
        """The criteria that could not be assessed."""
        return tuple(c for c in self.criteria if c.passed is None)

    def group(self, prefix: str) -> tuple[Criterion, ...]:
        """Criteria whose name starts with ``prefix`` (``"force_length.band"``)."""
        return tuple(c for c in self.criteria if c.name == prefix or c.name.startswith(prefix + "."))

    def group_status(self, prefix: str) -> str:
        """Status of a group of criteria (``pass``, ``fail``, ``not assessed``); see :func:`part_status`."""
        return part_status(self.group(prefix))

    @property
    def parts(self) -> dict[str, str]:
        """Status per part and group: parameters, band, sanity of each part, and eccentric."""
        out = {}
        for prefix in ("force_length.parameter", "force_length.band", "force_length.sanity",
                       "force_velocity.parameter", "force_velocity.band", "force_velocity.sanity",
                       "eccentric"):
            if self.group(prefix):
                out[prefix] = self.group_status(prefix)
        return out

    def __repr__(self) -> str:
        return (f"<Score {self.candidate!r} against {self.envelope}: {self.verdict.upper()} {self.score:.1f}/100, "
                f"{len(self.failures)} failed, {len(self.not_assessed)} not assessed of {len(self.criteria)}>")

    def presentation(self, rank: int | None = None) -> tuple:
        """The tables and lines ``actuator-design check`` prints (:mod:`.score_presentation`)."""
        from actuator_design.domain.score_presentation import score_items

        return score_items(self, rank)

    def to_frame(self):
        """One row per criterion: name, part, status, value, margin, unit, where, message."""
        import pandas as pd

        columns = ["name", "part", "status", "value", "margin", "unit", "where", "message"]
        return pd.DataFrame([{k: c.to_dict()[k] for k in columns} for c in self.criteria], columns=columns)

    def plot(self, ax=None):
        """Each criterion's quality (0 failed … 1 passed with room), coloured by status.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from actuator_design.domain.plotting import axes

        ax = axes(ax)
        colours = {PASS: "tab:green", FAIL: "tab:red", NOT_ASSESSED: "0.6"}
        names = [c.name for c in self.criteria]
        ax.barh(names, [c.quality for c in self.criteria], color=[colours[c.status] for c in self.criteria])
        for i, c in enumerate(self.criteria):  # a failure scores near 0: say so where its bar would be
            if c.passed is not True:
                ax.text(max(c.quality, 0.0) + 0.01, i, c.status, va="center", fontsize="small", color=colours[c.status])
        ax.set_xlim(0, 1)
        ax.invert_yaxis()
        ax.set_xlabel("quality (contribution to the score)")
        ax.set_title(f"{self.candidate}: {self.verdict.upper()} {self.score:.1f}/100")
        return ax

    def to_dict(self) -> dict:
        """JSON-ready dict with verdict, score, the criteria list and per-group status."""
        return {"candidate": self.candidate, "envelope": self.envelope, "verdict": self.verdict,
                "score": self.score, "parts": self.parts,
                "failures": [c.message for c in self.failures],
                "not_assessed": [c.message for c in self.not_assessed],
                "criteria": [c.to_dict() for c in self.criteria],
                "settings": dict(self.settings), "notes": list(self.notes),
                "sources": list(self.sources)}


__all__ = ["Criterion", "Score", "quality", "part_status", "PASS", "FAIL", "INCOMPLETE", "NOT_ASSESSED"]
