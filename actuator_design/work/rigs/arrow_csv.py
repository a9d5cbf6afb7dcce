"""Fast path for plain numeric delimited tables: pyarrow's multithreaded CSV parser on byte blocks.

The generic reader (:func:`.textparse.read_delimited_chunks`, pandas' C engine) handles every layout
the rigs export. Most large tables, though, are plain: one line per row, ``\\n`` or ``\\r\\n`` line
ends, a decimal point and no thousands separator. Those are parsed here, block by block
(:data:`BLOCK_BYTES` of text cut at a line end, so memory stays bounded), with pyarrow using every core.

A block is accepted only when it is unremarkable: pyarrow parses it without complaint, it gives one
row per line, and every value read is finite. Anything else (an empty or non-numeric cell, NaN or
inf, a row with too many or too few cells, a blank line, a quoted line break) hands the rest of the
file, from the first row not yet delivered, to the generic reader, which then produces exactly the
rows, values and one-line error messages it always does. Chunks have exactly ``chunksize`` rows (the
last one fewer), as from the generic reader.
"""

from __future__ import annotations

import os

from collections import deque
from typing import Callable, Iterator, Sequence

import numpy as np

from actuator_design.work.rigs.source import Channel, RawChunk, line_locator, prefetch

#: Text per parsed block [bytes]: large enough for pyarrow's threads, small enough to bound memory.
BLOCK_BYTES = 16 * 1024 * 1024


def data_offset(head: bytes, first_data_line: int, *, delimiter: str, decimal: str,
                thousands: str | None) -> int | None:
    """Byte offset of the first data row when the fast path applies to the table, else ``None``.

    Parameters
    ----------
    head : bytes
        The first bytes of the file (:attr:`~.source.FileProbe.head`).
    first_data_line : int
        1-based line number of the first data row.
    delimiter, decimal, thousands
        The table's separators (see :class:`~.textparse.TableLayout`).

    Returns
    -------
    int or None
        ``None`` for decimal commas, thousands separators, multi-character delimiters or line ends
        other than ``\\n`` and ``\\r\\n`` in the head: those tables take the generic reader.
    """
    if decimal != "." or thousands is not None or len(delimiter) != 1 or delimiter == '"':
        return None
    if b"\r" in head and head.count(b"\r") != head.count(b"\r\n"):       # a \r that ends a line alone
        return None
    offset = 0
    for _ in range(first_data_line - 1):
        offset = head.find(b"\n", offset) + 1
        if offset == 0:
            return None
    return offset


class _Fallback(Exception):
    """The block is not plain; the generic reader takes over."""


def _parse_block(block: memoryview, *, delimiter: str, width: int, wanted: Sequence[Channel],
                 final: bool) -> tuple[dict[str, list[np.ndarray]], int]:
    """Parse one block of whole lines into per-channel pieces (pyarrow's own chunks, not copied) and
    its row count; raise :class:`_Fallback` unless the block is plain (module doc)."""
    import pyarrow as pa
    from pyarrow import csv

    from actuator_design.work.rigs.parquet import float64_values

    names = [f"c{k}" for k in range(width)]
    include = list(dict.fromkeys(f"c{c.position - 1}" for c in wanted))
    try:
        table = csv.read_csv(
            pa.py_buffer(block),
            read_options=csv.ReadOptions(column_names=names, use_threads=True),
            parse_options=csv.ParseOptions(delimiter=delimiter, quote_char='"', double_quote=True,
                                           newlines_in_values=False, ignore_empty_lines=False),
            convert_options=csv.ConvertOptions(column_types={n: pa.float64() for n in include},
                                               include_columns=include, null_values=[""],
                                               strings_can_be_null=False))
    except (pa.ArrowException, ValueError, OSError):
        raise _Fallback from None
    # One row per line, unless a quoted cell holds a line break (a blank line gives a row of NaN).
    if block.obj.find(b'"', 0, len(block)) >= 0:          # blocks are views from the buffer's start
        lines = block.obj.count(b"\n", 0, len(block))
        if final and len(block) and block[-1:] != b"\n":
            lines += 1
        if table.num_rows != lines:
            raise _Fallback
    pieces = {}
    for channel in wanted:
        pieces[channel.name] = [float64_values(part) for part in table.column(f"c{channel.position - 1}").chunks]
        if not all(np.isfinite(piece).all() for piece in pieces[channel.name]):
            raise _Fallback
    return pieces, table.num_rows


