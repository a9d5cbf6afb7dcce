"""Reader for delimited text tables: generic rig CSV exports and this package's own tidy tables.

Handles, all detected from the content:

- headers with units, ``length [mm]``, ``length (mm)`` or ``length / mm``, or a separate units row;
- comment (``#``) or parameter lines before the header, kept as header fields;
- ``,``, ``;``, tab or ``|`` separators, decimal commas (``1,5``) with ``;``, quoted thousands
  separators (``"1,234.5"``);
- UTF-8 with or without BOM, and cp1252.

Plain numeric tables (decimal point, one line per row) are parsed by pyarrow in blocks
(:mod:`.arrow_csv`); any other layout, and any block that is not plain, by pandas
(:func:`.textparse.read_delimited_chunks`), with the same rows, values and messages.

A tidy table written by :func:`actuator_design.work.rigs.save_bench` carries its metadata as JSON on a
first line ``# actuator_design: {...}``; it is restored on reading.
"""

from __future__ import annotations

import json
from typing import Iterator

from actuator_design.errors import InputFileError
from actuator_design.work.rigs import arrow_csv, textparse
from actuator_design.work.rigs.source import FileProbe, RawChunk, RigSource

READER = "csv_generic"
READER_VERSION = "1"
METADATA_PREFIX = "# actuator_design:"


def sniff(probe: FileProbe) -> bool:
    """True for any text file (the fallback reader)."""
    return probe.encoding is not None


def _stored_metadata(lines: list[str], source) -> dict | None:
    for line in lines[:5]:
        if line.startswith(METADATA_PREFIX):
            try:
                value = json.loads(line[len(METADATA_PREFIX):])
            except json.JSONDecodeError:
                raise InputFileError("the '# actuator_design:' metadata line is not valid JSON; remove the "
                                     "line or re-export the tidy table", source=source,
                                     where="line 1") from None
            return value if isinstance(value, dict) else None
    return None


def parse_preamble(preamble: list[list[str]]) -> dict:
    """Header fields from the rows before the names row.

    ``# key: value``, ``key = value``, ``key;value;unit`` and ``"key","value","unit"`` rows become
    ``{"key": "value unit"}``; other non-empty rows are kept under ``"comments"``.
    """
    header: dict = {}
    comments = []
    for row in preamble:
        cells = [c.strip() for c in row]
        if cells and cells[0].startswith(METADATA_PREFIX.split(":")[0] + ":"):
            continue
        if cells and cells[0].startswith("#"):
            cells[0] = cells[0].lstrip("#").strip()
        cells = [c for c in cells if c]
        if not cells:
            continue
        if len(cells) == 1:
            text = cells[0]
            for mark in (":", "="):
                if mark in text:
                    key, value = text.split(mark, 1)
                    header[key.strip()] = value.strip()
                    break
            else:
                comments.append(text)
            continue
        header[cells[0].rstrip(":=").strip()] = " ".join(cells[1:])
    if comments:
        header["comments"] = comments
    return header


def open_table(probe: FileProbe, *, reader: str, reader_version: str) -> RigSource:
    """Open a delimited text table: layout, channels, header fields, and a chunk reader.

    Parameters
    ----------
    probe : FileProbe
    reader, reader_version : str
        Name and version recorded in the metadata (shared by the Bluehill reader).

    Returns
    -------
    RigSource

    Raises
    ------
    InputFileError
        Binary content, no header, a header without data, duplicate column names.
    """
    source = probe.path
    if probe.encoding is None:
        raise InputFileError("file holds binary data, not a text table; give --reader xlsx, tdms or "
                             "parquet if it is one of those, or export the data as CSV", source=source)
    stored = _stored_metadata(probe.head_lines(5), source)
    layout = probe.table_head.layout
    delimiter = layout.delimiter
    channels = textparse.make_channels(layout, source=source, line=f"line {layout.names_index + 1}")
    header = parse_preamble(layout.preamble)
    first_data_line = layout.data_index + 1

    offset = arrow_csv.data_offset(probe.head, first_data_line, delimiter=delimiter, decimal=layout.decimal,
                                   thousands=layout.thousands)

    def generic_chunks(names: list[str], chunksize: int, first_line: int) -> Iterator[RawChunk]:
        return textparse.read_delimited_chunks(
            source, encoding=probe.encoding, layout=layout, channels=channels, names=list(names),
            chunksize=chunksize, first_data_line=first_line, source=source)

    def read_chunks(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        if offset is None:
            return generic_chunks(names, chunksize, first_data_line)
        return arrow_csv.read_plain_chunks(
            source, offset=offset, delimiter=delimiter, channels=channels, names=list(names),
            chunksize=chunksize, first_data_line=first_data_line,
            fallback=lambda row: generic_chunks(names, chunksize, first_data_line + row))

    header_info = {"delimiter": delimiter, "decimal": layout.decimal, "thousands": layout.thousands,
                   "encoding": probe.encoding, "header_line": layout.names_index + 1,
                   "units_line": None if layout.units_index is None else layout.units_index + 1}
    return RigSource(probe=probe, format=reader, reader_version=reader_version, channels=channels,
                     header={**header, "table": header_info}, read_chunks=read_chunks,
                     stored_metadata=stored)


def open_source(probe: FileProbe) -> RigSource:
    """Open a generic delimited text table (see :func:`open_table`)."""
    return open_table(probe, reader=READER, reader_version=READER_VERSION)
