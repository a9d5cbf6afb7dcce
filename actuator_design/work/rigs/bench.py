"""Import pipeline: file -> reader -> mapping -> validated tidy chunks; inspection; tidy table writing.

:func:`iter_bench_chunks` is the streaming core (bounded memory: one chunk of raw and tidy arrays at a
time); :func:`read_bench` concatenates it. :func:`iter_bench_arrays` streams the same validated chunks
as numpy arrays (:class:`~.tidy.TidyChunk`), without pandas and without hashing the file, for fits.
Several files become trials of one table. Writers append chunk by chunk to a temporary file that
replaces the destination only when complete.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from actuator_design.errors import ActuatorDesignError, InputFileError, OutputError, UsageError, ValidationError
from actuator_design.csvcells import csv_cell, json_for_csv
from actuator_design.outputs import atomic_path, check_output_path
from actuator_design.work.rigs import csv_generic, detect, mapping as mapping_mod, parquet, tidy
from actuator_design.work.rigs.source import RawChunk, RigSource, probe_file

DEFAULT_CHUNKSIZE = 1_000_000
_PROBE_ROWS = 4096
#: A text file up to this size [bytes] is read whole when it is opened: its rows serve the
#: sample-rate probe and are kept for the stream, so the file is parsed once.
WHOLE_READ_BYTES = 8 * 1024 * 1024


@dataclass
class PreparedFile:
    """One input file opened and mapped, ready to stream."""

    source: RigSource
    plan: mapping_mod.MappingPlan
    metadata: dict
    trial: int | None
    rows: RawChunk | None = None


def open_rig(path, *, format=None, profile=None, sha256: str | None = None) -> RigSource:
    """Probe ``path``, choose its reader (``format`` > profile ``format`` > detection) and open it
    (an xlsx workbook at the profile's ``sheet``, when it names one).

    Parameters
    ----------
    path : path-like
    format : str, optional
        Reader name or alias (see :mod:`.detect`).
    profile : RigProfile, optional
    sha256 : str, optional
        The file's SHA-256, when the caller has it (the file is then not hashed again).

    Returns
    -------
    RigSource
    """
    probe = probe_file(path, sha256=sha256)
    if format:
        name = detect.format_name(format)
    elif profile is not None and profile.format:
        name = profile.format
    else:
        name = detect.detect_format(probe)
    sheet = profile.sheet if profile is not None else None
    if sheet is None:
        return detect.READERS[name].open_source(probe)
    if name != "xlsx":
        raise UsageError(f"a worksheet ('{sheet}') can only be chosen in an xlsx workbook; this file is read "
                         f"as {name}: drop --sheet (or the profile's sheet) for it", source=probe.path)
    return detect.READERS[name].open_source(probe, sheet=sheet)


def _whole_rows(source: RigSource, plan: mapping_mod.MappingPlan) -> RawChunk | None:
    """Every data row of the planned channels in one chunk, for a text file of at most
    :data:`WHOLE_READ_BYTES` (a text file has fewer rows than bytes; a binary one may compress
    them); None for another file, or one whose rows do not read cleanly (the stream then reads it and
    reports the problem where it always did)."""
    if source.probe.encoding is None or source.probe.size > WHOLE_READ_BYTES:
        return None
    try:
        chunks = list(source.read_chunks(plan.channels, 2 * WHOLE_READ_BYTES))  # more rows than the file has bytes
    except (ActuatorDesignError, ValueError):            # pandas' parser errors are ValueErrors
        return None
    return chunks[0] if len(chunks) == 1 else None


def _estimate_rate(source: RigSource, plan: mapping_mod.MappingPlan, rows: RawChunk | None) -> float | None:
    """Sample rate from a uniformly spaced time column (first :data:`_PROBE_ROWS` rows, taken from
    ``rows`` when the file was read whole), or ``None``."""
    time_plan = next((p for p in plan.columns if p.column == "time"), None)
    if time_plan is None:
        return None
    if rows is not None:
        probe = [RawChunk({time_plan.channel: rows.data[time_plan.channel][:_PROBE_ROWS]}, 0, rows.locate)]
    else:
        probe = source.read_chunks([time_plan.channel], _PROBE_ROWS)
    for chunk in probe:
        t = time_plan.convert(chunk.data[time_plan.channel])
        t = t[np.isfinite(t)]
        if len(t) < 3:
            return None
        dt = np.diff(t)
        step = _median(dt)
        if step > 0 and np.all(np.abs(dt - step) <= 1e-6 * step):
            # Mean step over the probe, to 9 significant digits (times in files carry no more).
            return float(f"{(len(t) - 1) / (t[-1] - t[0]):.9g}")
        return None
    return None


def _median(values: np.ndarray) -> float:
    """The median of NaN-free ``values`` (at least one), as :func:`numpy.median` gives it: the middle
    order statistic, or the mean of the two middle ones; without its generic machinery."""
    half = values.size // 2
    if values.size % 2:
        return float(np.partition(values, half)[half])
    low, high = np.partition(values, [half - 1, half])[half - 1:half + 1]
    return float((low + high) / 2)


def _chunks_of(rows: RawChunk, chunksize: int) -> Iterator[RawChunk]:
    """``rows`` (a whole file's) as chunks of ``chunksize`` rows, as the reader would give them."""
    for start in range(0, len(rows), chunksize):
        data = {name: values[start:start + chunksize] for name, values in rows.data.items()}
        yield RawChunk(data, start, (lambda base, first: (lambda i: base(first + i)))(rows.locate, start))


def _prepare_one(path, *, format, mapping, profile, trial, provenance=True, sha256=None) -> PreparedFile:
    profile_obj = mapping_mod.coerce_profile(profile)
    source = open_rig(path, format=format, profile=profile_obj, sha256=sha256)
    plan = mapping_mod.resolve(source, mapping=mapping, profile=profile_obj)
    if not provenance:
        return PreparedFile(source=source, plan=plan, metadata={"activation_unit": plan.activation_unit},
                            trial=trial)
    return _prepare_source(source, plan, trial)


def _prepare_source(source: RigSource, plan: mapping_mod.MappingPlan, trial: int | None) -> PreparedFile:
    """Metadata for an opened, mapped source (a tidy file's stored metadata is restored)."""
    rate, rate_source = plan.sample_rate_hz, plan.sample_rate_source
    rows = None
    if rate is None:
        rows = _whole_rows(source, plan)
        rate = _estimate_rate(source, plan, rows)
        rate_source = "time column" if rate else None
    stored = source.stored_metadata
    if stored:
        meta = tidy.copy_metadata(stored)
        meta["tidy_file"] = {"source": source.path.name, "sha256": source.probe.sha256,
                             "reader": source.format, "reader_version": source.reader_version,
                             "mapping": [p.to_dict() for p in plan.columns]}
        if trial is not None:
            meta["trial"] = trial
    else:
        meta = tidy.build_metadata(
            source=source.path.name, sha256=source.probe.sha256, reader=source.format,
            reader_version=source.reader_version, sample_rate_hz=rate, sample_rate_source=rate_source,
            calibration=source.calibration, header=source.header, protocol=source.protocol,
            units=plan.units_in, activation_unit=plan.activation_unit,
            mapping=[p.to_dict() for p in plan.columns],
            time_source=_time_source_text(plan), notes=plan.notes, trial=trial)
    return PreparedFile(source=source, plan=plan, metadata=meta, trial=trial, rows=rows)


def _time_source_text(plan: mapping_mod.MappingPlan) -> str | None:
    if plan.time_source == "sample":
        return f"{plan.sample_index} / {plan.sample_rate_hz:g} Hz"
    if plan.time_source == "row":
        start = f" + {plan.start_time_s:g} s (first sample)" if plan.start_time_s else ""
        return f"row index / {plan.sample_rate_hz:g} Hz{start}"
    if plan.time_source == "column":
        channel = next(p.channel for p in plan.columns if p.column == "time")
        return f"channel '{channel}'"
    return None


def _as_paths(path) -> list:
    if isinstance(path, (str, os.PathLike)):
        return [path]
    paths = list(path)
    if not paths:
        raise UsageError("no input file given")
    return paths


def prepare(path, *, format=None, mapping=None, profile=None, provenance: bool = True,
            sha256: str | None = None) -> tuple[list[PreparedFile], dict]:
    """Open and map every input; check they agree; return them with the table's metadata.

    Parameters
    ----------
    path : path-like or sequence of path-like
        One file, or several to be imported as trials 1, 2, ... of one table.
    format, mapping, profile
        See :func:`read_bench`.
    provenance : bool
        Build the full metadata (file hash, header, sample rate, ...). False keeps only
        ``activation_unit``: all a fit needs, without reading the whole file for its SHA-256.
    sha256 : str, optional
        The SHA-256 of the one file ``path`` names, when the caller has it (the file is then not
        hashed again).

    Returns
    -------
    (list of PreparedFile, dict)

    Raises
    ------
    ValidationError
        The files map to different columns or activation units.
    """
    paths = _as_paths(path)
    multi = len(paths) > 1
    if multi and sha256 is not None:
        raise UsageError("a known sha256 is one file's; give it with one path, not several")
    prepared = [_prepare_one(p, format=format, mapping=mapping, profile=profile,
                             trial=(k + 1) if multi else None, provenance=provenance, sha256=sha256)
                for k, p in enumerate(paths)]
    first = prepared[0]
    for item in prepared[1:]:
        if item.plan.tidy_columns() != first.plan.tidy_columns():
            raise ValidationError(f"maps to columns {item.plan.tidy_columns()} but "
                                  f"{first.source.path.name} maps to {first.plan.tidy_columns()}; map the "
                                  "same columns in every file", source=item.source.path)
        if item.plan.activation_unit != first.plan.activation_unit:
            raise ValidationError(f"activation is in {item.plan.activation_unit} but "
                                  f"{first.source.path.name} has {first.plan.activation_unit}; import "
                                  "files with the same kind of drive together", source=item.source.path)
    if multi and provenance:
        metadata = tidy.combine_metadata([p.metadata for p in prepared])
    else:
        metadata = prepared[0].metadata
    return prepared, metadata


def output_columns(prepared: Sequence[PreparedFile]) -> list[str]:
    """Tidy columns of the combined table (``trial`` added when several files are joined)."""
    columns = prepared[0].plan.tidy_columns()
    if len(prepared) > 1 and "trial" not in columns:
        columns = tidy.ordered(columns + ["trial"])
    return columns


def _stream(prepared: Sequence[PreparedFile], metadata: dict, chunksize: int):
    """Validated tidy chunks as DataFrames (index counting rows per file), metadata in ``attrs``."""
    import pandas as pd

    columns = output_columns(prepared)
    for data, start in _stream_arrays(prepared, chunksize):
        n = len(data[columns[0]])
        frame = pd.DataFrame(data, columns=columns, copy=False)
        frame.index = pd.RangeIndex(start, start + n)
        frame.attrs[tidy.ATTRS_KEY] = tidy.copy_metadata(metadata)
        yield frame


def _stream_arrays(prepared: Sequence[PreparedFile], chunksize: int):
    """Validated tidy chunks as ``({column: array}, first row within its file)``, columns in order."""
    if chunksize < 1:
        raise UsageError(f"chunksize must be a positive number of rows, not {chunksize}")
    columns = output_columns(prepared)
    trial_ids: dict[tuple[int, int], int] = {}
    for k, item in enumerate(prepared):
        source, plan = item.source, item.plan
        order = tidy.TimeOrder(source.path)
        channel_of = {p.column: p.channel for p in plan.columns}
        rows = 0
        raw = _chunks_of(item.rows, chunksize) if item.rows is not None else source.read_chunks(plan.channels, chunksize)
        for chunk in raw:
            if not len(chunk):
                continue
            # Blank rows (every channel empty) are dropped; none can be unless the first channel has NaN.
            blank = np.isnan(chunk.data[plan.channels[0]])
            if blank.any():
                for name in plan.channels[1:]:
                    blank &= np.isnan(chunk.data[name])
            values = plan.apply(chunk)
            locate = chunk.locate
            n = len(chunk)
            if blank.any():
                index = np.flatnonzero(~blank)
                values = {c: v[index] for c, v in values.items()}
                locate = (lambda base, idx: (lambda i: base(int(idx[i]))))(chunk.locate, index)
                n = index.size
            if n == 0:
                continue
            for column, array in values.items():
                tidy.check_values(column, array, source=source.path, locate=locate,
                                  channel=channel_of.get(column))
            trial = None
            if "trial" in values:
                trial = tidy.check_trial_ids(values["trial"], source=source.path, locate=locate)
                if item.trial is not None:
                    trial = np.array([trial_ids.setdefault((k, int(t)), len(trial_ids) + 1) for t in trial],
                                     dtype=np.int64)
            elif item.trial is not None:
                trial = np.full(n, trial_ids.setdefault((k, None), len(trial_ids) + 1), dtype=np.int64)
            if "time" in values:
                order.check(values["time"], trial, locate)
            data = {column: trial if column == "trial" else values[column] for column in columns}
            yield data, rows
            rows += n
        if rows == 0:
            raise ValidationError("file has a header but no data rows; export the recording again with "
                                  "its data", source=source.path)
        _check_unchanged(source)


def _check_unchanged(source: RigSource) -> None:
    """Refuse a file whose size changed since it was probed: a rig still writing it (its rows so far
    would be taken for the whole recording). A source with no file on disk (a DataFrame) has none."""
    try:
        size = os.stat(source.path).st_size
    except OSError:
        return
    if size != source.probe.size:
        raise InputFileError(f"changed while it was read (it had {source.probe.size} bytes and now has {size}); "
                             "it may still be being written: read it once the rig has finished", source=source.path)


def iter_bench_chunks(path, *, chunksize: int = DEFAULT_CHUNKSIZE, format=None, mapping=None,
                      profile=None) -> Iterator:
    """Stream a rig file (or several, as trials) as validated tidy DataFrames, chunk by chunk.

    Parameters
    ----------
    path : path-like or sequence of path-like
    chunksize : int
        Rows read per chunk; memory stays bounded by a few chunks whatever the file size.
    format, mapping, profile
        See :func:`read_bench`.

    Yields
    ------
    pandas.DataFrame
        Tidy columns in SI units, with the metadata in ``attrs["actuator_design"]``.

    Raises
    ------
    InputFileError, UnitError, ValidationError
        One-line messages naming the file, the line or column and the fix.
    """
    prepared, metadata = prepare(path, format=format, mapping=mapping, profile=profile)
    yield from _stream(prepared, metadata, chunksize)


def iter_bench_arrays(path, *, chunksize: int = DEFAULT_CHUNKSIZE, format=None, mapping=None,
                      profile=None) -> Iterator[tidy.TidyChunk]:
    """Stream a rig file (or several, as trials) as validated tidy numpy chunks, for fits.

    The same rows, values, checks and messages as :func:`iter_bench_chunks`, but each chunk is a
    :class:`~.tidy.TidyChunk` of numpy arrays whose ``attrs`` carry only ``activation_unit`` (the file
    is not hashed and pandas is not imported).

    Parameters
    ----------
    path : path-like or sequence of path-like
    chunksize : int
        Rows per chunk.
    format, mapping, profile
        See :func:`read_bench`.

    Yields
    ------
    TidyChunk

    Raises
    ------
    InputFileError, UnitError, ValidationError
        One-line messages naming the file, the line or column and the fix.
    """
    prepared, metadata = prepare(path, format=format, mapping=mapping, profile=profile, provenance=False)
    attrs = {tidy.ATTRS_KEY: {"activation_unit": metadata.get("activation_unit")}}
    for data, _ in _stream_arrays(prepared, chunksize):
        yield tidy.TidyChunk(data, attrs)


def read_bench(path, *, format=None, mapping=None, profile=None):
    """Read a rig file (or several, as trials) into one validated tidy table in SI units.

    Parameters
    ----------
    path : path-like or sequence of path-like
        Aurora ``.ddf``, CSV, Bluehill CSV, xlsx, TDMS or parquet; a tidy table written by
        :func:`save_bench` reads back identically (its metadata restored, plus ``tidy_file``).
    format : str, optional
        Reader to use instead of detection (``aurora_ddf``, ``csv_generic``, ``bluehill_csv``, ``xlsx``,
        ``tdms``, ``parquet`` or an alias such as ``aurora``, ``csv``).
    mapping : str, sequence of str or mapping, optional
        ``"length=AI0 force=AI1 activation=Pressure"``; a unit may follow a channel in brackets.
    profile : path-like, mapping or RigProfile, optional
        TOML rig profile (see :mod:`.mapping`).

    Returns
    -------
    pandas.DataFrame
        Columns among ``time`` [s], ``length`` [m], ``force`` [N], ``velocity`` [m/s] (shortening
        positive), ``activation`` (SI of its dimension), ``stim``, ``trial``; metadata in
        ``df.attrs["actuator_design"]`` (see :func:`actuator_design.work.rigs.tidy.build_metadata`).
    """
    import pandas as pd

    prepared, metadata = prepare(path, format=format, mapping=mapping, profile=profile)
    frames = list(_stream(prepared, metadata, DEFAULT_CHUNKSIZE))
    table = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    table.attrs = {tidy.ATTRS_KEY: tidy.copy_metadata(metadata)}
    return table


def inspect_rig(path, *, format=None, mapping=None, profile=None) -> dict:
    """Describe a rig file without writing anything: format, channels, rate, duration, protocol, mapping.

    Mapping problems (unknown unit, no length/force channel) are reported under ``problems`` instead of
    raised, so the channels can still be shown; a file that cannot be read at all raises.

    Returns
    -------
    dict
        JSON-ready: ``source``, ``format``, ``reader_version``, ``sha256``, ``size_bytes``, ``channels``
        (name, unit, dimension, si_unit, kind), ``sample_rate_hz``, ``sample_rate_source``,
        ``n_samples``, ``duration_s``, ``protocol``, ``header``, ``calibration``, ``mapping`` (column,
        channel, unit, origin, ...), ``unmapped``, ``time_source``, ``ranges`` (min/max per tidy column
        in SI), ``notes``, ``problems``.
    """
    profile_obj = mapping_mod.coerce_profile(profile)
    source = open_rig(path, format=format, profile=profile_obj)
    info = {"source": source.path.name, "path": str(source.path), "format": source.format,
            "reader_version": source.reader_version, "sha256": source.probe.sha256,
            "size_bytes": source.probe.size, "encoding": source.probe.encoding,
            "channels": mapping_mod.describe_channels(source), "sample_rate_hz": source.sample_rate_hz,
            "sample_rate_source": "header" if source.sample_rate_hz else None, "n_samples": None,
            "duration_s": None, "protocol": source.protocol, "header": source.header,
            "calibration": source.calibration, "mapping": [], "unmapped": {}, "time_source": None,
            "ranges": {}, "notes": list(source.notes), "problems": []}
    try:
        plan = mapping_mod.resolve(source, mapping=mapping, profile=profile_obj)
    except ValidationError as exc:  # mapping problems (units, channels) are shown, not raised
        info["problems"].append(exc.one_line())
        return info
    item = _prepare_source(source, plan, None)
    info.update(mapping=[p.to_dict() for p in plan.columns], unmapped=plan.unmapped,
                time_source=_time_source_text(plan), notes=plan.notes,
                sample_rate_hz=item.metadata.get("sample_rate_hz"),
                sample_rate_source=item.metadata.get("sample_rate_source"))
    n, lows, highs = 0, {}, {}
    first_time = last_time = None
    for frame in _stream([item], item.metadata, DEFAULT_CHUNKSIZE):
        n += len(frame)
        for column in frame.columns:
            values = frame[column].to_numpy()
            lows[column] = min(lows.get(column, np.inf), float(values.min()))
            highs[column] = max(highs.get(column, -np.inf), float(values.max()))
        if "time" in frame:
            first_time = float(frame["time"].iloc[0]) if first_time is None else first_time
            last_time = float(frame["time"].iloc[-1])
    info["n_samples"] = n
    if first_time is not None:
        rate = info["sample_rate_hz"]
        info["duration_s"] = last_time - first_time + (1.0 / rate if rate else 0.0)
    elif info["sample_rate_hz"]:
        info["duration_s"] = n / info["sample_rate_hz"]
    info["ranges"] = {c: {"min": lows[c], "max": highs[c],
                          "unit": tidy.column_unit(c, plan.activation_unit)} for c in lows}
    return info


def output_kind(path) -> str:
    """``"parquet"`` or ``"csv"`` from the output file name.

    Raises
    ------
    UsageError
        Any other extension.
    """
    suffix = Path(path).suffix.lower()
    if suffix in (".parquet", ".pq"):
        return "parquet"
    if suffix == ".csv":
        return "csv"
    raise UsageError(f"output '{path}' must end in .parquet or .csv")


class TidyWriter:
    """Append tidy chunks to a temporary file; rename it over the destination on :meth:`close`.

    Parameters
    ----------
    path : path-like
        Destination, ``.parquet`` or ``.csv``.
    columns : list of str
        Tidy columns, in order.
    metadata : dict
        Stored in the parquet schema metadata, or as the CSV's first line ``# actuator_design: {...}``.
    """

    def __init__(self, path, columns: list[str], metadata: dict):
        self.path = Path(path)
        self.kind = output_kind(path)
        self.columns = columns
        self.metadata = metadata
        self._context = atomic_path(self.path)
        self._tmp = self._context.__enter__()
        self._writer = None
        self._handle = None
        try:
            self._open(metadata.get("activation_unit"))
        except BaseException:  # an interrupt here must still remove the temporary file
            self.close(failed=True)
            raise

    def _open(self, activation_unit) -> None:
        """Open the temporary file and write the header (CSV) or the schema (parquet)."""
        metadata, columns = self.metadata, self.columns
        if self.kind == "csv":
            self._handle = open(self._tmp, "w", encoding="utf-8", newline="")
            self._handle.write(csv_generic.METADATA_PREFIX + " " + json_for_csv(json.dumps(
                metadata, allow_nan=False, default=str)) + "\n")
            self._handle.write(",".join(csv_cell(tidy.header_label(c, activation_unit)) for c in columns) + "\n")
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            fields = []
            for column in columns:
                unit = tidy.column_unit(column, activation_unit)
                fields.append(pa.field(column, pa.int64() if column == "trial" else pa.float64(),
                                       nullable=False, metadata={"unit": unit} if unit else None))
            schema = pa.schema(fields, metadata={parquet.METADATA_KEY: json.dumps(
                metadata, allow_nan=False, default=str).encode("utf-8")})
            self._schema = schema
            self._writer = pq.ParquetWriter(self._tmp, schema)

    def write(self, frame) -> None:
        """Append one tidy chunk."""
        frame = frame[self.columns]
        if self.kind == "csv":
            frame.to_csv(self._handle, header=False, index=False, lineterminator="\n")
        else:
            import pyarrow as pa

            self._writer.write_table(pa.Table.from_pandas(frame, schema=self._schema,
                                                          preserve_index=False))

    def close(self, failed: bool = False) -> None:
        """Finish the file; on ``failed`` discard it and leave the destination untouched."""
        if self._handle is not None:
            self._handle.close()
        if self._writer is not None:
            self._writer.close()
        if failed:
            self._context.__exit__(RuntimeError, RuntimeError("write failed"), None)
        else:
            self._context.__exit__(None, None, None)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close(failed=exc_type is not None)
        return False


def save_bench(df, path, *, force: bool = False) -> Path:
    """Write a tidy table atomically to ``.parquet`` or ``.csv``, metadata included.

    Parameters
    ----------
    df : pandas.DataFrame
        A tidy table (e.g. from :func:`read_bench`).
    path : path-like
    force : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputError
        The destination cannot be written or exists without ``force``.
    ValidationError
        ``df`` has no tidy columns.
    """
    columns = tidy.ordered(df.columns)
    if not columns:
        raise ValidationError(f"table has none of the tidy columns {', '.join(tidy.COLUMNS)}; nothing to "
                              "save", source=path)
    output_kind(path)
    out = check_output_path(path, force=force)
    metadata = dict(df.attrs.get(tidy.ATTRS_KEY) or {})
    try:
        with TidyWriter(out, columns, metadata) as writer:
            writer.write(df)
    except (TypeError, ValueError) as exc:
        raise OutputError(f"table cannot be written ({' '.join(str(exc).split())[:120]})",
                          source=out) from None
    return out


def import_to_file(paths: Sequence, out, *, format=None, mapping=None, profile=None, force: bool = False,
                   chunksize: int = DEFAULT_CHUNKSIZE) -> dict:
    """Stream rig files into one tidy table on disk (the ``import`` command's work).

    Refuses to write over an input; the output appears only when complete.

    Returns
    -------
    dict
        ``{"output", "rows", "columns", "metadata", "plans"}`` for the command's report.
    """
    output_kind(out)
    out = check_output_path(out, inputs=list(paths), force=force)
    prepared, metadata = prepare(list(paths), format=format, mapping=mapping, profile=profile)
    columns = output_columns(prepared)
    rows = 0
    with TidyWriter(out, columns, metadata) as writer:
        for frame in _stream(prepared, metadata, chunksize):
            writer.write(frame)
            rows += len(frame)
    return {"output": str(out), "rows": rows, "columns": columns, "metadata": metadata,
            "plans": [p.plan for p in prepared]}
