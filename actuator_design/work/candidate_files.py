"""Read candidate actuators from files: parameters (TOML/JSON), fit results (JSON), samples (CSV).

Parameter files (TOML or JSON)
------------------------------
Either part tables or flat keys::

    name = "PAM-3 with damper"          # optional; default: the file stem
    [force_length]
    k1 = -6.2
    k2 = 12.6
    k3 = -5.4
    [force_velocity]
    a_rel = 0.25
    b_rel = 0.25
    eccentric_asymptote = 1.5          # optional
    valid_range = [0.0, 0.6]           # optional, V/VLo

``valid_range = [min, max]`` (optional, in either part table) states the normalized lengths
(L/Lo) or velocities (V/VLo) the constants rest on, e.g. the range a bench test covered; the
comparator then judges the band and sanity criteria only over its intersection with the operating
range and reports the coverage, as for sampled curves. Without it the curve is judged over the whole
operating range.

A part table may instead point at a CSV of samples, relative to the file: ``samples = "fl.csv"``;
``lo_mm``, ``f0_n``, ``v0_mm_s`` at top level give the scales of dimensional samples. A part whose
constants are incomplete (``k1``, ``k2`` without ``k3``) and unknown keys are errors.

Fit results (JSON)
------------------
The document written by ``actuator-design fit`` (``"kind": "fit"`` or a ``schema_version``) is
recognized by its ``force_length`` / ``force_velocity`` objects; ``k1, k2, k3`` / ``a_rel, b_rel``
are read from them and the eccentric asymptote from ``force_velocity.eccentric.asymptote`` (or
``eccentric_asymptote``). The range the fit rests on becomes the part's valid range: force-length
``length_range`` ``[L_min/Lo, L_max/Lo]`` (or, in files written before it existed,
``length_range_mm`` / ``lo_mm``), force-velocity ``[0, V_max/VLo]`` from ``velocity_range`` (or
``velocity_range_mm_s`` over ``v_lo_mm_s``, else ``v0_mm_s``), ``v = 0`` being anchored by the
normalization ``f(0) = 1``. The other keys (``lo_mm``, ``rms``, ``status`` …) are kept as scales or
ignored.

Samples (CSV)
-------------
A header row, then one sample per row, comma-, semicolon- or tab-separated. Columns:

- normalized: ``l`` (or ``L/Lo``) and ``f`` (``F/FLo``) for force-length; ``v`` (``V/VLo``,
  shortening positive) and ``f`` for force-velocity;
- dimensional: ``L``, ``F``, ``V`` (or ``length``, ``force``, ``velocity``) with a unit, as
  ``L [mm]``, ``F (N)``, ``V [mm/s]`` or ``L_mm``, ``F_N``, ``V_mm_s``; they need the scales
  ``lo_mm``, ``f0_n``, ``v0_mm_s``, stated in comment lines (``# lo_mm = 215.9``), in a parameter
  file that points at the CSV, or on the command line.

Abscissae must be strictly increasing (no duplicates), values finite, at least two samples.
Several files can form one candidate: ``fl.csv+fv.csv`` (see :func:`load_candidate_spec`).
"""

from __future__ import annotations

import csv
import math
import os
import re
from pathlib import Path
from typing import Mapping

import numpy as np

from actuator_design.domain.candidate import (
    FORCE_LENGTH, FORCE_VELOCITY, Candidate, ForceLengthParameters, ForceVelocityParameters,
    SampledCurve,
)
from actuator_design.errors import InputFileError, ValidationError
from actuator_design.inputs import checked_input, load_json, load_toml, read_input_bytes

SCALE_KEYS = ("lo_mm", "f0_n", "v0_mm_s")
_SCALE_ALIASES = {"lo_mm": "lo_mm", "l0_mm": "lo_mm", "f0_n": "f0_n", "flo_n": "f0_n",
                  "v0_mm_s": "v0_mm_s", "vlo_mm_s": "v0_mm_s"}
_PART_KEYS = {FORCE_LENGTH: ("k1", "k2", "k3"), FORCE_VELOCITY: ("a_rel", "b_rel")}
_OPTIONAL = {FORCE_LENGTH: ("samples", "valid_range"),
             FORCE_VELOCITY: ("samples", "eccentric_asymptote", "valid_range")}
