"""Admissible envelopes: the published preset ``klute2002`` and envelopes derived from literature rows.

An :class:`Envelope` holds parameter bounds (eq 3a–3e of Klute et al. 2002, or min/max over selected
rows), the operating range, the eccentric asymptote and the literature rows from which its curve
bands are built. The comparator scores candidates against both the bounds and the bands.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from types import MappingProxyType
from typing import Iterable, Mapping, Sequence

from actuator_design.domain.presentation import Reporting
from actuator_design.domain.band import CurveBand, force_length_band, force_velocity_band
from actuator_design.domain.literature import (
    FORCE_LENGTH_PARAMETERS,
    FORCE_VELOCITY_PARAMETERS,
    PARAMETERS,
    LiteratureDatabase,
    LiteratureRow,
    load_literature,
)
from actuator_design.errors import ValidationError
from actuator_design.resources import data_file

PRESETS = ("klute2002", "all-rows")


def printed_decimals(text: str) -> int:
    """Number of decimals a bound was printed with (``"28.2"`` -> 1, ``"3000"`` -> 0)."""
    text = text.strip()
    return len(text.split(".", 1)[1]) if "." in text else 0


#: The operating range of lengths eq (3) is stated for [L/Lo] (Klute et al. 2002).
OPERATING_LENGTH_RANGE = (0.7, 1.2)


@dataclass(frozen=True, repr=False)
class Envelope(Reporting):
    """An admissible envelope for artificial-muscle behaviour.

    Attributes
    ----------
    name : str
        ``"klute2002"`` for the published preset, ``"derived"`` or ``"all-rows"`` otherwise.
    title : str
        Human-readable description.
    bounds : Mapping[str, tuple[float, float]]
        ``{param: (min, max)}`` for the parameters it bounds (``k1, k2, k3, a_rel, b_rel``);
        a parameter absent here is not bounded (e.g. a force-length-only selection).
    printed_bounds : Mapping[str, tuple[str, str]]
        The same bounds as printed (published) or as the table values read (derived), for the
        printed-precision rule of the comparator.
    equations : Mapping[str, str]
        Equation number per parameter (``"3a"``) for the published preset.
    length_range : tuple[float, float]
        Operating range [L/Lo] (0.7, 1.2).
    velocity_abs_max : float
        Operating range |V/VLo| <= this (1.0).
    eccentric_asymptote : float
        Eccentric asymptote [F/FLo] (1.3).
    eccentric_range : tuple[float, float]
        Literature range of eccentric asymptotes [F/FLo] (1.2, 1.8).
    rows : tuple of LiteratureRow
        Rows the curve bands are built from.
    erratum : str or None
        Note on corrections applied to the printed source.
    sources : tuple of str
        Citation keys behind the envelope.
    notes : tuple of str
        Further notes (differences between printed bounds and table values).
    """

    name: str
    title: str
    bounds: Mapping[str, tuple[float, float]]
    printed_bounds: Mapping[str, tuple[str, str]]
    length_range: tuple[float, float] = OPERATING_LENGTH_RANGE
    velocity_abs_max: float = 1.0
    eccentric_asymptote: float = 1.3
    eccentric_range: tuple[float, float] = (1.2, 1.8)
    rows: tuple[LiteratureRow, ...] = ()
    equations: Mapping[str, str] = field(default_factory=dict)
    printed_equations: Mapping[str, str] = field(default_factory=dict)
    erratum: str | None = None
    sources: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def bound_decimals(self, param: str) -> tuple[int, int]:
        """Decimals of the printed (min, max) bound of ``param``."""
        lo, hi = self.printed_bounds[param]
        return printed_decimals(lo), printed_decimals(hi)

    @property
    def force_length_rows(self) -> tuple[LiteratureRow, ...]:
        """Table 1 rows of the band."""
        return tuple(r for r in self.rows if r.table == 1)

    @property
    def force_velocity_rows(self) -> tuple[LiteratureRow, ...]:
        """Table 2 rows of the band."""
        return tuple(r for r in self.rows if r.table == 2)

    @cached_property
    def force_length_band(self) -> CurveBand | None:
        """Band of the Table 1 rows over :attr:`length_range` (None without Table 1 rows)."""
        rows = self.force_length_rows
        return force_length_band(rows, self.length_range) if rows else None

    @cached_property
    def force_velocity_band(self) -> CurveBand | None:
        """Band of the Table 2 rows over ``0 <= v <= velocity_abs_max`` (None without rows)."""
        rows = self.force_velocity_rows
        return force_velocity_band(rows, self.velocity_abs_max) if rows else None

    def citation_keys(self) -> tuple[str, ...]:
        """Every citation key the envelope rests on: its sources, then its rows."""
        keys = list(self.sources)
        for row in self.rows:
            if row.citation_key not in keys:
                keys.append(row.citation_key)
        return tuple(keys)

    def __repr__(self) -> str:
        bounds = ", ".join(f"{p} [{lo:g}, {hi:g}]" for p, (lo, hi) in self.bounds.items())
        return f"<Envelope {self.name}: {bounds or 'no bounds'}; {len(self.rows)} literature rows>"

    def presentation(self) -> tuple:
        """Bounds, operating range, band at Lo and erratum (:mod:`.envelope_presentation`)."""
        from actuator_design.domain.envelope_presentation import envelope_items

        return envelope_items(self)

    def to_frame(self):
        """One row per bounded parameter (:func:`.envelope_presentation.envelope_frame`)."""
        from actuator_design.domain.envelope_presentation import envelope_frame

        return envelope_frame(self)

    def plot(self, ax=None, *, part: str = "force_length"):
        """The literature band of ``part`` (``force_length`` or ``force_velocity``).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from actuator_design.domain import plotting

        if part == "force_length":
            return plotting.force_length_axes(ax, band=self.force_length_band)
        return plotting.force_velocity_axes(ax, band=self.force_velocity_band)

    def to_dict(self, *, band_samples: int | None = 11) -> dict:
        """JSON-ready dict with ``bounds`` as ``[min, max]`` pairs and the band summaries."""
        fl_band, fv_band = self.force_length_band, self.force_velocity_band
        return {
            "name": self.name,
            "title": self.title,
            "bounds": {p: [float(lo), float(hi)] for p, (lo, hi) in self.bounds.items()},
            "printed_bounds": {p: list(v) for p, v in self.printed_bounds.items()},
            "equations": dict(self.equations),
            "printed_equations": dict(self.printed_equations),
            "length_range": list(self.length_range),
            "velocity_abs_max": self.velocity_abs_max,
            "eccentric": {"asymptote": self.eccentric_asymptote,
                          "literature_range": list(self.eccentric_range)},
            "erratum": self.erratum,
            "sources": list(self.sources),
            "rows": [r.id for r in self.rows],
            "notes": list(self.notes),
            "force_length_band": fl_band.to_dict(samples=band_samples) if fl_band else None,
            "force_velocity_band": fv_band.to_dict(samples=band_samples) if fv_band else None,
        }


