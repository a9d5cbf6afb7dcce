"""Split-and-reduce of one large recording: its trials extracted range by range, into the whole file's record.

A recording of more than ``split_rows`` rows (:func:`splits`: the parquet footer's row count, or a text
file's size in bytes as a bound on its rows) is never held whole:

1. **plan** (:func:`plan_file`, one task): the file streamed once by the package's own reader, chunk by
   chunk (every value validated as a whole read validates it, so a bad file fails with the same one-line
   error), keeping only what trial detection needs (``time``, and ``trial`` or ``stim``) and the
   metadata. It finds the trials exactly as
   :func:`~actuator_design.work.extract.trials.find_trials` does on the whole table, the sample rate
   exactly as :func:`~actuator_design.work.extract.points.sample_rate` does, and groups consecutive
   trials into :class:`RowRange` s of about ``split_rows`` rows (a range never cuts a trial);
2. **extract ranges** (:func:`extract_ranges`; on Dask one task per range of a parquet file, else one
   per run of consecutive ranges): only the ranges' rows kept (parquet: the row groups outside them are
   never decoded; text: the rows before them are parsed and dropped), one range and one chunk in memory
   at a time, and each range's trials extracted by the package's own per-trial code
   (:func:`~actuator_design.work.extract.points.extract_trials`), giving their points and skipped
   trials: the file's partial results;
3. **reduce** (:func:`reduce_record`): the ranges' partial results in trial order, then the cross-trial
   step (:func:`~actuator_design.work.extract.points.reduce_trials`: isometric roles, passive
   subtraction, order), into the record :func:`~actuator_design.work.study.records.extract_entry` gives
   for the whole file.

Every per-trial computation reads the same values from arrays of the same length as in a whole read,
so the points are equal float for float. A file stays whole when splitting it would not be exact:
explicit windows (``extract.window``: a window's baseline may lie in the trial before it), and a file
whose reader drops rows (blank rows) or numbers them with gaps, so that a table row is not a file row.
"""

from __future__ import annotations

import dataclasses
import stat
import time
from pathlib import Path

from actuator_design.errors import InputFileError
from actuator_design.work.study.records import fail, fill, new_record, recorded_failure

#: Default ``split_rows`` (the CLI's ``--split-rows``). Measured (README, "Batch studies"): a whole-file
#: extraction needs about 79 bytes a row, a split one about 27 bytes a row of the file (the plan) plus
#: one range's 79 bytes a row, so a worker needs at most about 160 MB above its start-up for a file
#: held whole, and 27 bytes a row more for a larger one.
SPLIT_ROWS = 2_000_000
#: Rows per chunk of the plan's and the range tasks' reads (a range's never more than the range): the
#: reader's buffers for a chunk (measured for four parquet columns: about 170 MB for chunks of this
#: size, 310 MB for the importer's default 1e6 rows, with pyarrow's read-ahead) are the part of a
#: worker's memory that does not grow with the file.
CHUNK_ROWS = 250_000
#: The columns trial detection reads (time first).
PLAN_COLUMNS = ("time", "trial", "stim")
#: The dtypes a detection column is held in when its values fit exactly (:func:`narrowed`).
NARROW = {"stim": ("int8", "float32"), "trial": ("int8", "int16", "int32")}


@dataclasses.dataclass(frozen=True)
class RowRange:
    """Consecutive trials of a recording: table rows ``[first, stop)`` and the trials (rows of the file)."""

    first: int
    stop: int
    trials: tuple


