"""The cited literature database: Tables 1 and 2 of Klute, Czerniecki & Hannaford (2002).

One :class:`LiteratureRow` per printed row. Numbers are kept both as floats and as the text printed
in the paper (``printed``), so that the printed precision is never lost. Missing values (the dashes
of the tables) are ``None``, never 0. Users extend the database with their own rows in the same
schema (:func:`load_user_literature`, the CLI's ``--literature FILE``).
"""

from __future__ import annotations

import csv
import io
import math
import os
import tomllib
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import Iterable, Mapping

from actuator_design.errors import InputFileError, ValidationError
from actuator_design.inputs import read_input_bytes
from actuator_design.resources import data_file

FORCE_LENGTH_PARAMETERS = ("k1", "k2", "k3")
FORCE_VELOCITY_PARAMETERS = ("a_rel", "b_rel")
PARAMETERS = FORCE_LENGTH_PARAMETERS + FORCE_VELOCITY_PARAMETERS

_TABLE_COLUMNS = {
    1: {
        "required": ("id", "label", "citation_key") + FORCE_LENGTH_PARAMETERS,
        "numeric": FORCE_LENGTH_PARAMETERS + ("lo_mm", "f_lo_n", "l_min", "l_max", "temperature_c"),
        "optional": ("footnote", "lo_mm", "f_lo_n", "fit_statistic", "l_min", "l_max", "source_detail",
                     "species", "muscle", "preparation", "temperature_c"),
    },
    2: {
        "required": ("id", "label", "citation_key") + FORCE_VELOCITY_PARAMETERS,
        "numeric": FORCE_VELOCITY_PARAMETERS + ("f_lo_n", "v_lo_mm_s", "temperature_c"),
        "optional": ("footnote", "f_lo_n", "v_lo_mm_s", "source_detail", "species", "muscle",
                     "preparation", "temperature_c"),
    },
}
PREPARATIONS = ("in vitro", "in vivo", "model")
_MISSING = ("", "—", "-", "–", "nan", "NaN", "NA")


@dataclass(frozen=True)
class LiteratureRow:
    """One printed row of Table 1 (force-length) or Table 2 (force-velocity), or a user row.

    Attributes
    ----------
    id : str
        Unique key, e.g. ``"t1-rat1"``.
    table : int
        1 for force-length rows (k1, k2, k3), 2 for force-velocity rows (a_rel, b_rel).
    label : str
        The row label as printed ("Rat", "Skeletal Muscle Model").
    footnote : int or None
        The printed footnote number.
    parameters : Mapping[str, float]
        ``k1, k2, k3`` (Table 1) or ``a_rel, b_rel`` (Table 2) [dimensionless].
    printed : Mapping[str, str]
        Every numeric field as printed (``"-4.50"``); absent when the value is missing.
    lo_mm : float or None
        Resting length Lo [mm] (Table 1).
    f_lo_n : float or None
        Maximal isometric force FLo [N].
    v_lo_mm_s : float or None
        Maximal shortening velocity VLo [mm/s] (Table 2).
    fit_statistic : str or None
        Goodness of fit as printed (``"p ≤ 0.001"``, ``"r² = 0.96"``).
    length_range : tuple of float or None
        Valid range ``(l_min, l_max)`` in L/Lo from the footnote; None where none is given.
    citation_key : str
        Key into ``references.bib``.
    source_detail, species, muscle, preparation : str or None
        Figure/equation of the cited work; species; muscle; ``in vitro``, ``in vivo`` or ``model``.
    temperature_c : float or None
        Temperature [°C].
    footnote_text : str or None
        The printed footnote.
    origin : str
        ``"klute2002"`` for the shipped rows, else the user file the row came from.
    """

    id: str
    table: int
    label: str
    footnote: int | None
    parameters: Mapping[str, float]
    printed: Mapping[str, str]
    citation_key: str
    lo_mm: float | None = None
    f_lo_n: float | None = None
    v_lo_mm_s: float | None = None
    fit_statistic: str | None = None
    length_range: tuple[float, float] | None = None
    source_detail: str | None = None
    species: str | None = None
    muscle: str | None = None
    preparation: str | None = None
    temperature_c: float | None = None
    footnote_text: str | None = None
    origin: str = "klute2002"

    @property
    def printed_label(self) -> str:
        """Label with its footnote number, as it reads in the table ("Rat1")."""
        return f"{self.label}{self.footnote}" if self.footnote is not None else self.label

    def to_dict(self) -> dict:
        """JSON-ready dict of the row (parameters flattened to top-level keys)."""
        out = {"id": self.id, "table": self.table, "label": self.label, "footnote": self.footnote}
        out.update(dict(self.parameters))
        if self.table == 1:
            out.update(lo_mm=self.lo_mm, f_lo_n=self.f_lo_n, fit_statistic=self.fit_statistic,
                       length_range=list(self.length_range) if self.length_range else None)
        else:
            out.update(f_lo_n=self.f_lo_n, v_lo_mm_s=self.v_lo_mm_s)
        out.update(printed=dict(self.printed), citation_key=self.citation_key,
                   source_detail=self.source_detail, species=self.species, muscle=self.muscle,
                   preparation=self.preparation, temperature_c=self.temperature_c,
                   footnote_text=self.footnote_text, origin=self.origin)
        return out


