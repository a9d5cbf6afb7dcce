"""Reader for Excel workbooks (``.xlsx``), one worksheet (the first, or one named), streamed with openpyxl.

The sheet has the same shape as a rig CSV export (see :mod:`.csv_generic`): optional parameter rows,
a names row (units as ``length [mm]`` or in a units row), then data. Numeric cells are used as stored;
text cells holding numbers (``"1,5"``) are converted with the separators detected for the sheet.
Places in messages are sheet rows (``row 7``) as Excel numbers them. Testing software often writes one
sheet per specimen; ``--sheet NAME`` (or ``sheet`` in a rig profile) chooses one, and a workbook with
several sheets read without a choice says so in a note.
"""

from __future__ import annotations

import datetime as _dt
from typing import Iterator

import numpy as np

from actuator_design.errors import InputFileError
from actuator_design.work.rigs import csv_generic, textparse
from actuator_design.work.rigs.source import FileProbe, RawChunk, RigSource

READER = "xlsx"
READER_VERSION = "1"
_HEAD_ROWS = 400


def sniff(probe: FileProbe) -> bool:
    """True for a zip archive holding ``xl/workbook.xml``."""
    if not probe.head.startswith(b"PK\x03\x04"):
        return False
    import zipfile

    try:
        with zipfile.ZipFile(probe.path) as archive:
            return "xl/workbook.xml" in archive.namelist()
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        return False


def _cell_text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, (int, float)):
        return repr(float(value))
    if isinstance(value, (_dt.datetime, _dt.date, _dt.time)):
        return value.isoformat()
    return str(value)


#: Largest uncompressed size [bytes] of a workbook, and of any part other than a worksheet
#: (shared strings, styles: openpyxl holds those in memory; worksheets stream).
MAX_UNCOMPRESSED = 1024 * 1024 * 1024
MAX_PART = 64 * 1024 * 1024


def _check_uncompressed_size(path) -> None:
    """Refuse a zip bomb before openpyxl inflates it: the sizes the archive declares bound what
    :mod:`zipfile` will decompress.

    Raises
    ------
    InputFileError
        The workbook, or one of its non-worksheet parts, is larger than the limits uncompressed.
    """
    import zipfile

    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise InputFileError(f"not a readable xlsx workbook ({type(exc).__name__}); open and re-save it in "
                             "Excel, or export the sheet as CSV", source=path) from None
    total = sum(info.file_size for info in infos)
    big = [i for i in infos if i.file_size > MAX_PART and not i.filename.startswith("xl/worksheets/")]
    if total > MAX_UNCOMPRESSED or big:
        part = f" (its part {big[0].filename} alone {big[0].file_size / 2**20:.0f} MiB)" if big else ""
        raise InputFileError(f"workbook unpacks to {total / 2**20:.0f} MiB{part}, more than a rig export "
                             f"needs (at most {MAX_UNCOMPRESSED // 2**20} MiB, {MAX_PART // 2**20} MiB per "
                             "part besides the sheets); export the sheet as CSV", source=path)


def _open_sheet(path, name: str | None = None):
    """The workbook (read-only), the worksheet ``name`` (the first when None) and all sheet names."""
    import openpyxl

    _check_uncompressed_size(path)
    try:
        workbook = openpyxl.load_workbook(path, read_only=True, data_only=True)
        names = list(workbook.sheetnames)
        sheet = workbook.worksheets[0] if name is None or not names else None
        if name is not None and name in names:
            sheet = workbook[name]
    except Exception as exc:  # openpyxl raises zip, XML and key errors alike for broken files
        raise InputFileError(f"not a readable xlsx workbook ({type(exc).__name__}); open and re-save it in "
                             "Excel, or export the sheet as CSV", source=path) from None
    if sheet is None:
        workbook.close()
        listed = ", ".join(f"'{n}'" for n in names)
        raise InputFileError(f"no worksheet named '{name}'; the workbook has {listed}: pass one of them "
                             "to --sheet", source=path)
    return workbook, sheet, names