@dataclasses.dataclass(frozen=True)
class SplitPlan:
    """What the plan pass found in one file (``error``: the one-line error of a file that failed).

    Attributes
    ----------
    sha256 : str or None
    rows : int
        Table rows of the file.
    rate_hz : float
        Sample rate extraction uses [Hz].
    trials : tuple of Trial
        Every trial, in order.
    ranges : tuple of RowRange
    exact : bool
        Table rows are file rows (else the file is extracted whole, :func:`split_entry`).
    reader : str
        The reader of the file (``"parquet"`` skips row groups: one task a range on Dask).
    error : str or None
    seconds : float
    """

    sha256: str | None
    rows: int = 0
    rate_hz: float = 0.0
    trials: tuple = ()
    ranges: tuple = ()
    exact: bool = True
    reader: str = ""
    error: str | None = None
    seconds: float = 0.0

    def tasks(self, n_workers: int) -> list:
        """``(start, stop)`` indices of the ranges of each Dask task: one range a task for parquet (its
        row groups are skipped), else as many contiguous runs of ranges as workers (a text file is
        parsed from its start by every task, so fewer tasks parse less)."""
        n = len(self.ranges)
        size = 1 if self.reader == "parquet" else max(1, -(-n // max(1, n_workers)))
        return [(k, min(k + size, n)) for k in range(0, n, size)]


@dataclasses.dataclass(frozen=True)
class RangePart:
    """The partial result of one range: its trials' isometric points, other points and skipped trials.

    Attributes
    ----------
    first, stop : int
        Table rows of the range.
    rows_held : int
        Rows of the table the range was extracted from (``stop - first``).
    rows_decoded : int
        Rows the task's reader had decoded when the range was complete (parquet: of the row groups
        read; text: every row from the file's start).
    iso, others, skipped : tuple
    error : str or None
        The first trial's one-line error, when one failed.
    seconds : float
    """

    first: int
    stop: int
    rows_held: int = 0
    rows_decoded: int = 0
    iso: tuple = ()
    others: tuple = ()
    skipped: tuple = ()
    error: str | None = None
    seconds: float = 0.0


def splits(entry, options, split_rows: int | None) -> bool:
    """True when ``entry``'s file is split: ``split_rows`` positive, no explicit windows, and the file
    larger than ``split_rows`` rows (a parquet footer's row count; else its size in bytes, which bounds
    a text file's rows). An unreadable file is not split (the whole-file stage words its error)."""
    if not split_rows or split_rows < 1 or options.extract.window:
        return False
    path = Path(entry.file)
    try:
        if not stat.S_ISREG(path.stat().st_mode):     # a FIFO would block the open: said whole
            return False
        with open(path, "rb") as handle:
            parquet = handle.read(4) == b"PAR1"
        if parquet:
            import pyarrow.parquet as pq

            return pq.ParquetFile(path).metadata.num_rows > split_rows
        return path.stat().st_size > split_rows
    except (OSError, ValueError):      # unreadable (pyarrow's ArrowInvalid is a ValueError): said whole
        return False


def _prepared(path: Path, options):
    """The rig file opened and mapped by the package's importer (a ``PreparedFile``) and its metadata."""
    from actuator_design.work.rigs.bench import prepare

    rig = options.rig
    prepared, metadata = prepare(path, format=rig.reader, mapping=list(rig.mapping) if rig.mapping else None,
                                 profile=rig.profile)
    return prepared[0], metadata


def _counted(item, seen: dict):
    """``item`` whose reader records in ``seen`` whether its chunks number the file's rows without gaps."""
    if item.rows is not None:
        seen.update(rows=len(item.rows), gaps=False)
        return item
    read_chunks = item.source.read_chunks

    def read(names, chunksize):
        for chunk in read_chunks(names, chunksize):
            seen["gaps"] |= chunk.start_row != seen["rows"]
            seen["rows"] += len(chunk)
            yield chunk

    seen.update(rows=0, gaps=False)
    return dataclasses.replace(item, source=dataclasses.replace(item.source, read_chunks=read))


def narrowed(values, dtypes):
    """``values`` in the first of ``dtypes`` that holds every one of them exactly, else unchanged.

    A stim channel of 0/1 (or 0/5 V) levels is held in one byte a row, trial ids in the fewest bytes
    their range needs: lossless, so trial detection sees the same values.
    """
    import numpy as np

    with np.errstate(invalid="ignore", over="ignore"):
        for dtype in dtypes:
            cast = values.astype(dtype)
            if np.array_equal(cast, values):
                return cast
    return values


def _detection_table(path: Path, options, chunk_rows: int):
    """One streaming pass: the detection columns of the whole file with the metadata in ``attrs``, its
    tidy columns, whether its table rows are its file rows, and its reader.

    Time is kept in float64 (8 bytes a row; written into one array when the parquet footer gives the
    rows, else joined at the end), stim and trial narrowed losslessly (:func:`narrowed`). The file is
    read in chunks of ``chunk_rows`` rows.
    """
    import numpy as np
    import pandas as pd

    from actuator_design.work.rigs.bench import _stream_arrays, output_columns
    from actuator_design.work.rigs.tidy import ATTRS_KEY

    item, metadata = _prepared(path, options)
    seen: dict = {}
    columns = output_columns([item])
    kept = [c for c in PLAN_COLUMNS if c in columns]
    known = item.source.header.get("num_rows") if item.source.format == "parquet" else None
    times = np.empty(known) if known and "time" in kept else None
    parts, rows = {c: [] for c in kept}, 0
    for data, start in _stream_arrays([_counted(item, seen)], chunk_rows):
        rows = start + len(data[columns[0]])
        for c in kept:
            if times is not None and c == "time":
                times[start:rows] = data[c]
            else:
                parts[c].append(narrowed(data[c], NARROW[c]) if c in NARROW else data[c])
    joined = {"time": times[:rows]} if times is not None else {}
    joined.update((c, np.concatenate(parts.pop(c))) for c in kept if c not in joined)
    table = pd.DataFrame(joined, copy=False)
    table.attrs = {ATTRS_KEY: metadata}
    return table, columns, not seen["gaps"] and seen["rows"] == len(table), item.source.format


def _validated_detection_table(path: Path, options):
    """:func:`_detection_table` in chunks of :data:`CHUNK_ROWS`; when the file has a bad value, the
    error of a read in the whole-file chunks (the first bad value of a chunk is looked for column by
    column, so the chunking decides which of two bad values is named)."""
    from actuator_design.errors import ActuatorDesignError
    from actuator_design.work.rigs.bench import DEFAULT_CHUNKSIZE

    try:
        return _detection_table(path, options, CHUNK_ROWS)
    except ActuatorDesignError:
        return _detection_table(path, options, DEFAULT_CHUNKSIZE)


def row_ranges(trials, split_rows: int) -> tuple:
    """Consecutive ``trials`` grouped into :class:`RowRange` s of at least ``split_rows`` rows each
    (the last may be shorter), never cutting a trial."""
    ranges, group = [], []
    for trial in trials:
        group.append(trial)
        if group[-1].stop - group[0].start >= split_rows:
            ranges.append(RowRange(group[0].start, group[-1].stop, tuple(group)))
            group = []
    if group:
        ranges.append(RowRange(group[0].start, group[-1].stop, tuple(group)))
    return tuple(ranges)


def plan_file(entry, options, split_rows: int, sha256: str | None = None) -> SplitPlan:
    """The plan of one file (module doc, step 1); a failure is the plan's ``error``.

    Parameters
    ----------
    entry : StudyEntry
    options : PipelineOptions
    split_rows : int
        Rows of a range (at least; a trial is never cut).
    sha256 : str, optional
        The file's digest when already known.

    Returns
    -------
    SplitPlan
    """
    from actuator_design.digest import file_sha256
    from actuator_design.work.bench_fit import extract_arguments
    from actuator_design.work.extract.points import check_request, sample_rate
    from actuator_design.work.extract.trials import find_trials

    start = time.perf_counter()
    path = Path(entry.file)
    record = new_record(entry, sha256)
    plan = None
    with recorded_failure(record, path):
        record["sha256"] = sha256 or file_sha256(path)
        table, columns, exact, reader = _validated_detection_table(path, options)
        arguments = extract_arguments(path, options)
        check_request(columns, arguments["protocol"], arguments["source"])
        trials = find_trials(table, source=arguments["source"])
        rate = sample_rate(table.attrs["actuator_design"], table["time"].to_numpy(dtype=float),
                           arguments["source"])
        plan = SplitPlan(record["sha256"], len(table), rate, tuple(trials), row_ranges(trials, split_rows), exact,
                         reader)
    if plan is None:
        plan = SplitPlan(record["sha256"], error=record["error"])
    return dataclasses.replace(plan, seconds=time.perf_counter() - start)


def _parquet_reader(path: Path, source, first: int, stop: int, decoded: list):
    """``read_chunks`` of a parquet file over only the row groups that hold rows ``[first, stop)``
    (the rows it decodes added to ``decoded[0]``)."""
    import pyarrow.parquet as pq

    from actuator_design.work.rigs.parquet import float64_values
    from actuator_design.work.rigs.source import RawChunk, row_locator

    handle = pq.ParquetFile(path)
    groups, row, group_start = [], 0, None
    for g in range(handle.metadata.num_row_groups):
        n = handle.metadata.row_group(g).num_rows
        if row < stop and row + n > first:
            groups.append(g)
            group_start = row if group_start is None else group_start
        row += n
    labels = {c.name: c.label for c in source.channels}

    def read(names, chunksize):
        start = group_start or 0
        try:
            for batch in handle.iter_batches(batch_size=chunksize, row_groups=groups,
                                             columns=[labels[n] for n in names]):
                decoded[0] += batch.num_rows
                yield RawChunk({n: float64_values(batch.column(labels[n])) for n in names}, start,
                               row_locator(start))
                start += batch.num_rows
        except Exception as exc:  # noqa: BLE001 - damaged pages surface while decoding
            raise InputFileError(f"parquet data cannot be read ({type(exc).__name__}); the file is damaged",
                                 source=path) from None

    return read


def _ranged(item, path: Path, first: int, stop: int, decoded: list):
    """``item`` whose reader gives only file rows ``[first, stop)``."""
    from actuator_design.work.rigs.source import RawChunk

    if item.rows is not None:                   # a small text file, read whole when it was opened
        def read_chunks(names, chunksize):
            return iter([item.rows])
    elif item.source.format == "parquet":
        read_chunks = _parquet_reader(path, item.source, first, stop, decoded)
    else:
        read_chunks = item.source.read_chunks

    def read(names, chunksize):
        for chunk in read_chunks(names, chunksize):
            if item.source.format != "parquet":
                decoded[0] += len(chunk)
            a, b = max(first - chunk.start_row, 0), min(stop - chunk.start_row, len(chunk))
            if b > a:
                yield RawChunk({k: v[a:b] for k, v in chunk.data.items()}, chunk.start_row + a,
                               (lambda base, shift: (lambda i: base(shift + i)))(chunk.locate, a))
            if chunk.start_row + len(chunk) >= stop:
                return

    source = dataclasses.replace(item.source, read_chunks=read)
    return dataclasses.replace(item, source=source, rows=None)


def _range_tables(path: Path, options, plan: SplitPlan, ranges, decoded: list):
    """``(row_range, table)`` of each of the consecutive ``ranges``, the file streamed once from the first
    one's first row: at most one range's rows and one chunk are held. Each table's metadata carries the
    whole file's sample rate."""
    import numpy as np
    import pandas as pd

    from actuator_design.work.rigs.bench import _stream_arrays, output_columns
    from actuator_design.work.rigs.tidy import ATTRS_KEY

    item, metadata = _prepared(path, options)
    columns = output_columns([item])
    ranged = _ranged(item, path, ranges[0].first, ranges[-1].stop, decoded)
    chunk_rows = max(1, min(CHUNK_ROWS, max(r.stop - r.first for r in ranges)))
    waiting, held, at = list(ranges), [], ranges[0].first      # held: chunks of rows from row ``at``
    for data, _ in _stream_arrays([ranged], chunk_rows):
        held.append(data)
        end = at + sum(len(d[columns[0]]) for d in held)
        if end < waiting[0].stop:
            continue
        rows = {c: np.concatenate([d[c] for d in held]) for c in columns}
        while waiting and waiting[0].stop <= end:
            row_range = waiting.pop(0)
            table = pd.DataFrame({c: rows[c][row_range.first - at:row_range.stop - at].copy() for c in columns},
                                 copy=False)
            table.attrs = {ATTRS_KEY: dict(metadata, sample_rate_hz=plan.rate_hz)}
            yield row_range, table
        held = [{c: v[row_range.stop - at:] for c, v in rows.items()}]
        at = row_range.stop
        if not waiting:
            return


def _range_part(row_range: RowRange, table, arguments: dict, decoded: int) -> RangePart:
    """The points of the trials of ``row_range`` from ``table`` (its rows), by the package's per-trial code."""
    from actuator_design.work.extract.points import extract_trials, protocol_fallback

    shift = row_range.first
    trials = [dataclasses.replace(t, start=t.start - shift, stop=t.stop - shift,
                                  active_start=t.active_start - shift, active_stop=t.active_stop - shift)
              for t in row_range.trials]
    fallback = protocol_fallback(table.attrs["actuator_design"], arguments["profile_protocol"])
    iso, others, skipped = extract_trials(table, trials, [], arguments["protocol"], fallback,
                                          arguments["settings"], arguments["source"])
    return RangePart(row_range.first, row_range.stop, len(table), decoded, tuple(iso), tuple(others),
                     tuple(skipped))


def extract_ranges(entry, options, plan: SplitPlan, start: int, stop: int) -> list:
    """The partial results of the plan's ranges ``start`` to ``stop - 1`` (module doc, step 2), read in
    one pass, one range at a time; a failure is the ``error`` of the last part (the ranges after it are
    left out: the reduce words the first error in trial order).

    Parameters
    ----------
    entry : StudyEntry
    options : PipelineOptions
    plan : SplitPlan
    start, stop : int
        Indices into ``plan.ranges``.

    Returns
    -------
    list of RangePart
        Each part's ``rows_decoded`` counts the rows decoded until its range was complete.
    """
    from actuator_design.work.bench_fit import extract_arguments

    path = Path(entry.file)
    ranges = plan.ranges[start:stop]
    record, decoded, parts = new_record(entry), [0], []
    clock = time.perf_counter()
    with recorded_failure(record, path):
        arguments = extract_arguments(path, options)
        for row_range, table in _range_tables(path, options, plan, ranges, decoded):
            part = _range_part(row_range, table, arguments, decoded[0])
            parts.append(dataclasses.replace(part, seconds=time.perf_counter() - clock))
            clock = time.perf_counter()
    if record["status"] == "failed":
        row_range = ranges[len(parts)]
        parts.append(RangePart(row_range.first, row_range.stop, rows_decoded=decoded[0], error=record["error"],
                               seconds=time.perf_counter() - clock))
    return parts


def reduce_record(entry, options, plan: SplitPlan, parts) -> dict:
    """The record of the file from its plan and its ranges' parts in range order (module doc, step 3);
    ``seconds`` is the sum of the tasks' seconds."""
    from actuator_design.work.bench_fit import extract_arguments
    from actuator_design.work.extract.points import reduce_trials

    start = time.perf_counter()
    path = Path(entry.file)
    record = new_record(entry, plan.sha256)
    failed = plan.error or next((p.error for p in parts if p.error), None)
    if failed:
        fail(record, failed)
    else:
        arguments = extract_arguments(path, options)
        with recorded_failure(record, path):
            found = reduce_trials(list(plan.trials), [p for part in parts for p in part.iso],
                                  [p for part in parts for p in part.others],
                                  [s for part in parts for s in part.skipped], arguments["settings"],
                                  arguments["source"])
            fill(record, found, path)
    record["seconds"] = plan.seconds + sum(p.seconds for p in parts) + time.perf_counter() - start
    return record


def split_entry(entry, options, split_rows: int, sha256: str | None = None) -> dict:
    """The record of one file by plan, ranges and reduce in this process, one range in memory at a
    time (a file whose table rows are not its file rows is extracted whole)."""
    from actuator_design.work.study.records import extract_entry

    plan = plan_file(entry, options, split_rows, sha256)
    if plan.error is None and not plan.exact:
        return extract_entry(entry, options, plan.sha256)
    parts = [] if plan.error else extract_ranges(entry, options, plan, 0, len(plan.ranges))
    return reduce_record(entry, options, plan, parts)


def study_record(entry, options, split_rows: int | None, sha256: str | None = None) -> dict:
    """The record of one recording in this process: split (:func:`split_entry`) when :func:`splits`
    says so, else whole (:func:`~actuator_design.work.study.records.extract_entry`)."""
    from actuator_design.work.study.records import extract_entry

    if splits(entry, options, split_rows):
        return split_entry(entry, options, split_rows, sha256)
    return extract_entry(entry, options, sha256)


__all__ = ["CHUNK_ROWS", "NARROW", "PLAN_COLUMNS", "RangePart", "RowRange", "SPLIT_ROWS", "SplitPlan",
           "extract_ranges", "narrowed", "plan_file", "reduce_record", "row_ranges", "split_entry", "splits",
           "study_record"]
