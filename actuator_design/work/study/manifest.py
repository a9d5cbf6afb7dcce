"""Which recordings a study reads: a manifest (CSV or TOML), a directory, or a glob.

Manifest
--------
A CSV with a header row, or a TOML file of ``[[recording]]`` tables, with the keys ``file``
(required; relative to the manifest), ``actuator`` (required), ``condition``, ``trial`` and ``lo_mm``
(the group's Lo [mm], the length the force-length curve is normalized at: actuators of different
lengths in one study; an empty cell takes the study's Lo). The recordings are checked before any work
starts: an unknown column, a missing file, a file listed twice, an id ``(actuator, condition,
trial)`` given twice, an ``lo_mm`` that is not a positive length, or two Lo for one group is a
:class:`ValidationError` naming the manifest line.

Directories and globs
---------------------
Every rig file in a directory (recursively) or matched by a glob, in sorted order. The labels come
from a path pattern over the path relative to the directory (or the glob's fixed prefix), e.g.
``{actuator}/{condition}/{trial}.csv`` or ``{actuator}_{condition}_{trial}.csv``; each ``{name}``
matches one or more characters other than ``/``. Without a pattern the actuator is the file's stem.
Every entry with a rig suffix that is not a directory is a recording: a named pipe, a device or a
symbolic link to a missing file among them fails as a recording, with its reason, instead of being
left out unseen.
"""

from __future__ import annotations

import csv
import glob
import io
import math
import re
from pathlib import Path

from actuator_design.domain.study_entry import StudyEntry
from actuator_design.errors import InputFileError, ValidationError
from actuator_design.inputs import checked_input, load_toml, read_input_bytes

COLUMNS = ("file", "actuator", "condition", "trial", "lo_mm")
REQUIRED = ("file", "actuator")
#: Suffixes of rig files a directory contributes (manifests and outputs in it are not recordings).
RIG_SUFFIXES = (".ddf", ".csv", ".tsv", ".txt", ".tdms", ".xlsx", ".parquet")
_FIELD = re.compile(r"\{(actuator|condition|trial)\}")


def _check_columns(columns, source, where) -> None:
    unknown = [c for c in columns if c not in COLUMNS]
    if unknown:
        raise ValidationError(f"unknown column {unknown[0]!r}; the columns are {', '.join(COLUMNS)}",
                              source=source, where=where)
    missing = [c for c in REQUIRED if c not in columns]
    if missing:
        raise ValidationError(f"no {missing[0]!r} column; the manifest needs {' and '.join(REQUIRED)}",
                              source=source, where=where)


def _csv_records(path: Path):
    text = read_input_bytes(path, "manifest").decode("utf-8-sig")
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if not header:
        raise ValidationError("the manifest is empty; give a header row file,actuator,condition,trial",
                              source=path)
    columns = [c.strip().lower() for c in header]
    _check_columns(columns, path, "line 1")
    for index, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue
        if len(cells) != len(columns):
            raise ValidationError(f"{len(cells)} cells where the header has {len(columns)}; "
                                  "give one cell per column", source=path, where=f"line {index}")
        yield index, dict(zip(columns, (c.strip() for c in cells)))


def _toml_records(path: Path):
    text = read_input_bytes(path, "manifest").decode("utf-8")
    doc = load_toml(text, path)
    unknown = sorted(set(doc) - {"recording"})
    if unknown:
        raise ValidationError(f"unknown key {unknown[0]!r}; list recordings as [[recording]] tables",
                              source=path)
    lines = [i for i, line in enumerate(text.splitlines(), start=1) if line.strip() == "[[recording]]"]
    records = doc.get("recording") or []
    for index, record in enumerate(records):
        line = lines[index] if index < len(lines) else None
        where = f"line {line}" if line else f"recording {index + 1}"
        if not isinstance(record, dict):
            raise ValidationError("a recording must be a table", source=path, where=where)
        _check_columns([str(k) for k in record], path, where)
        yield line, {k: str(v) for k, v in record.items()}


def _refuse_present(file: Path, what: str, fix: str, source, where) -> None:
    """A path that exists but is not a regular file (a FIFO, a device, a socket, a symbolic-link loop or
    a dangling link) is refused as what it is, not as missing (:func:`actuator_design.inputs.checked_input`)."""
    if not (file.exists() or file.is_symlink()):
        return
    try:
        checked_input(file, "rig")
    except InputFileError as exc:
        problem = exc.message.split(";")[0]
        raise InputFileError(f"{what} {problem}; {fix}", source=source, where=where) from None


def read_manifest(path) -> list[StudyEntry]:
    """The entries of a manifest (rules in the module doc), checked before any work starts.

    Parameters
    ----------
    path : path-like
        A ``.csv`` or ``.toml`` manifest.

    Returns
    -------
    list of StudyEntry

    Raises
    ------
    ValidationError
        Unknown or missing columns, a missing file, a duplicated file or id; the message names the line.
    """
    path = Path(path)
    records = _toml_records(path) if path.suffix.lower() == ".toml" else _csv_records(path)
    entries, files, ids = [], {}, {}
    for line, record in records:
        where = f"line {line}" if line else None
        for key in REQUIRED:
            if not record.get(key):
                raise ValidationError(f"empty {key!r}; every recording needs a file and an actuator id",
                                      source=path, where=where)
        file = (path.parent / record["file"]).resolve()
        if not file.is_file():
            _refuse_present(path.parent / record["file"], f"recording {record['file']!r}",
                            "fix the path (relative to the manifest) or remove the line", path, where)
            raise InputFileError(f"recording {record['file']!r} not found; fix the path (relative to the "
                                 "manifest) or remove the line", source=path, where=where)
        entry = StudyEntry(str(file), record["actuator"], record.get("condition", ""), record.get("trial", ""),
                           line, _lo_m(record.get("lo_mm", ""), path, where))
        for seen, key, what in ((files, str(file), f"file {record['file']!r}"),
                                (ids, (entry.actuator, entry.condition, entry.trial),
                                 f"id (actuator {entry.actuator!r}, condition {entry.condition!r}, "
                                 f"trial {entry.trial!r})")):
            if key in seen:
                raise ValidationError(f"{what} is listed twice (first at line {seen[key]}); "
                                      "give each recording once with its own labels", source=path, where=where)
            seen[key] = line
        entries.append(entry)
    if not entries:
        raise ValidationError("the manifest lists no recordings", source=path)
    _check_group_lo(entries, path)
    return entries


