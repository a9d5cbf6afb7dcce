"""What every rig reader hands on: the probed file, its channels, its metadata and its raw chunks.

A reader turns a file into a :class:`RigSource`: the channels (name, unit as written, column position),
the rig's own header fields, calibration and protocol, the declared sample rate, and a function that
streams the chosen channels as :class:`RawChunk` objects of float64 arrays in the channel's own units.
Mapping to tidy columns and conversion to SI happen afterwards (:mod:`.mapping`), the same for all
readers. :func:`probe_file` reads the file once to decide its text encoding; the SHA-256 recorded as
provenance is computed on first use (a fit of a table never needs it), once per file and version in a
process (:func:`actuator_design.digest.file_sha256`), however many places record it.
"""

from __future__ import annotations

import codecs
import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from actuator_design.digest import file_sha256
from actuator_design.errors import InputFileError
from actuator_design.inputs import checked_input

HEAD_BYTES = 256 * 1024
_BLOCK = 4 * 1024 * 1024
_CP1252_UNDEFINED = (b"\x81", b"\x8d", b"\x8f", b"\x90", b"\x9d")
_LINE_BREAK = re.compile(r"\r\n|\r|\n")


@dataclass(frozen=True)
class FileProbe:
    """Facts about an input file gathered in one read, before any reader runs.

    Attributes
    ----------
    path : pathlib.Path
    size : int
        Size in bytes.
    head : bytes
        The first :data:`HEAD_BYTES` bytes.
    encoding : str or None
        ``"utf-8-sig"``, ``"utf-8"`` or ``"cp1252"`` for text; ``None`` when the file holds NUL bytes
        or decodes in neither encoding (binary data).
    known_sha256 : str or None
        The file's SHA-256 when the caller has it already (a study hashes every file before loading
        it); :attr:`sha256` then does not read the file again.
    """

    path: Path
    size: int
    head: bytes
    encoding: str | None
    known_sha256: str | None = None

    @cached_property
    def sha256(self) -> str:
        """Hex digest of the whole file (provenance): :attr:`known_sha256`, or read on first use.

        Raises
        ------
        InputFileError
            The file can no longer be read.
        """
        if self.known_sha256 is not None:
            return self.known_sha256
        try:
            return file_sha256(self.path)
        except OSError as exc:
            raise InputFileError(f"cannot read the file ({exc.strerror}); check its permissions",
                                 source=self.path) from None

    @cached_property
    def table_head(self):
        """The head read as a table (:class:`.textparse.TableHead`), analyzed once per probe: format
        detection and the text readers share it.

        Raises
        ------
        InputFileError
            The head is no table (see :func:`.textparse.analyze_rows`).
        """
        from actuator_design.work.rigs.textparse import table_head

        return table_head(self)

    @property
    def complete(self) -> bool:
        """True when :attr:`head` is the whole file."""
        return len(self.head) >= self.size

    def head_text(self) -> str:
        """The head decoded with :attr:`encoding` (undecodable tail bytes of a cut head dropped)."""
        if self.encoding is None:
            raise InputFileError("file holds binary data, not text in UTF-8 or cp1252; export the rig data "
                                 "as UTF-8 CSV, or give --reader for a binary format", source=self.path)
        return self.head.decode(self.encoding, errors="ignore" if not self.complete else "strict")

    def head_lines(self, limit: int | None = None) -> list[str]:
        """Complete lines of the head, without line endings (a line cut by the head limit is dropped).

        Lines break at ``\\n``, ``\\r\\n`` and ``\\r`` only, as pandas counts them, so line numbers agree.
        With ``limit``, at most the first ``limit`` lines (the rest of the head is not split).
        """
        text = self.head_text()
        if "\r" in text:
            pieces = _LINE_BREAK.split(text, maxsplit=limit or 0)
        else:                                   # the same pieces, without the regex engine
            pieces = text.split("\n", limit or -1)
        if limit is not None and len(pieces) > limit:
            return pieces[:limit]               # each of these ended in a line break
        lines = pieces
        if lines and lines[-1] == "":
            lines = lines[:-1]
        if not self.complete and lines:
            lines = lines[:-1]
        return lines


def probe_file(path, *, sha256: str | None = None) -> FileProbe:
    """Read ``path`` once: size, head and text encoding (the SHA-256 follows on first use).

    Parameters
    ----------
    path : path-like
    sha256 : str, optional
        The file's SHA-256 hex digest, when the caller has it (see :attr:`FileProbe.known_sha256`).

    Returns
    -------
    FileProbe

    Raises
    ------
    InputFileError
        The file is missing, not a regular file (a directory, FIFO, device; see
        :func:`actuator_design.inputs.checked_input`), unreadable or empty.
    """
    path = checked_input(path, "rig")
    utf8 = codecs.getincrementaldecoder("utf-8")()
    decodable = {"utf-8": True, "cp1252": True}
    has_nul = False
    head = b""
    size = 0
    try:
        with open(path, "rb") as handle:
            while block := handle.read(_BLOCK):
                if not head:
                    head = block[:HEAD_BYTES]
                size += len(block)
                has_nul = has_nul or b"\x00" in block
                if has_nul:              # binary: no encoding whatever follows; only the size is left
                    size = os.fstat(handle.fileno()).st_size
                    break
                # An ASCII block decodes in both encodings: only a pending UTF-8 sequence needs the decoder.
                ascii_block = block.isascii()
                if decodable["utf-8"] and not has_nul and not (ascii_block and not utf8.getstate()[0]):
                    try:
                        utf8.decode(block)
                    except UnicodeDecodeError:
                        decodable["utf-8"] = False
                if decodable["cp1252"] and not ascii_block \
                        and any(byte in block for byte in _CP1252_UNDEFINED):
                    decodable["cp1252"] = False
        try:
            utf8.decode(b"", final=True)
        except UnicodeDecodeError:
            decodable["utf-8"] = False
    except OSError as exc:
        raise InputFileError(f"cannot read the file ({exc.strerror}); check its permissions",
                             source=path) from None
    if size == 0:
        raise InputFileError("file is empty; export the rig data again", source=path)
    encoding = None
    if not has_nul and decodable["utf-8"]:
        encoding = "utf-8-sig" if head.startswith(codecs.BOM_UTF8) else "utf-8"
    elif not has_nul and decodable["cp1252"]:
        encoding = "cp1252"
    return FileProbe(path=path, size=size, head=head, encoding=encoding, known_sha256=sha256)