@lru_cache(maxsize=1)
def _preset_spec() -> dict:
    return tomllib.loads(data_file("literature", "klute2002_envelope.toml").read_text("utf-8"))


def published_envelope(db: LiteratureDatabase | None = None) -> Envelope:
    """The published envelope of Klute et al. (2002), eq (3a)–(3e), with the erratum applied.

    Parameters
    ----------
    db : LiteratureDatabase, optional
        Database holding the band rows; the shipped one by default.

    Returns
    -------
    Envelope
        Bounds k1 [−13.5, −4.5], k2 [9.0, 28.2], k3 [−14.0, −3.5], a_rel and b_rel [0.12, 0.41];
        0.7 <= L/Lo <= 1.2, |V/VLo| <= 1; eccentric asymptote 1.3 (literature 1.2–1.8).
    """
    db = db or load_literature()
    spec = _preset_spec()
    printed = {p: (lo, hi) for p, (lo, hi) in spec["bounds"].items()}
    ecc = spec["eccentric"]
    return Envelope(
        name=spec["name"],
        title=spec["title"],
        bounds=MappingProxyType({p: (float(lo), float(hi)) for p, (lo, hi) in printed.items()}),
        printed_bounds=MappingProxyType(printed),
        length_range=tuple(float(x) for x in spec["operating_range"]["length"]),
        velocity_abs_max=float(spec["operating_range"]["velocity_abs_max"]),
        eccentric_asymptote=float(ecc["asymptote"]),
        eccentric_range=tuple(float(x) for x in ecc["literature_range"]),
        rows=tuple(db.get(i) for i in spec["band"]["rows"]),
        equations=MappingProxyType(dict(spec["equations"])),
        printed_equations=MappingProxyType(dict(spec["printed"])),
        erratum=spec["erratum"]["note"],
        sources=(spec["citation_key"], *ecc["asymptote_citations"], *ecc["literature_range_citations"]),
        notes=tuple(d["note"] for d in spec["differences"]),
    )