_TOP_KEYS = {"name", "description", "force_length", "force_velocity", "eccentric_asymptote",
             *SCALE_KEYS, "k1", "k2", "k3", "a_rel", "b_rel"}

# Column names: quantity -> (normalized names, dimensional stems, SI unit, scale key, SI per scale unit)
_NORMALIZED = {"l": "l", "l/lo": "l", "v": "v", "v/vlo": "v", "f": "f", "f/flo": "f"}
_DIMENSIONAL = {"l": "l", "length": "l", "v": "v", "velocity": "v", "f": "f", "force": "f"}
_SI = {"l": ("m", "lo_mm", 1e-3), "v": ("m/s", "v0_mm_s", 1e-3), "f": ("N", "f0_n", 1.0)}
_ACCEPTED = ("l, f (normalized force-length), v, f (normalized force-velocity), or dimensional "
             "L [mm], V [mm/s], F [N] (also L_mm, V_mm_s, F_N)")


def _number(value, key: str, source) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValidationError(f"{key} = {value!r} is not a number; write it as a decimal number",
                              source=source, where=key)
    number = float(value)
    if not math.isfinite(number):
        raise ValidationError(f"{key} = {value!r} is not finite; give a finite number", source=source,
                              where=key)
    return number


def _read_text(path: Path, kind: str = "candidate") -> str:
    """The text of a candidate (or samples) file, through the input gate (:mod:`actuator_design.inputs`)."""
    try:
        return read_input_bytes(path, kind).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputFileError("candidate file is not UTF-8 text (binary?); give a .toml, .json or .csv",
                             source=path) from None


# -- samples ------------------------------------------------------------------------------------

def _cells(line: str, delimiter: str, path, lineno: int) -> list[str]:
    """The cells of one samples line.

    Raises
    ------
    InputFileError
        The line cannot be split (a cell longer than the csv module's limit, a stray quote).
    """
    try:
        return next(csv.reader([line], delimiter=delimiter), [])
    except csv.Error as exc:
        raise InputFileError(f"line cannot be split into cells ({exc}); write one number per cell",
                             source=path, where=f"line {lineno}") from None


def _parse_column(header: str, source) -> tuple[str, str | None]:
    """``(quantity, unit or None)`` of a column name; None unit means normalized."""
    name = header.strip()
    low = name.lower()
    if low in _NORMALIZED and not (name in ("L", "V", "F")):
        return _NORMALIZED[low], None
    m = re.fullmatch(r"([A-Za-z]+)\s*[\[(](.+)[\])]", name) or re.fullmatch(r"([A-Za-z]+)_(.+)", name)
    if m and m.group(1).lower() in _DIMENSIONAL:
        stem = m.group(1)
        if stem in ("l", "v", "f"):
            raise InputFileError(f"column {name!r}: lower-case {stem!r} means normalized; write the "
                                 f"dimensional column as {stem.upper()} [unit]", source=source)
        unit = m.group(2).strip().replace("_", "/") if "_" in name and "[" not in name and "(" not in name \
            else m.group(2).strip()
        return _DIMENSIONAL[stem.lower()], unit
    if name in ("L", "V", "F"):
        raise InputFileError(f"column {name!r} has no unit; write {name} [unit] (e.g. L [mm]) or use "
                             f"the normalized {name.lower()}", source=source)
    raise InputFileError(f"unknown column {name!r}; use {_ACCEPTED}", source=source)


def _unit_factor(unit: str, quantity: str, column: str, source) -> float:
    from actuator_design.units import check_dimension, parse_unit, to_si

    si = _SI[quantity][0]
    parsed = parse_unit(unit, column=column, source=source)
    check_dimension(parsed, si, column=column, source=source)
    return float(to_si(np.array([1.0]), parsed, si)[0])


def _scales_from_comments(lines: list[str], source) -> dict[str, float]:
    out = {}
    for line in lines:
        m = re.fullmatch(r"#\s*([A-Za-z0-9_]+)\s*[=:]\s*(\S+)\s*", line.strip())
        if not m:
            continue
        key = _SCALE_ALIASES.get(m.group(1).lower())
        if key is None:
            continue
        try:
            out[key] = float(m.group(2))
        except ValueError:
            raise InputFileError(f"comment '{line.strip()}': {m.group(2)!r} is not a number", source=source) from None
    return out


