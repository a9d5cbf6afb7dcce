"""Steady-state points extracted from bench recordings: what the force-length and force-velocity fits use.

A :class:`BenchPoint` is one (length, force, velocity) triple taken from one trial of one rig file, with
the link back to where it came from (file, trial, protocol, time window) and the diagnostics of the
window it was taken over, so a report can show how each point was obtained. Internally SI (m, N, m/s,
activation in the SI unit of its kind); ``to_dict()`` carries the unit in the key (``length_mm``,
``force_n``, ``velocity_mm_s``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

PROTOCOLS = ("isometric", "isotonic", "isovelocity")
ROLES = ("active", "passive")


def _num(value):
    """JSON-safe float (None for None/NaN/inf)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _plain(value):
    """Diagnostics value as JSON-ready plain Python."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    try:
        return _num(value)
    except (TypeError, ValueError):
        return str(value)


@dataclass(frozen=True)
class BenchPoint:
    """One extracted steady-state point.

    Attributes
    ----------
    protocol : str
        ``"isometric"``, ``"isotonic"`` (quick release) or ``"isovelocity"`` (ramp).
    role : str
        ``"active"`` or ``"passive"`` (an unactivated isometric hold, used for passive subtraction).
    source : str
        File name the trial was read from.
    trial : int or str
        Trial id (the table's ``trial`` value, or ``"stim 2"``/``"protocol 1"``/``"window"``).
    window_s : tuple of float
        Start and end [s] of the window the point was taken over.
    length_m : float
        Length [m]: the plateau mean (isometric), the mean over the window (isotonic), the chosen length
        (isovelocity).
    force_n : float
        Force [N]: active force (passive subtracted when available) for isometric points; the
        constant force for isotonic points; the force at the chosen length for ramps.
    velocity_m_s : float
        Shortening velocity [m/s], positive shortening; 0 for isometric points.
    activation : float or None
        Mean activation over the window, in ``activation_unit`` (e.g. Pa); None without that column.
    activation_unit : str or None
    total_force_n : float or None
        Isometric points: the measured force before passive subtraction [N].
    passive_force_n : float or None
        The passive force subtracted [N]; None when none was subtracted.
    detection : str
        How the trial and window were found (``"trial column"``, ``"stim channel"``, ``"protocol array"``,
        ``"explicit window"``) and the window (``"detected"`` or ``"explicit"``).
    diagnostics : dict
        Window length, sample count, noise, drift and other checks of the window (JSON-ready).
    evidence : str
        What the trial's protocol was decided from: the protocol given, the recording's protocol
        metadata (``"protocol array: Stimulus-Tetanus at 0.1 s (...)"``) or its signals.
    warnings : tuple of str
        Why the point is weaker than it looks (an explicit window over an unsteady signal, a
        velocity that drifts over its window).
    """

    protocol: str
    role: str
    source: str
    trial: object
    window_s: tuple
    length_m: float
    force_n: float
    velocity_m_s: float
    activation: float | None = None
    activation_unit: str | None = None
    total_force_n: float | None = None
    passive_force_n: float | None = None
    detection: str = ""
    diagnostics: dict = field(default_factory=dict)
    evidence: str = ""
    warnings: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready dict; dimensional keys carry their unit (mm, N, mm/s)."""
        trial = self.trial if isinstance(self.trial, (int, str)) else str(self.trial)
        return {"protocol": self.protocol, "role": self.role, "source": self.source, "trial": trial,
                "window_s": [_num(self.window_s[0]), _num(self.window_s[1])],
                "length_mm": _num(self.length_m * 1e3), "force_n": _num(self.force_n),
                "velocity_mm_s": _num(self.velocity_m_s * 1e3), "activation": _num(self.activation),
                "activation_unit": self.activation_unit, "total_force_n": _num(self.total_force_n),
                "passive_force_n": _num(self.passive_force_n), "detection": self.detection,
                "evidence": self.evidence, "warnings": list(self.warnings), "diagnostics": _plain(self.diagnostics)}

    @classmethod
    def from_dict(cls, data: dict) -> "BenchPoint":
        """Rebuild a point from :meth:`to_dict` output (as stored in a fit JSON)."""
        def si(key, scale):
            value = data.get(key)
            return None if value is None else float(value) / scale

        window = data.get("window_s") or (None, None)
        return cls(protocol=data["protocol"], role=data["role"], source=data["source"], trial=data["trial"],
                   window_s=tuple(float("nan") if t is None else float(t) for t in window),
                   length_m=si("length_mm", 1e3), force_n=si("force_n", 1.0),
                   velocity_m_s=si("velocity_mm_s", 1e3), activation=si("activation", 1.0),
                   activation_unit=data.get("activation_unit"), total_force_n=si("total_force_n", 1.0),
                   passive_force_n=si("passive_force_n", 1.0), detection=data.get("detection", ""),
                   evidence=data.get("evidence", ""), warnings=tuple(data.get("warnings") or ()),
                   diagnostics=dict(data.get("diagnostics") or {}))


@dataclass(frozen=True)
class SkippedTrial:
    """A trial recognized but giving no steady-state point (a work loop, a re-stretch ramp alone).

    Attributes
    ----------
    source : str
    trial : int or str
    protocol : str
        What the trial was recognized as (``"work loop"``).
    evidence : str
        What that rests on.
    reason : str
        One line: why there is no point and what to do instead.
    """

    source: str
    trial: object
    protocol: str
    evidence: str
    reason: str

    def to_dict(self) -> dict:
        trial = self.trial if isinstance(self.trial, (int, str)) else str(self.trial)
        return {"source": self.source, "trial": trial, "protocol": self.protocol, "evidence": self.evidence,
                "reason": self.reason}


@dataclass(frozen=True)
class Extraction:
    """The points of one or more recordings and the trials that gave none.

    Attributes
    ----------
    points : tuple of BenchPoint
    skipped : tuple of SkippedTrial
    """

    points: tuple = ()
    skipped: tuple = ()

    def __repr__(self) -> str:
        return f"Extraction({len(self.points)} points, {len(self.skipped)} trials skipped)"

    def to_dict(self) -> dict:
        """JSON-ready (what ``extract --json`` prints): ``schema_version``, ``points`` and ``skipped``."""
        return {"schema_version": 1, "points": [p.to_dict() for p in self.points],
                "skipped": [s.to_dict() for s in self.skipped]}

    def report(self) -> str:
        """Plain text: one line per point (trial, protocol, force, velocity, evidence) and per skipped trial."""
        lines = [repr(self)]
        for p in self.points:
            lines.append(f"  trial {p.trial}: {p.protocol} {p.role}, {p.force_n:.4g} N at {p.length_m * 1e3:.4g} mm, "
                         f"{p.velocity_m_s * 1e3:.4g} mm/s; {p.evidence or p.detection}")
            lines.extend(f"    warning: {w}" for w in p.warnings)
        lines.extend(f"  trial {s.trial}: skipped, {s.reason}" for s in self.skipped)
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        from html import escape

        return "<pre>" + escape(self.report()) + "</pre>"

    def to_frame(self):
        """The points as a tidy DataFrame (one row per point, SI units in the column names)."""
        import pandas as pd

        return pd.DataFrame([{"source": p.source, "trial": p.trial, "protocol": p.protocol, "role": p.role,
                              "length_m": p.length_m, "force_n": p.force_n, "velocity_m_s": p.velocity_m_s,
                              "total_force_n": p.total_force_n, "passive_force_n": p.passive_force_n,
                              "activation": p.activation, "evidence": p.evidence} for p in self.points])

    def plot(self, ax=None):
        """Force [N] against length [mm] of the isometric points and against velocity [mm/s] of the others.

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        iso = [p for p in self.points if p.protocol == "isometric"]
        moving = [p for p in self.points if p.protocol != "isometric"]
        if moving:
            ax.plot([p.velocity_m_s * 1e3 for p in moving], [p.force_n for p in moving], "o", label="releases, ramps")
            ax.set_xlabel("shortening velocity [mm/s]")
        else:
            ax.plot([p.length_m * 1e3 for p in iso], [p.force_n for p in iso], "o", label="isometric")
            ax.set_xlabel("length [mm]")
        ax.set_ylabel("force [N]")
        ax.legend()
        return ax
