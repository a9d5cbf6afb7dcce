"""The options of one pipeline run, grouped by stage, shared by every face.

The CLI commands, the report and the Python API build the same option objects (the CLI from one
shared set of typer options, :mod:`actuator_design.cli.options`), so for the same inputs and options
they run the same stages and give the same answer. Every quantity is SI here (m, N, m/s); mm and mm/s
appear only at the CLI and file edges.

Stages and their options:

- load: :class:`RigOptions` (reader, channel mapping, rig profile, worksheet);
- extract: :class:`ExtractOptions` (protocol, explicit windows, passive subtraction);
- fit: :class:`FitOptions` (laws, Lo, FLo, VLo, bounds, the isometric velocity threshold, the
  force-length fit range);
- score: :class:`EnvelopeOptions` (which envelope) and
  :class:`~actuator_design.work.compare.settings.CompareSettings` (how strictly);
- assess: :class:`PipelineOptions`, all of the above plus names for the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

from actuator_design.errors import UsageError
from actuator_design.work.compare.settings import CompareSettings

LAWS = ("force-length", "force-velocity", "both")
PROTOCOLS = ("auto", "isometric", "isotonic", "isovelocity")
#: Rows with |velocity| up to this count as isometric [m/s] (0.1 mm/s).
DEFAULT_ISOMETRIC_VELOCITY = 1e-4


def _positive_or_none(name: str, value) -> float | None:
    """``value`` as a finite positive float, or None; a UsageError naming ``name`` otherwise."""
    if value is None:
        return None
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"{name} must be a finite positive number, not {value:g}")
    return value


@dataclass(frozen=True)
class RigOptions:
    """How rig files are read (:func:`actuator_design.work.rigs.read_bench`).

    Attributes
    ----------
    reader : str or None
        Reader name instead of detection (``aurora_ddf``, ``csv_generic``, ``bluehill_csv``, ``xlsx``,
        ``tdms``, ``parquet`` or an alias).
    mapping : tuple of str or None
        ``COLUMN=CHANNEL`` items (a unit may follow in brackets: ``force=Load[kN]``).
    profile : path-like, RigProfile or None
        A rig profile (TOML path or object).
    """

    reader: str | None = None
    mapping: tuple | None = None
    profile: object = None

    def __post_init__(self):
        if self.mapping is not None:
            object.__setattr__(self, "mapping", tuple(self.mapping))


@dataclass(frozen=True)
class ExtractOptions:
    """How steady-state points are extracted from recordings (:mod:`actuator_design.work.extract`).

    Attributes
    ----------
    protocol : str
        ``"auto"`` (classify each trial) or one of ``isometric``, ``isotonic``, ``isovelocity``.
    window : tuple or None
        Explicit windows, each ``"T0:T1"`` text [s], instead of detected trials.
    at_length_m : float or None
        Length [m] at which isovelocity ramps are evaluated (None: each ramp's mid-length).
    strict : bool
        Refuse a point that carries a warning (an explicit window over an unsteady force).
    subtract_passive : bool
        Subtract the passive force measured without activation at each point's length (0 kPa holds, a
        pre-stimulus baseline) from holds and releases; False keeps total force.
    """

    protocol: str = "auto"
    window: tuple | None = None
    at_length_m: float | None = None
    strict: bool = False
    subtract_passive: bool = True

    def settings(self):
        """The extraction thresholds (:class:`~actuator_design.work.extract.points.ExtractSettings`)."""
        from actuator_design.work.extract import ExtractSettings

        return ExtractSettings(at_length_m=self.at_length_m, strict=self.strict,
                               subtract_passive=self.subtract_passive)

    def __post_init__(self):
        if self.protocol not in PROTOCOLS:
            raise UsageError(f"protocol must be one of {', '.join(PROTOCOLS)}, not {self.protocol!r}")
        if self.window is not None:
            object.__setattr__(self, "window", tuple(self.window) or None)


@dataclass(frozen=True)
class FitOptions:
    """How the laws are fitted (:func:`actuator_design.work.fitting.table.fit_table`).

    Attributes
    ----------
    law : str
        ``"both"``, ``"force-length"`` or ``"force-velocity"``.
    lo_m : float or None
        Optimal length Lo [m]; None: the vertex of the fitted quadratic.
    f0_n : float or None
        FLo / F0 [N] at the maximal activation; None: fitted.
    v_lo_m_s : float or None
        A target VLo [m/s] for ``b_rel = b/VLo``; None: VLo is the fitted V0.
    bounds : str or None
        None (unconstrained: the data speak) or an envelope name whose eq (3) bounds constrain the fit.
    isometric_velocity_m_s : float
        Rows with ``|velocity|`` up to this are isometric [m/s].
    length_range : (float, float) or None
        Fit force-length only on lengths within this range [L/Lo] (e.g. ``(0.7, 1.2)``, the envelope's
        operating range); Lo is iterated when not given. None: every isometric row.
    """

    law: str = "both"
    lo_m: float | None = None
    f0_n: float | None = None
    v_lo_m_s: float | None = None
    bounds: str | None = None
    isometric_velocity_m_s: float = DEFAULT_ISOMETRIC_VELOCITY
    length_range: tuple | None = None

    def __post_init__(self):
        if self.length_range is not None:
            low, high = (float(v) for v in self.length_range)
            if not (math.isfinite(low) and math.isfinite(high) and 0 < low < high):
                raise UsageError("length_range must be (low, high) with 0 < low < high in L/Lo, not "
                                 f"{self.length_range}")
            object.__setattr__(self, "length_range", (low, high))
        if self.law not in LAWS:
            raise UsageError(f"law must be one of {', '.join(LAWS)}, not {self.law!r}")
        for name in ("lo_m", "f0_n", "v_lo_m_s"):
            object.__setattr__(self, name, _positive_or_none(name, getattr(self, name)))
        if self.bounds is not None and self.bounds.strip().lower() == "none":
            object.__setattr__(self, "bounds", None)
        value = float(self.isometric_velocity_m_s)
        if not (math.isfinite(value) and value >= 0):
            raise UsageError(f"isometric_velocity_m_s must be a finite number >= 0, not {value:g}")
        object.__setattr__(self, "isometric_velocity_m_s", value)


@dataclass(frozen=True)
class EnvelopeOptions:
    """Which envelope a candidate is scored against.

    One rule for every face: ``envelope`` and ``rows`` exclude each other; with neither, the published
    preset ``klute2002`` (eq 3, erratum applied) is used.

    Attributes
    ----------
    envelope : str or None
        ``klute2002`` or ``all-rows``.
    rows : tuple of str or None
        Literature row ids to derive the envelope from.
    literature : tuple of path-like
        Extra literature CSV files.
    """

    envelope: str | None = None
    rows: tuple | None = None
    literature: tuple = ()

    def __post_init__(self):
        rows = tuple(self.rows) if self.rows else None
        if self.envelope is not None and rows:
            raise UsageError("give either an envelope name or literature rows, not both")
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "literature", tuple(self.literature or ()))

    def resolve(self):
        """The :class:`~actuator_design.domain.envelope.Envelope` these options name."""
        from actuator_design.domain.envelope import envelope_from_selection, get_envelope
        from actuator_design.domain.literature import literature_with

        db = literature_with(self.literature)
        if self.rows:
            return envelope_from_selection(db, ids=self.rows)
        return get_envelope(self.envelope or "klute2002", db)


@dataclass(frozen=True)
class PipelineOptions:
    """All options of one run: one object per stage, plus how the result is named.

    Attributes
    ----------
    rig, extract, fit, envelope, compare
        The stage options (see the module docstring).
    name : str or None
        Candidate name; default from the first file.
    title : str or None
        Report title; default from the candidate name.
    display_names : Mapping[str, str]
        Path -> the name to show for it (e.g. ``data/bench/x.csv`` for a bundled file).
    """

    rig: RigOptions = field(default_factory=RigOptions)
    extract: ExtractOptions = field(default_factory=ExtractOptions)
    fit: FitOptions = field(default_factory=FitOptions)
    envelope: EnvelopeOptions = field(default_factory=EnvelopeOptions)
    compare: CompareSettings = field(default_factory=CompareSettings)
    name: str | None = None
    title: str | None = None
    display_names: Mapping[str, str] = field(default_factory=dict)

    def display(self, path) -> str:
        """The name to show for ``path``."""
        from pathlib import Path

        return self.display_names.get(str(path), Path(path).name)


__all__ = ["CompareSettings", "EnvelopeOptions", "ExtractOptions", "FitOptions", "PipelineOptions",
           "RigOptions", "LAWS", "PROTOCOLS", "DEFAULT_ISOMETRIC_VELOCITY"]