def _merge_scales(stated: Mapping[str, float], defaults: Mapping[str, float] | None, source) -> dict:
    merged = dict(defaults or {})
    for key, value in stated.items():
        if key in merged and merged[key] != value:
            raise ValidationError(f"{key} is {value:g} in the file but {merged[key]:g} on the command line; "
                                  "give it once", source=source)
        merged[key] = value
    for key, value in merged.items():
        if not (math.isfinite(value) and value > 0):
            raise ValidationError(f"{key} = {value:g} must be a positive number", source=source)
    return merged


def load_samples(path, scales: Mapping[str, float] | None = None) -> SampledCurve:
    """Read a CSV of force-length (``l,f``) or force-velocity (``v,f``) samples.

    Parameters
    ----------
    path : path-like
    scales : Mapping[str, float], optional
        ``lo_mm``, ``f0_n``, ``v0_mm_s`` for dimensional columns, when the file does not state them.

    Returns
    -------
    SampledCurve
        Normalized samples in file order.

    Raises
    ------
    InputFileError, ValidationError
        Unknown or missing columns, non-numeric or NaN values, fewer than two samples, abscissae
        not strictly increasing, non-positive lengths, dimensional columns without their scale.
    """
    path = Path(path)
    text = _read_text(path, "samples")
    lines = text.splitlines()
    comments = [ln for ln in lines if ln.lstrip().startswith("#")]
    body = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise InputFileError("no header row and no samples; write a header like 'l,f' and one sample per row",
                             source=path)
    header_line = body[0][1]
    delimiter = max((",", ";", "\t"), key=header_line.count)
    header = _cells(header_line, delimiter, path, body[0][0])
    columns = [_parse_column(h, path) for h in header]
    quantities = [q for q, _ in columns]
    for q in set(quantities):
        if quantities.count(q) > 1:
            raise InputFileError(f"two columns for {q!r} ({', '.join(repr(h) for h in header)}); keep one",
                                 source=path)
    abscissae = [q for q in quantities if q in ("l", "v")]
    if len(abscissae) != 1 or "f" not in quantities or len(quantities) != 2:
        raise InputFileError(f"columns {', '.join(repr(h) for h in header)} do not form a curve; use {_ACCEPTED}",
                             source=path)
    xq = abscissae[0]
    kind = FORCE_LENGTH if xq == "l" else FORCE_VELOCITY
    values = {q: [] for q in quantities}
    for lineno, line in body[1:]:
        cells = _cells(line, delimiter, path, lineno)
        if len(cells) != len(header):
            raise InputFileError(f"{len(cells)} values where the header has {len(header)}", source=path,
                                 where=f"line {lineno}")
        for (q, _), cell, name in zip(columns, cells, header):
            try:
                number = float(cell.strip())
            except ValueError:
                raise InputFileError(f"column {name.strip()!r}: {cell.strip()!r} is not a number", source=path,
                                     where=f"line {lineno}") from None
            if not math.isfinite(number):
                raise InputFileError(f"column {name.strip()!r} is {cell.strip()} (not finite); remove the row "
                                     "or fill the value", source=path, where=f"line {lineno}")
            values[q].append(number)
    stated = _scales_from_comments(comments, path)
    needed = {_SI[q][1] for q, unit in columns if unit is not None}
    merged = _merge_scales(stated, {k: v for k, v in (scales or {}).items() if v is not None}, path)
    missing = sorted(needed - merged.keys())
    if missing:
        raise ValidationError(f"dimensional columns need {', '.join(missing)}; add a comment line like "
                              f"'# {missing[0]} = 100' or pass --{missing[0].replace('_', '-')}", source=path)
    arrays = {}
    for (q, unit), name in zip(columns, header):
        a = np.asarray(values[q], dtype=float)
        if unit is not None:
            si, key, per = _SI[q]
            a = a * _unit_factor(unit, q, name.strip(), path) / (merged[key] * per)
        arrays[q] = a
    if xq == "l" and arrays["l"].size and arrays["l"].min() <= 0:
        i = int(np.argmin(arrays["l"]))
        raise ValidationError(f"length {values['l'][i]:g} is not positive; force-length samples need "
                              "actuator lengths, not displacements", source=path,
                              where=f"line {body[1 + i][0]}")
    used = {k: merged[k] for k in sorted(needed)}
    return SampledCurve(kind, arrays[xq], arrays["f"], source=str(path), scales=used)