@dataclass(frozen=True)
class LiteratureDatabase:
    """The rows of Tables 1 and 2 (plus any user rows), their footnotes and references.

    Attributes
    ----------
    rows : tuple of LiteratureRow
        In table order: Table 1, then Table 2, then user rows.
    captions : Mapping[int, str]
        Printed table captions.
    """

    rows: tuple[LiteratureRow, ...]
    captions: Mapping[int, str] = field(default_factory=dict)

    def __post_init__(self):
        counts = Counter(r.id for r in self.rows)  # O(n): a user file may hold thousands of rows
        dup = sorted(i for i, n in counts.items() if n > 1)
        if dup:
            raise ValidationError(f"duplicate literature row id {dup[0]!r}; give every row a unique id")

    def get(self, row_id: str) -> LiteratureRow:
        """Return the row with ``row_id``; :class:`ValidationError` naming the known ids if absent."""
        for row in self.rows:
            if row.id == row_id:
                return row
        known = ", ".join(r.id for r in self.rows)
        raise ValidationError(f"unknown literature row {row_id!r}; known rows: {known}")

    def table(self, number: int) -> tuple[LiteratureRow, ...]:
        """Rows of table 1 (force-length) or 2 (force-velocity)."""
        return tuple(r for r in self.rows if r.table == number)

    def select(self, ids: Iterable[str] | None = None, *, species: Iterable[str] | None = None,
               preparation: Iterable[str] | None = None, table: int | None = None) -> tuple[LiteratureRow, ...]:
        """Select rows by id, species, preparation and/or table; the filters combine with AND.

        Parameters
        ----------
        ids : iterable of str, optional
            Row ids; unknown ids raise :class:`ValidationError`.
        species, preparation : iterable of str, optional
            Case-insensitive values of those columns (``"cat"``, ``"in vivo"``).
        table : int, optional
            1 or 2.

        Returns
        -------
        tuple of LiteratureRow
            The selected rows in database order.
        """
        chosen = self.rows
        if ids is not None:
            wanted = [i.strip() for i in ids if i.strip()]
            for i in wanted:
                self.get(i)
            chosen = tuple(r for r in chosen if r.id in wanted)
        if species is not None:
            wanted_species = {s.strip().lower() for s in species}
            chosen = tuple(r for r in chosen if (r.species or "").lower() in wanted_species)
        if preparation is not None:
            wanted_prep = {p.strip().lower().replace("-", " ") for p in preparation}
            unknown = wanted_prep - set(PREPARATIONS)
            if unknown:
                raise ValidationError(f"unknown preparation {sorted(unknown)[0]!r}; use one of "
                                      + ", ".join(PREPARATIONS))
            chosen = tuple(r for r in chosen if (r.preparation or "") in wanted_prep)
        if table is not None:
            chosen = tuple(r for r in chosen if r.table == table)
        return chosen

    def extended(self, extra: Iterable[LiteratureRow]) -> "LiteratureDatabase":
        """A new database with ``extra`` rows appended (ids must stay unique)."""
        extra = tuple(extra)
        known = {r.id for r in self.rows}
        for row in extra:
            if row.id in known:
                raise ValidationError(f"row {row.id!r} duplicates an existing literature id; rename it",
                                      source=row.origin)
        return LiteratureDatabase(self.rows + extra, self.captions)

    def to_dict(self) -> dict:
        """JSON-ready dict: captions and rows."""
        return {"captions": {str(k): v for k, v in self.captions.items()},
                "rows": [r.to_dict() for r in self.rows]}