def open_source(probe: FileProbe, sheet: str | None = None) -> RigSource:
    """Open one worksheet of an xlsx workbook.

    Parameters
    ----------
    probe : FileProbe
    sheet : str, optional
        Name of the worksheet; the first when omitted.

    Returns
    -------
    RigSource

    Raises
    ------
    InputFileError
        Not a workbook, no such sheet, an empty sheet, no header, no data, duplicate column names.
    """
    source = probe.path
    workbook, ws, sheet_names = _open_sheet(source, sheet)
    try:
        head = []
        for row in ws.iter_rows(max_row=_HEAD_ROWS, values_only=True):
            head.append([_cell_text(v) for v in row])
        complete = len(head) < _HEAD_ROWS
        sheet_name = ws.title
    except InputFileError:
        raise
    except Exception as exc:  # broken sheet XML surfaces only while iterating
        raise InputFileError(f"worksheet cannot be read ({type(exc).__name__}); re-save the workbook",
                             source=source) from None
    finally:
        workbook.close()
    while head and not any(c.strip() for c in head[-1]):
        head.pop()
    if not head:
        raise InputFileError(f"worksheet '{sheet_name}' is empty; "
                             + ("choose the sheet with the data with --sheet" if len(sheet_names) > 1
                                else "put the data on the sheet"), source=source)
    try:
        layout = textparse.analyze_rows(head, source=source, complete=complete, delimiter="\t",
                                        line_of=lambda i: f"row {i + 1}")
        channels = textparse.make_channels(layout, source=source, line=f"row {layout.names_index + 1}")
    except InputFileError as exc:
        if sheet is not None or len(sheet_names) < 2:
            raise
        others = ", ".join(f"'{n}'" for n in sheet_names[1:])
        raise InputFileError(f"{exc.message}; if the data is on another worksheet ({others}), choose it "
                             "with --sheet", source=source, where=f"sheet '{sheet_name}', {exc.where}"
                             if exc.where else f"sheet '{sheet_name}'") from None
    header = csv_generic.parse_preamble(layout.preamble)
    header["sheet"] = sheet_name
    notes = []
    if sheet is None and len(sheet_names) > 1:
        others = ", ".join(f"'{n}'" for n in sheet_names[1:])
        notes.append(f"the workbook has {len(sheet_names)} worksheets; read the first, '{sheet_name}' "
                     f"(others: {others}; choose one with --sheet)")
    first_row = layout.data_index + 1

    def read_chunks(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        by_name = {c.name: c for c in channels}
        wanted = [by_name[n] for n in names]
        book, data_sheet, _ = _open_sheet(source, sheet_name)
        try:
            buffer: list[tuple] = []
            start = 0
            for row in data_sheet.iter_rows(min_row=first_row, values_only=True):
                buffer.append(row)
                if len(buffer) >= chunksize:
                    yield _to_chunk(buffer, wanted, start, first_row, layout, source)
                    start += len(buffer)
                    buffer = []
            if buffer:
                yield _to_chunk(buffer, wanted, start, first_row, layout, source)
        except InputFileError:
            raise
        except Exception as exc:  # broken sheet XML surfaces only while iterating
            raise InputFileError(f"worksheet cannot be read ({type(exc).__name__}); re-save the "
                                 "workbook", source=source) from None
        finally:
            book.close()

    return RigSource(probe=probe, format=READER, reader_version=READER_VERSION, channels=channels,
                     header=header, read_chunks=read_chunks, notes=notes)


def _to_chunk(rows, wanted, start, first_row, layout, source) -> RawChunk:
    data = {}
    for channel in wanted:
        k = channel.position - 1
        values = np.empty(len(rows), dtype=np.float64)
        for i, row in enumerate(rows):
            cell = row[k] if k < len(row) else None
            if cell is None or (isinstance(cell, str) and not cell.strip()):
                values[i] = np.nan
            elif isinstance(cell, (int, float)):
                values[i] = float(cell)
            elif isinstance(cell, str) and textparse.is_number(cell, layout.decimal, layout.thousands):
                values[i] = textparse.to_float(cell, layout.decimal, layout.thousands)
            else:
                raise InputFileError(f"non-numeric value '{str(cell)[:40]}' in column '{channel.name}'; "
                                     "replace it with a number or delete the row", source=source,
                                     where=f"row {first_row + start + i}, column '{channel.name}'")
        data[channel.name] = values
    return RawChunk(data=data, start_row=start, locate=lambda i: f"row {first_row + start + i}")