# -- parameter and fit documents -----------------------------------------------------------------

def _samples_path(value, part: str, source, base: Path) -> Path:
    """The CSV a part's ``samples`` key points at, relative to the candidate file's folder.

    A candidate file may be shared; the path it names must therefore stay inside its own folder and
    name a samples table (``.csv``, ``.tsv``, ``.txt``), so that a candidate cannot make the tool read
    (and quote in an error) an arbitrary file such as ``/etc/passwd``.

    Raises
    ------
    ValidationError
        The value is not a relative file name inside the folder, not a samples table, or no such file
        exists; the message names the candidate file.
    """
    where = f"{part}.samples"
    if not isinstance(value, str) or not value.strip() or "\x00" in value:
        raise ValidationError(f"samples = {value!r} is not a file name; give the CSV's path relative to "
                              "this file, like samples = \"fl.csv\"", source=source, where=where)
    path = base / value
    inside = Path(os.path.normpath(os.path.abspath(path))).is_relative_to(os.path.abspath(base))
    if Path(value).is_absolute() or not inside or path.suffix.lower() not in (".csv", ".tsv", ".txt"):
        raise ValidationError(f"samples = {value!r} must name a .csv file in this file's folder (a relative "
                              "path, without '..' leading out of it)", source=source, where=where)
    if not path.is_file():
        raise ValidationError(f"samples file {value!r} not found in '{base}'; check the path (relative to "
                              "this file)", source=source, where=where)
    return path


def _part_from_table(part: str, table: Mapping, source, base: Path, scales, strict: bool):
    if not isinstance(table, Mapping):
        raise ValidationError(f"{part} must be a table of {', '.join(_PART_KEYS[part])}", source=source,
                              where=part)
    keys = _PART_KEYS[part]
    if strict:
        unknown = sorted(set(table) - set(keys) - set(_OPTIONAL[part]))
        if unknown:
            raise ValidationError(f"unknown key {unknown[0]!r} in [{part}]; allowed: "
                                  f"{', '.join(keys + _OPTIONAL[part])}", source=source, where=part)
    if "samples" in table:
        if any(k in table for k in keys):
            raise ValidationError(f"[{part}] gives both samples and {', '.join(keys)}; give one",
                                  source=source, where=part)
        curve = load_samples(_samples_path(table["samples"], part, source, base), scales)
        if curve.kind != part:
            raise ValidationError(f"[{part}] samples file {table['samples']!r} holds a "
                                  f"{curve.kind.replace('_', '-')} curve", source=source, where=part)
        return curve
    missing = [k for k in keys if k not in table]
    if missing:
        raise ValidationError(f"[{part}] is missing {', '.join(missing)}; give all of {', '.join(keys)}",
                              source=source, where=part)
    values = {k: _number(table[k], f"{part}.{k}", source) for k in keys}
    valid = _valid_range(table.get("valid_range"), part, source)
    if part == FORCE_LENGTH:
        return ForceLengthParameters(**values, valid_range=valid)
    ecc = table.get("eccentric_asymptote")
    if isinstance(ecc, Mapping):
        ecc = ecc.get("asymptote")
    return ForceVelocityParameters(**values, eccentric_asymptote=None if ecc is None else
                                   _number(ecc, f"{part}.eccentric_asymptote", source), valid_range=valid)


def _valid_range(value, part: str, source) -> tuple[float, float] | None:
    """A part's ``valid_range = [min, max]`` (L/Lo or V/VLo), checked; None when absent.

    Raises
    ------
    ValidationError
        Not a pair of finite numbers, ``min >= max``, or a non-positive length.
    """
    if value is None:
        return None
    where = f"{part}.valid_range"
    axis = "L/Lo" if part == FORCE_LENGTH else "V/VLo"
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__") or len(value) != 2:
        raise ValidationError(f"valid_range = {value!r} is not a pair; write valid_range = [min, max] in "
                              f"{axis}", source=source, where=where)
    low, high = (_number(v, where, source) for v in value)
    if not low < high:
        raise ValidationError(f"valid_range = [{low:g}, {high:g}] is empty; give [min, max] with min < max",
                              source=source, where=where)
    if part == FORCE_LENGTH and low <= 0:
        raise ValidationError(f"valid_range = [{low:g}, {high:g}] starts at a non-positive length; give "
                              "normalized lengths L/Lo > 0", source=source, where=where)
    return low, high