def _parse_number(text: str, *, source: str, where: str, column: str) -> float | None:
    text = text.strip()
    if text in _MISSING:
        return None
    try:
        value = float(text.replace("−", "-").replace("–", "-"))
    except ValueError:
        raise ValidationError(f"column {column!r} holds {text!r}, not a number; write a plain decimal "
                              "number or leave the cell empty for a missing value",
                              source=source, where=where) from None
    if not math.isfinite(value):
        raise ValidationError(f"column {column!r} holds {text!r}; leave the cell empty for a missing "
                              "value", source=source, where=where)
    return value


def _rows_from_csv(text: str, *, source: str, origin: str, footnotes: Mapping[int, Mapping[int, str]],
                   table: int | None = None) -> list[LiteratureRow]:
    reader = csv.DictReader(io.StringIO(text))
    header = [h.strip() for h in (reader.fieldnames or [])]
    if not header:
        raise InputFileError("no header line; the first line must name the columns, e.g. "
                             "id,label,citation_key,k1,k2,k3", source=source)
    reader.fieldnames = header
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise ValidationError(f"duplicate column {dup[0]!r}; name each column once", source=source,
                              where="header")
    if table is None:
        has_fl = any(p in header for p in FORCE_LENGTH_PARAMETERS)
        has_fv = any(p in header for p in FORCE_VELOCITY_PARAMETERS)
        if has_fl == has_fv:
            raise ValidationError("cannot tell the table: give k1,k2,k3 columns (force-length, Table 1) "
                                  "or a_rel,b_rel columns (force-velocity, Table 2), not both or neither",
                                  source=source, where="header")
        table = 1 if has_fl else 2
    spec = _TABLE_COLUMNS[table]
    missing = [c for c in spec["required"] if c not in header]
    if missing:
        raise ValidationError(f"missing column {missing[0]!r}; table {table} rows need "
                              + ",".join(spec["required"]), source=source, where="header")
    unknown = [c for c in header if c not in spec["required"] + spec["optional"]]
    if unknown:
        raise ValidationError(f"unknown column {unknown[0]!r}; allowed columns: "
                              + ",".join(spec["required"] + spec["optional"]), source=source,
                              where="header")
    rows: list[LiteratureRow] = []
    seen: set[str] = set()
    for line_no, raw in enumerate(reader, start=2):
        if None in raw:
            raise ValidationError("more cells than header columns; quote cells that contain commas",
                                  source=source, where=f"line {line_no}")
        rec = {k: (v or "").strip() for k, v in raw.items()}
        row_id = rec["id"]
        where = f"line {line_no}" + (f" (row {row_id!r})" if row_id else "")
        if not row_id:
            raise ValidationError("empty id; give every row a unique id", source=source, where=where)
        if row_id in seen:
            raise ValidationError(f"duplicate id {row_id!r}; give every row a unique id", source=source,
                                  where=where)
        seen.add(row_id)
        for col in ("label", "citation_key"):
            if not rec.get(col):
                raise ValidationError(f"empty {col!r}; it is required", source=source, where=where)
        values = {c: _parse_number(rec.get(c, ""), source=source, where=where, column=c)
                  for c in spec["numeric"]}
        params = {}
        for p in spec["required"][3:]:
            if values[p] is None:
                raise ValidationError(f"parameter {p!r} is missing; every row needs "
                                      + ", ".join(spec["required"][3:]), source=source, where=where)
            params[p] = values[p]
        printed = {c: rec[c] for c in spec["numeric"] if values[c] is not None}
        footnote = None
        if rec.get("footnote"):
            try:
                footnote = int(rec["footnote"])
            except ValueError:
                raise ValidationError(f"footnote {rec['footnote']!r} is not a whole number",
                                      source=source, where=where) from None
        preparation = rec.get("preparation") or None
        if preparation is not None and preparation.replace("-", " ") not in PREPARATIONS:
            raise ValidationError(f"preparation {preparation!r} is not one of " + ", ".join(PREPARATIONS),
                                  source=source, where=where)
        length_range = None
        if table == 1 and (values["l_min"] is not None or values["l_max"] is not None):
            if values["l_min"] is None or values["l_max"] is None or not 0 < values["l_min"] < values["l_max"]:
                raise ValidationError("l_min and l_max must both be given with 0 < l_min < l_max "
                                      f"(got {rec.get('l_min')!r}, {rec.get('l_max')!r})",
                                      source=source, where=where)
            length_range = (values["l_min"], values["l_max"])
        rows.append(LiteratureRow(
            id=row_id, table=table, label=rec["label"], footnote=footnote,
            parameters=MappingProxyType(params), printed=MappingProxyType(printed),
            citation_key=rec["citation_key"], lo_mm=values.get("lo_mm"), f_lo_n=values.get("f_lo_n"),
            v_lo_mm_s=values.get("v_lo_mm_s"), fit_statistic=(rec.get("fit_statistic") or None)
            if rec.get("fit_statistic") not in _MISSING else None,
            length_range=length_range, source_detail=rec.get("source_detail") or None,
            species=rec.get("species") or None, muscle=rec.get("muscle") or None,
            preparation=preparation.replace("-", " ") if preparation else None,
            temperature_c=values.get("temperature_c"),
            footnote_text=footnotes.get(table, {}).get(footnote) if origin == "klute2002" else None,
            origin=origin))
    if not rows:
        raise InputFileError("header but no rows; add at least one row below the header", source=source)
    return rows