def derive_envelope(rows: Sequence[LiteratureRow], *, name: str = "derived",
                    base: Envelope | None = None) -> Envelope:
    """Derive bounds and bands from a selection of literature rows.

    The bound of each parameter is the min/max over the selected rows that carry it (Table 1 rows
    for k1–k3, Table 2 rows for a_rel and b_rel); the printed bound is the row value as printed.
    Operating range and eccentric asymptote are taken from ``base`` (the published preset).

    Parameters
    ----------
    rows : sequence of LiteratureRow
        At least one row.
    name : str
        Name of the derived envelope.
    base : Envelope, optional
        Source of the operating range and eccentric settings; :func:`published_envelope` by default.

    Returns
    -------
    Envelope
    """
    rows = tuple(rows)
    if not rows:
        raise ValidationError("no literature rows selected; pick rows by id, species or preparation "
                              "(see 'actuator-design literature list')")
    base = base or published_envelope()
    bounds: dict[str, tuple[float, float]] = {}
    printed: dict[str, tuple[str, str]] = {}
    for param in PARAMETERS:
        carriers = [r for r in rows if param in r.parameters]
        if not carriers:
            continue
        lo_row = min(carriers, key=lambda r: r.parameters[param])
        hi_row = max(carriers, key=lambda r: r.parameters[param])
        bounds[param] = (lo_row.parameters[param], hi_row.parameters[param])
        printed[param] = (lo_row.printed.get(param, repr(lo_row.parameters[param])),
                          hi_row.printed.get(param, repr(hi_row.parameters[param])))
    ids = ", ".join(r.id for r in rows)
    return Envelope(
        name=name,
        title=f"Derived from literature rows {ids}",
        bounds=MappingProxyType(bounds),
        printed_bounds=MappingProxyType(printed),
        length_range=base.length_range,
        velocity_abs_max=base.velocity_abs_max,
        eccentric_asymptote=base.eccentric_asymptote,
        eccentric_range=base.eccentric_range,
        rows=rows,
        sources=("klute2002",),
    )


@dataclass(frozen=True)
class BoundDifference:
    """How one parameter's bound differs between two envelopes.

    Attributes
    ----------
    parameter : str
        ``k1`` … ``b_rel``.
    reference, other : tuple of float or None
        (min, max) in the reference (preset) and the other (derived) envelope.
    delta : tuple of float or None
        ``other - reference`` for min and max.
    outside : tuple of str
        Selected rows whose value lies outside the reference bounds, as ``"id=value"``.
    explanation : str or None
        Why they differ, where the literature explains it.
    """

    parameter: str
    reference: tuple[float, float] | None
    other: tuple[float, float] | None
    delta: tuple[float, float] | None
    outside: tuple[str, ...]
    explanation: str | None

    @property
    def differs(self) -> bool:
        """True when the two bounds are not identical."""
        return self.reference != self.other

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"parameter": self.parameter,
                "reference": list(self.reference) if self.reference else None,
                "derived": list(self.other) if self.other else None,
                "delta": [round(d, 10) for d in self.delta] if self.delta else None,
                "differs": self.differs, "rows_outside_reference": list(self.outside),
                "explanation": self.explanation}


def compare_bounds(reference: Envelope, other: Envelope) -> tuple[BoundDifference, ...]:
    """Compare the bounds of ``other`` (derived) with ``reference`` (usually the preset).

    Returns
    -------
    tuple of BoundDifference
        One entry per parameter bounded by either envelope, in ``k1 … b_rel`` order.
    """
    notes = {d["parameter"]: d["note"] for d in _preset_spec()["differences"]} \
        if reference.name == "klute2002" else {}
    out = []
    for param in PARAMETERS:
        ref = reference.bounds.get(param)
        oth = other.bounds.get(param)
        if ref is None and oth is None:
            continue
        delta = (oth[0] - ref[0], oth[1] - ref[1]) if ref and oth else None
        outside = ()
        if ref is not None:
            outside = tuple(f"{r.id}={r.printed.get(param, r.parameters[param])}" for r in other.rows
                            if param in r.parameters and not ref[0] <= r.parameters[param] <= ref[1])
        explanation = notes.get(param) if (ref != oth) else None
        out.append(BoundDifference(param, ref, oth, delta, outside, explanation))
    return tuple(out)


def get_envelope(name: str = "klute2002", db: LiteratureDatabase | None = None) -> Envelope:
    """Return a named envelope.

    Parameters
    ----------
    name : str
        ``"klute2002"`` (published, eq 3a–3e with the erratum) or ``"all-rows"`` (derived from every
        row of Tables 1 and 2, plus user rows in ``db``).
    db : LiteratureDatabase, optional
        Database to use; the shipped one by default.

    Returns
    -------
    Envelope

    Raises
    ------
    ValidationError
        For an unknown name.
    """
    db = db or load_literature()
    if name == "klute2002":
        return published_envelope(db)
    if name == "all-rows":
        return derive_envelope(db.rows, name="all-rows", base=published_envelope(db))
    raise ValidationError(f"unknown envelope {name!r}; use one of: {', '.join(PRESETS)}")


def envelope_from_selection(db: LiteratureDatabase, *, ids: Iterable[str] | None = None,
                            species: Iterable[str] | None = None,
                            preparation: Iterable[str] | None = None) -> Envelope:
    """Derive an envelope from rows chosen by id, species and/or preparation (see ``select``)."""
    rows = db.select(ids, species=species, preparation=preparation)
    return derive_envelope(rows, base=published_envelope(db))


__all__ = [
    "Envelope", "BoundDifference", "published_envelope", "derive_envelope", "compare_bounds",
    "get_envelope", "envelope_from_selection", "printed_decimals", "PRESETS",
    "FORCE_LENGTH_PARAMETERS", "FORCE_VELOCITY_PARAMETERS",
]