def _finite_pair(value, scale=None) -> tuple[float, float] | None:
    """``value`` as two finite floats (divided by a finite positive ``scale``), or None."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__") or len(value) != 2:
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
        return None
    low, high = (float(v) for v in value)
    if scale is not None:
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (math.isfinite(scale) and scale > 0):
            return None
        low, high = low / scale, high / scale
    return (low, high) if math.isfinite(low) and math.isfinite(high) and low < high else None


def _fit_valid_range(part: str, table: Mapping) -> tuple[float, float] | None:
    """The normalized range a fit result's part rests on (see the module docstring); None if unknown."""
    if part == FORCE_LENGTH:
        measured = _finite_pair(table.get("length_range"))
        if measured is None and "length_range" not in table:
            measured = _finite_pair(table.get("length_range_mm"), table.get("lo_mm"))
        return measured if measured is not None and measured[0] > 0 else None
    measured = _finite_pair(table.get("velocity_range"))
    if measured is None and "velocity_range" not in table:
        scale = table.get("v_lo_mm_s") if table.get("v_lo_mm_s") is not None else table.get("v0_mm_s")
        measured = _finite_pair(table.get("velocity_range_mm_s"), scale)
    return (0.0, measured[1]) if measured is not None and measured[1] > 0 else None


def _linear_limit_part(table: Mapping, source) -> ForceVelocityParameters:
    """The force-velocity part of a fit document whose Hill solution is its linear limit
    (:func:`~actuator_design.domain.candidate.linear_limit_parameters`)."""
    from actuator_design.domain.candidate import linear_limit_parameters

    v0 = _number(table.get("v0_mm_s"), "force_velocity.v0_mm_s", source)
    v_lo = table.get("v_lo_mm_s")
    ecc = table.get("eccentric")
    return linear_limit_parameters(v0, None if v_lo is None else _number(v_lo, "force_velocity.v_lo_mm_s", source),
                                   table.get("findings"), ecc.get("asymptote") if isinstance(ecc, Mapping) else None,
                                   _fit_valid_range(FORCE_VELOCITY, table))


def candidate_from_mapping(doc: Mapping, *, source, name: str, base: Path = Path("."),
                           scales: Mapping[str, float] | None = None) -> Candidate:
    """Build a candidate from a parameter document or a fit result (see the module docstring)."""
    if not isinstance(doc, Mapping):
        raise ValidationError("the document must be a table/object of parameters", source=source)
    is_fit = doc.get("kind") == "fit" or "schema_version" in doc
    if not is_fit:
        unknown = sorted(set(doc) - _TOP_KEYS)
        if unknown:
            raise ValidationError(f"unknown key {unknown[0]!r}; allowed: force_length, force_velocity, "
                                  "k1, k2, k3, a_rel, b_rel, eccentric_asymptote, name, lo_mm, f0_n, v0_mm_s",
                                  source=source, where=unknown[0])
    stated = {k: _number(doc[k], k, source) for k in SCALE_KEYS if doc.get(k) is not None}
    merged = _merge_scales(stated, {k: v for k, v in (scales or {}).items() if v is not None}, source)
    parts = {}
    for part in (FORCE_LENGTH, FORCE_VELOCITY):
        flat = {k: doc[k] for k in _PART_KEYS[part] if k in doc}
        if part == FORCE_VELOCITY and "eccentric_asymptote" in doc:
            flat["eccentric_asymptote"] = doc["eccentric_asymptote"]
        table = doc.get(part)
        if table is not None and flat:
            raise ValidationError(f"{part} is given both as a table and as top-level keys "
                                  f"({', '.join(flat)}); use one form", source=source)
        if table is None and flat:
            table = flat
        if table is None:
            continue
        if is_fit and part == FORCE_VELOCITY and isinstance(table, Mapping) and table.get("linear_limit"):
            parts[part] = _linear_limit_part(table, source)
            table = None
        elif is_fit and isinstance(table, Mapping):
            valid = _fit_valid_range(part, table)
            table = {k: v for k, v in table.items() if k in _PART_KEYS[part] or k == "eccentric"
                     or k == "eccentric_asymptote"}
            if valid is not None:
                table["valid_range"] = list(valid)
            if "eccentric" in table:
                ecc = table.pop("eccentric")
                if ecc is not None and table.get("eccentric_asymptote") is None:
                    table["eccentric_asymptote"] = ecc.get("asymptote") if isinstance(ecc, Mapping) else ecc
                if table.get("eccentric_asymptote") is None:
                    table.pop("eccentric_asymptote", None)
        if table is not None:
            parts[part] = _part_from_table(part, table, source, base, merged, strict=not is_fit)
        if is_fit and isinstance(doc.get(part), Mapping):
            for key in SCALE_KEYS:
                value = doc[part].get(key)
                if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
                    merged.setdefault(key, float(value))
    if not parts:
        raise ValidationError("no force-length (k1, k2, k3) or force-velocity (a_rel, b_rel) parameters "
                              "found; see 'actuator-design check --help' for the file formats", source=source)
    label = doc.get("name") if isinstance(doc.get("name"), str) else name
    return Candidate(name=label, force_length=parts.get(FORCE_LENGTH),
                     force_velocity=parts.get(FORCE_VELOCITY), sources=(str(source),), scales=merged,
                     force_velocity_samples=_fit_samples(doc, source) if is_fit else None)