@lru_cache(maxsize=1)
def load_literature() -> LiteratureDatabase:
    """Load the shipped database (Klute et al. 2002, Tables 1 and 2, with footnotes).

    Returns
    -------
    LiteratureDatabase
        13 rows: 5 of Table 1 and 8 of Table 2.
    """
    notes_raw = tomllib.loads(data_file("literature", "klute2002_footnotes.toml").read_text("utf-8"))
    footnotes = {t: {int(k): v for k, v in notes_raw[f"table{t}"].items() if k != "caption"} for t in (1, 2)}
    captions = {t: notes_raw[f"table{t}"]["caption"] for t in (1, 2)}
    rows: list[LiteratureRow] = []
    for t in (1, 2):
        name = f"klute2002_table{t}.csv"
        text = data_file("literature", name).read_text("utf-8")
        rows += _rows_from_csv(text, source=name, origin="klute2002", footnotes=footnotes, table=t)
    return LiteratureDatabase(tuple(rows), MappingProxyType(captions))


def load_user_literature(path: os.PathLike | str) -> list[LiteratureRow]:
    """Read user literature rows from a CSV file in the shipped schema.

    Parameters
    ----------
    path : path-like
        CSV with the columns of Table 1 (``k1,k2,k3``) or Table 2 (``a_rel,b_rel``); see
        ``data/README.md``.

    Returns
    -------
    list of LiteratureRow
        The rows, ``origin`` set to the file path.

    Raises
    ------
    InputFileError, ValidationError
        Unreadable file, missing or unknown column, non-numeric value, duplicate id. The message
        names the file, the line and row id, and the problem.
    """
    source = str(path)
    raw = read_input_bytes(path, "literature")
    if not raw.strip():
        raise InputFileError("file is empty; give a CSV with a header and rows", source=source)
    if b"\x00" in raw:
        raise InputFileError("binary content; a literature file is CSV text", source=source)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("cp1252", errors="replace")
    try:
        return _rows_from_csv(text, source=source, origin=source, footnotes={})
    except csv.Error as exc:
        raise InputFileError(f"malformed CSV ({exc}); check quoting", source=source) from None


def literature_with(paths: Iterable[os.PathLike | str] = ()) -> LiteratureDatabase:
    """The shipped database extended by the rows of each user file in ``paths``."""
    db = load_literature()
    for path in paths:
        db = db.extended(load_user_literature(path))
    return db