@dataclass(frozen=True)
class Channel:
    """One column (channel) of a rig file.

    Attributes
    ----------
    name : str
        Name a mapping refers to (``"AI0"``, ``"Load"``, ``"length"``): the header without its unit.
    unit : str or None
        Unit as written in the file (``"mm"``), or ``None`` when the file gives none.
    label : str
        The header exactly as in the file (``"Load (N)"``).
    position : int
        1-based column number, for messages.
    kind : str
        ``"input"`` (measured), ``"output"`` (command signal), ``"index"`` (sample counter) or
        ``"other"``; default mapping prefers inputs.
    """

    name: str
    unit: str | None
    label: str
    position: int
    kind: str = "input"


@dataclass
class RawChunk:
    """A block of consecutive rows of the chosen channels, as float64 arrays in channel units.

    Attributes
    ----------
    data : dict of str to numpy.ndarray
        Channel name to values (NaN for empty cells).
    start_row : int
        0-based index of the first row within the file's data rows.
    locate : callable
        Maps a row index within this chunk to a place in the file, e.g. ``"line 27"`` or ``"row 5"``.
    """

    data: dict[str, np.ndarray]
    start_row: int
    locate: Callable[[int], str]

    def __len__(self) -> int:
        return len(next(iter(self.data.values()))) if self.data else 0


def prefetch(items: Iterator, depth: int = 1) -> Iterator:
    """Yield the items of ``items``, producing up to ``depth`` ahead in a background thread.

    For readers whose work (pyarrow parsing and decoding) releases the GIL: the next block is read
    while the caller validates and reduces the current one. An exception raised by ``items`` is
    re-raised here, in order; closing this generator early stops the thread at its next item.
    """
    import queue
    import threading

    slots: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()
    done = object()

    def put(entry) -> bool:
        while not stop.is_set():
            try:
                slots.put(entry, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        try:
            for item in items:
                if not put((item, None)):
                    return
        except BaseException as exc:  # handed to the consumer, raised there
            put((None, exc))
            return
        put((done, None))

    thread = threading.Thread(target=produce, name="actuator-design-prefetch", daemon=True)
    thread.start()
    try:
        while True:
            item, exc = slots.get()
            if exc is not None:
                raise exc
            if item is done:
                return
            yield item
    finally:
        stop.set()
        thread.join()


def line_locator(first_line: int, start_row: int) -> Callable[[int], str]:
    """Locator for text files whose data rows are consecutive lines starting at ``first_line``."""
    return lambda i: f"line {first_line + start_row + i}"


def row_locator(start_row: int, *, first: int = 1, prefix: str = "row") -> Callable[[int], str]:
    """Locator for binary formats: ``"row N"`` counting data rows from ``first``."""
    return lambda i: f"{prefix} {first + start_row + i}"


@dataclass
class RigSource:
    """A rig file opened by a reader, before mapping.

    Attributes
    ----------
    probe : FileProbe
    format : str
        Reader name (``"aurora_ddf"``, ``"csv_generic"``, ...).
    reader_version : str
    channels : list of Channel
    header : dict
        The rig's own header fields, JSON-ready.
    calibration : dict or None
        Per-channel calibration as applied by the reader (Aurora: units, scale, offset, TADs).
    protocol : list of dict
        Protocol steps (Aurora protocol array), empty when the format has none.
    sample_rate_hz : float or None
        Sample rate declared by the file.
    start_time_s : float
        Time of the first sample [s] declared by the file (TDMS ``wf_start_offset``); added to a time
        axis derived from the row index. 0 when the file declares none.
    sample_index : str or None
        Channel holding the sample number (Aurora ``Sample``); time = sample / rate.
    stored_metadata : dict or None
        Metadata of a tidy table written by this package (CSV comment line or parquet metadata).
    notes : list of str
        What the reader did beyond a plain read (e.g. a dropped end-of-record row).
    read_chunks : callable
        ``read_chunks(names, chunksize)`` yields :class:`RawChunk` objects with the named channels.
    """

    probe: FileProbe
    format: str
    reader_version: str
    channels: list[Channel]
    header: dict
    read_chunks: Callable[[list[str], int], Iterator[RawChunk]]
    calibration: dict | None = None
    protocol: list[dict] = field(default_factory=list)
    sample_rate_hz: float | None = None
    start_time_s: float = 0.0
    sample_index: str | None = None
    stored_metadata: dict | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def path(self) -> Path:
        return self.probe.path

    def channel(self, name: str) -> Channel | None:
        """The channel called ``name`` (exact match first, then case-insensitive), or ``None``."""
        for channel in self.channels:
            if channel.name == name:
                return channel
        folded = [c for c in self.channels if c.name.casefold() == name.casefold()]
        return folded[0] if len(folded) == 1 else None