def _fit_samples(doc: Mapping, source):
    """The measured force-velocity samples a fit document owns (``fit -o`` of recordings), or None.

    They are what ``report`` scores for such a fit, so ``check FIT.json`` scores them too.
    """
    from actuator_design.domain.fit_result import samples_from_dict

    try:
        return samples_from_dict(doc.get("force_velocity_samples"))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValidationError(f"force_velocity_samples is malformed ({type(exc).__name__}); rewrite the fit "
                              "with `actuator-design fit -o`", source=source, where="force_velocity_samples") from None


def load_candidate(path, scales: Mapping[str, float] | None = None) -> Candidate:
    """Read one candidate file: ``.toml``/``.json`` parameters or fit result, or ``.csv`` samples.

    Parameters
    ----------
    path : path-like
    scales : Mapping[str, float], optional
        Default ``lo_mm``, ``f0_n``, ``v0_mm_s`` for dimensional samples.

    Returns
    -------
    Candidate
        Named after the file stem unless the file gives a ``name``.

    Raises
    ------
    InputFileError, ValidationError
        With a one-line message naming the file and the problem.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    checked_input(path, "samples" if suffix in (".csv", ".tsv", ".txt") else "candidate")
    if suffix in (".csv", ".tsv", ".txt"):
        curve = load_samples(path, scales)
        part = {curve.kind: curve}
        return Candidate(name=path.stem, sources=(str(path),), scales=dict(curve.scales), **part)
    if suffix == ".toml":
        doc = load_toml(_read_text(path), path)
    elif suffix == ".json":
        doc = load_json(_read_text(path), path)
    else:
        raise InputFileError(f"unknown candidate file type {suffix or '(none)'!r}; use .toml or .json "
                             "(parameters, fit result) or .csv (samples)", source=path)
    return candidate_from_mapping(doc, source=path, name=path.stem, base=path.parent, scales=scales)


def load_candidate_spec(spec: str, scales: Mapping[str, float] | None = None) -> Candidate:
    """Read a command-line candidate: a file, or files joined by ``+`` (``fl.csv+fv.csv``).

    A path that exists is read as one file even when its name contains ``+``.
    """
    path = Path(spec)
    if path.exists() or "+" not in spec:
        return load_candidate(path, scales)
    pieces = [load_candidate(Path(p), scales) for p in spec.split("+") if p]
    if not pieces:
        raise InputFileError("names no candidate file; give files joined by '+', like fl.csv+fv.csv",
                             source=spec)
    combined = pieces[0]
    for other in pieces[1:]:
        combined = combined.combined(other)
    return combined


__all__ = ["load_candidate", "load_candidate_spec", "load_samples", "candidate_from_mapping", "SCALE_KEYS"]