def _block_bytes(handle, start: int) -> int:
    """Block size for the text from byte ``start``: :data:`BLOCK_BYTES`, or less for a smaller file
    (whose whole text then is one block, with no 32 MB buffer to allocate)."""
    return max(1, min(BLOCK_BYTES, os.fstat(handle.fileno()).st_size - start + 1))


def _blocks(handle, start: int) -> Iterator[tuple[memoryview, bool]]:
    """Blocks of whole lines from byte ``start``: ``(text, is_last)``, each a view of one reused
    buffer, valid until the next block is asked for; raise :class:`_Fallback` on a line longer than a
    block."""
    handle.seek(start)
    block = _block_bytes(handle, start)
    buffer = bytearray(2 * block)
    view = memoryview(buffer)
    filled = 0
    while True:
        got = handle.readinto(view[filled:filled + block])
        end = filled + got
        if not got:
            if end:
                yield view[:end], True
            return
        cut = buffer.rfind(b"\n", 0, end) + 1
        if cut == 0:
            if end > block:
                raise _Fallback
            filled = end
            continue
        yield view[:cut], False
        filled = end - cut
        buffer[:filled] = buffer[cut:end]


class _PendingRows:
    """Rows parsed but not yet delivered, as per-channel pieces; taken out ``size`` rows at a time."""

    def __init__(self):
        self.pieces: deque[dict[str, np.ndarray]] = deque()
        self.count = 0

    def add(self, pieces: dict[str, list[np.ndarray]]) -> None:
        for k in range(len(next(iter(pieces.values())))):
            piece = {name: parts[k] for name, parts in pieces.items()}
            rows = len(next(iter(piece.values())))
            if rows:
                self.pieces.append(piece)
                self.count += rows

    def take(self, size: int) -> dict[str, np.ndarray]:
        """The next ``size`` rows (a view when one piece holds them, else one copy)."""
        parts, need = [], size
        while need:
            piece = self.pieces[0]
            rows = len(next(iter(piece.values())))
            if rows <= need:
                parts.append(self.pieces.popleft())
                need -= rows
            else:
                parts.append({name: values[:need] for name, values in piece.items()})
                self.pieces[0] = {name: values[need:] for name, values in piece.items()}
                need = 0
        self.count -= size
        if len(parts) == 1:
            return parts[0]
        return {name: np.concatenate([part[name] for part in parts]) for name in parts[0]}


def read_plain_chunks(path, *, offset: int, delimiter: str, channels: Sequence[Channel], names: Sequence[str],
                      chunksize: int, first_data_line: int,
                      fallback: Callable[[int], Iterator[RawChunk]]) -> Iterator[RawChunk]:
    """Stream the data rows of a plain table (see :func:`data_offset`) as float64 channel arrays.

    Parameters
    ----------
    path : path-like
    offset : int
        Byte offset of the first data row.
    delimiter : str
    channels : sequence of Channel
        All channels of the table (their number is the row width).
    names : sequence of str
        Names of the channels to read.
    chunksize : int
        Rows per chunk.
    first_data_line : int
        1-based line number of the first data row (for messages).
    fallback : callable
        ``fallback(row)`` streams the rows from data row ``row`` on with the generic reader (its
        chunks numbered from that row); it takes over when a block is not plain.

    Yields
    ------
    RawChunk
    """
    by_name = {c.name: c for c in channels}
    wanted = [by_name[n] for n in names]
    delivered = 0
    pending = _PendingRows()

    def parsed(handle):
        for block, final in _blocks(handle, offset):
            yield _parse_block(block, delimiter=delimiter, width=len(channels), wanted=wanted, final=final)

    with open(path, "rb") as handle:
        # The next block is parsed in a thread while this one is used; one block needs no thread.
        several = _block_bytes(handle, offset) == BLOCK_BYTES
        blocks = prefetch(parsed(handle)) if several else parsed(handle)
        try:
            for pieces, _ in blocks:
                pending.add(pieces)
                while pending.count >= chunksize:
                    yield RawChunk(pending.take(chunksize), delivered, line_locator(first_data_line, delivered))
                    delivered += chunksize
        except _Fallback:
            pass
        else:
            if pending.count:
                rows = pending.count
                yield RawChunk(pending.take(rows), delivered, line_locator(first_data_line, delivered))
            return
        finally:
            blocks.close()
    for chunk in fallback(delivered):
        yield RawChunk(chunk.data, chunk.start_row + delivered, chunk.locate)