def _lo_m(text: str, source, where) -> float | None:
    """The manifest's ``lo_mm`` cell in m (None when empty)."""
    if not text.strip():
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise ValidationError(f"lo_mm {text!r} is not a positive length; give the group's Lo in mm or leave "
                              "the cell empty", source=source, where=where)
    return value * 1e-3


def _check_group_lo(entries, source) -> None:
    """Refuse two different Lo for one group (its recordings are fitted together, at one Lo)."""
    first: dict = {}
    for entry in entries:
        if entry.lo_m is None:
            continue
        seen = first.setdefault(entry.group, entry)
        if seen.lo_m != entry.lo_m:
            raise ValidationError(
                f"lo_mm {entry.lo_m * 1e3:g} differs from the {seen.lo_m * 1e3:g} given for the group "
                f"(actuator {entry.actuator!r}, condition {entry.condition!r}) at line {seen.line}; a group's "
                "recordings are fitted at one Lo", source=source, where=f"line {entry.line}")


def _pattern_regex(pattern: str) -> re.Pattern:
    parts, last = [], 0
    for match in _FIELD.finditer(pattern):
        parts.append(re.escape(pattern[last:match.start()]))
        parts.append(f"(?P<{match.group(1)}>[^/]+?)")
        last = match.end()
    parts.append(re.escape(pattern[last:]))
    return re.compile("".join(parts))


def _labelled(files, base: Path, pattern: str | None, source) -> list[StudyEntry]:
    regex = _pattern_regex(pattern) if pattern else None
    entries = []
    for file in files:
        if regex is None:
            entries.append(StudyEntry(str(file), file.stem))
            continue
        relative = file.relative_to(base).as_posix()
        match = regex.fullmatch(relative)
        if match is None:
            raise ValidationError(f"{relative!r} does not match the pattern {pattern!r}; rename the file or "
                                  "use a manifest", source=source)
        labels = match.groupdict()
        if "actuator" not in labels:
            raise ValidationError(f"the pattern {pattern!r} has no {{actuator}} field", source=source)
        entries.append(StudyEntry(str(file), labels["actuator"], labels.get("condition", ""),
                                  labels.get("trial", "")))
    return entries


def find_entries(source, pattern: str | None = None) -> list[StudyEntry]:
    """The recordings of a study: a manifest file, a directory or a glob (rules in the module doc).

    Parameters
    ----------
    source : path-like or str
    pattern : str, optional
        Labels from paths, ``{actuator}``, ``{condition}``, ``{trial}`` fields (directories and globs).

    Raises
    ------
    ValidationError, InputFileError
    """
    text = str(source)
    path = Path(text)
    if path.is_file():
        if path.suffix.lower() not in (".csv", ".toml"):
            raise ValidationError("a study manifest is a .csv or .toml file; give a manifest, a directory "
                                  "or a glob", source=path)
        return read_manifest(path)
    if path.is_dir():
        files = sorted(p for p in path.rglob("*") if p.suffix.lower() in RIG_SUFFIXES and not p.is_dir())
        base = path
    elif glob.has_magic(text):
        files = sorted(Path(p) for p in glob.glob(text, recursive=True) if not Path(p).is_dir())
        prefix = re.split(r"[*?\[]", text, maxsplit=1)[0]
        base = Path(prefix) if prefix.endswith("/") else Path(prefix).parent
    else:
        _refuse_present(path, "the study source", "give a manifest (.csv or .toml), a directory or a glob",
                        path, None)
        raise InputFileError("not found; give a manifest (.csv or .toml), a directory or a glob", source=path)
    if not files:
        raise InputFileError("holds no rig recordings", source=text)
    return _labelled(files, base, pattern, text)


def check_distinct(entries) -> None:
    """Refuse entries that name one file twice (sources that overlap), before any work.

    Raises
    ------
    ValidationError
        Naming the file.
    """
    seen = set()
    for entry in entries:
        key = str(Path(entry.file).resolve())
        if key in seen:
            raise ValidationError("the recording is listed twice (the sources overlap); give each recording "
                                  "once", source=entry.file)
        seen.add(key)


def check_distinct_content(entries, digests) -> None:
    """Refuse two recordings with the same content (SHA-256; a copy under another name), before any
    extraction: pooled, its points would count twice. A digest of None (an unreadable file) is left to
    fail as a recording.

    Raises
    ------
    ValidationError
        Naming the second file, the first and their manifest lines.
    """
    first: dict = {}
    for entry, digest in zip(entries, digests):
        if digest is None:
            continue
        seen = first.setdefault(digest, entry)
        if seen is not entry:
            at = f" (line {seen.line})" if seen.line else ""
            raise ValidationError(f"has the same content (SHA-256) as {seen.file}{at}: a copy would count its "
                                  "points twice; give each recording once", source=entry.file,
                                  where=f"line {entry.line}" if entry.line else None)


__all__ = ["COLUMNS", "check_distinct", "check_distinct_content", "find_entries", "read_manifest"]
