"""Layout analysis of delimited text tables and spreadsheets exported by test rigs.

Rig exports put a parameter or comment block before the table, a names row, sometimes a separate units
row (``(mm)``), then the data; European exports use ``;`` and decimal commas, Instron Bluehill quotes
numbers with thousands separators (``"1,234.5"``). :func:`analyze_rows` finds the delimiter-independent
structure from the first rows: where the names row, the units row and the data start, and which
decimal and thousands separators the numbers use. :func:`split_label` takes ``length [mm]``,
``length (mm)`` and ``F / N`` apart. :func:`read_delimited_chunks` then streams the data with pandas.
"""

from __future__ import annotations

import bisect
import contextlib
import csv
import re
import warnings
from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass
from functools import cached_property
from typing import Iterator, Sequence

import numpy as np

from actuator_design.errors import InputFileError
from actuator_design.work.rigs.cellscan import NAN_WORDS, NUMBER_BODIES, blank_rows, joined_rows, rows_of_numbers, \
    rows_without_number, uniform_number_rows
from actuator_design.work.rigs.source import HEAD_BYTES, Channel, RawChunk, line_locator

_LINE_END = re.compile(rb"\r\n|\r|\n")

DELIMITERS = (",", ";", "\t", "|")
_PATTERNS = {separators: re.compile(f"^{body}$") for separators, body in NUMBER_BODIES.items()}
_LABEL_BRACKETS = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\[\]()]*)[\])]\s*$")
_LABEL_SLASH = re.compile(r"^(?P<name>.+?)\s+/\s+(?P<unit>\S.*)$")
_UNIT_CELL = re.compile(r"^\s*[\[(].*[\])]\s*$")
_DIGIT = re.compile(r"\d")
#: A cell holding a number with ``,`` thousands groups (surrounding whitespace allowed): searched in
#: cells joined one to a line, so one search answers for all of them.
_GROUPED_LINE = re.compile(r"^\s*[+-]?\d{1,3}(,\d{3})+(\.\d*)?\s*$", re.MULTILINE)


def is_number(text: str, decimal: str = ".", thousands: str | None = None) -> bool:
    """True when ``text`` is a number (or NaN/inf word) under the given separators."""
    cell = text.strip()
    if not cell:
        return False
    return _PATTERNS[(decimal, thousands)].match(cell) is not None or cell.lower() in NAN_WORDS


def to_float(text: str, decimal: str = ".", thousands: str | None = None) -> float:
    """Convert a number cell to float under the given separators (see :func:`is_number`)."""
    cell = text.strip()
    if cell.lower() in ("na", "n/a"):
        return float("nan")
    if thousands:
        cell = cell.replace(thousands, "")
    if decimal != ".":
        cell = cell.replace(decimal, ".")
    return float(cell)


def split_label(label: str) -> tuple[str, str | None]:
    """Split a column header into name and unit.

    ``"length [mm]"``, ``"length (mm)"`` and ``"length / mm"`` give ``("length", "mm")``;
    ``"stim"`` gives ``("stim", None)``.
    """
    text = str(label).strip()
    for pattern in (_LABEL_BRACKETS, _LABEL_SLASH):
        match = pattern.match(text)
        if match and match.group("name").strip():
            unit = match.group("unit").strip()
            return match.group("name").strip(), unit or None
    return text, None


def split_rows(lines: Sequence[str], delimiter: str) -> list[list[str]]:
    """Split text lines into fields with the csv module (double quotes honoured).

    The lines come from the file's head (:data:`.source.HEAD_BYTES`), so no field is longer than the
    head; the csv module's field limit (128 KiB by default) is raised to that once.
    """
    if csv.field_size_limit() < HEAD_BYTES:
        csv.field_size_limit(HEAD_BYTES)
    # A line without quotes splits as the csv module splits it (an empty line gives no cells).
    return [(line.split(delimiter) if line else []) if '"' not in line
            else next(csv.reader([line], delimiter=delimiter), []) for line in lines]


class SplitRows(SequenceABC):
    """Text lines as the rows :func:`split_rows` gives, each line split when its row is first asked
    for: head analysis scans all rows at once (:meth:`joined`) and reads the cells of only a few.

    Parameters
    ----------
    lines : list of str
        Lines without line endings (and so without NUL: a file holding one is binary).
    delimiter : str
    """

    def __init__(self, lines: list[str], delimiter: str):
        self.lines = lines
        self.delimiter = delimiter
        self._rows: dict[int, list[str]] = {}

    def __len__(self) -> int:
        return len(self.lines)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self.lines)))]
        line = self.lines[index]                     # IndexError past the end, as a list
        index %= len(self.lines)
        row = self._rows.get(index)
        if row is None:
            row = self._rows[index] = split_rows([line], self.delimiter)[0]
        return row

    @cached_property
    def joined(self) -> str:
        """The rows as :func:`.cellscan.joined_rows` joins them; without quotes, from the lines alone."""
        text = "\n".join(self.lines)
        if '"' not in text:              # each row is its line split at the delimiter
            return text.replace(self.delimiter, "\x00")
        return joined_rows(list(self))

    def cells_from(self, row: int) -> list[str]:
        """The cells of the rows from ``row`` on, in order, without splitting each line in Python (an
        empty line gives one empty cell)."""
        count = len(self.lines) - row
        return "\x00".join(self.joined.rsplit("\n", count)[-count:]).split("\x00")


@dataclass
class TableLayout:
    """Where the parts of a rig table are.

    Attributes
    ----------
    names_index : int
        0-based row index of the names row.
    units_index : int or None
        0-based row index of the separate units row, if any.
    data_index : int
        0-based row index of the first data row.
    names : list of str
        Header cells.
    units : list of str or None
        Unit per column, from the header cell or the units row.
    preamble : list of list of str
        Rows before the names row (parameter block, comments).
    decimal, thousands : str
        Number separators of the data.
    delimiter : str
        Cell separator.
    """

    names_index: int
    units_index: int | None
    data_index: int
    names: list[str]
    units: list[str | None]
    preamble: list[list[str]]
    decimal: str = "."
    thousands: str | None = None
    delimiter: str = ","


def choose_separators(cells: Sequence[str], delimiter: str) -> tuple[str, str | None]:
    """Decide the decimal and thousands separators from sample data cells.

    With a ``,`` delimiter the decimal is ``.`` and a ``,`` inside a (quoted) number is a thousands
    separator. With ``;``, tab or ``|`` a cell like ``1,5`` votes for a decimal comma, ``1.5`` for a
    decimal point; a cell holding both (``1.234,5`` or ``1,234.5``) fixes the order.
    """
    if delimiter == ",":
        text = "\n".join(cells)
        has_grouping = "," in text and _GROUPED_LINE.search(text) is not None
        return ".", ("," if has_grouping else None)
    comma = point = 0
    thousands = None
    for cell in cells:
        text = cell.strip()
        if not _DIGIT.search(text):
            continue
        if "," in text and "." in text:
            if text.rfind(",") > text.rfind("."):
                comma += 1
                thousands = "."
            else:
                point += 1
                thousands = ","
        elif "," in text:
            comma += 1
        elif "." in text:
            point += 1
    decimal = "," if comma > point else "."
    if thousands == decimal:
        thousands = None
    return decimal, thousands


#: Cells of a units row that mark a column without a unit (a trial counter, a 0/1 valve line).
NO_UNIT_CELLS = frozenset({"-", "--", "–", "—"})


def _looks_like_units_row(row: Sequence[str]) -> bool:
    """A units row: every non-empty cell is bracketed like ``(mm)``, is a unit pint knows, or marks a
    column without one (:data:`NO_UNIT_CELLS`), and at least one cell is a unit."""
    from actuator_design.units import normalize_unit_text, registry

    cells = [c.strip() for c in row if c.strip() and c.strip() not in NO_UNIT_CELLS]
    if not cells:
        return False
    if all(_UNIT_CELL.match(c) for c in cells):
        return True
    for cell in cells:
        try:
            registry().parse_units(normalize_unit_text(cell))
        except Exception:  # pint raises several unrelated types for text that is not a unit
            return False
    return True


def analyze_rows(rows: Sequence[Sequence[str]], *, source, complete: bool, delimiter: str = ",",
                 line_of=lambda i: f"line {i + 1}") -> TableLayout:
    """Find names row, units row, data start and number separators in the first rows of a table.

    Parameters
    ----------
    rows : sequence of sequence of str
        The first rows of the file (all of it when small), split into cells.
    source : path-like
        Named in error messages.
    complete : bool
        True when ``rows`` is the whole file (lets "header with no data" be told apart).
    delimiter : str
        The delimiter the rows were split with (affects the separators).
    line_of : callable
        Maps a 0-based row index to a place in the file for messages.

    Returns
    -------
    TableLayout

    Raises
    ------
    InputFileError
        No header row, a header with no data rows, or no table at all.
    """
    joined = rows.joined if isinstance(rows, SplitRows) else joined_rows(rows)
    blank = blank_rows(joined)
    nonblank = sorted(set(range(len(rows))).difference(blank)) if blank else list(range(len(rows)))
    if not nonblank:
        raise InputFileError("file holds no table (only blank lines); export the rig data again",
                             source=source)
    # The cells of the last 50 non-blank rows (blank rows among them add blank cells, which count for
    # neither separator).
    if isinstance(rows, SplitRows):
        sample = rows.cells_from(nonblank[-50:][0])
    else:
        sample = [c for i in nonblank[-50:] for c in rows[i]]
    decimal, thousands = choose_separators(sample, delimiter)
    wordy = set(rows_without_number(joined, decimal, thousands)).difference(blank)   # non-blank, no number
    # Data rows: the trailing run of rows holding numbers (blank rows inside are allowed).
    cut = bisect.bisect_right(nonblank, max(wordy, default=-1))
    if cut == len(nonblank):
        last = nonblank[-1]
        if not complete and len(nonblank) < 2:
            raise InputFileError(f"no complete data row within the first {HEAD_BYTES // 1024} KiB (the "
                                 f"header on {line_of(last)} has {len(rows[last])} cells); a rig table "
                                 "needs a shorter header: keep the channels you recorded", source=source,
                                 where=line_of(last))
        if complete or len(nonblank) < 2:
            raise InputFileError(f"header on {line_of(last)} has no data rows after it; export the "
                                 "recording again with its data", source=source, where=line_of(last))
        # A long file whose head does not end in rows of numbers: name the first line after the
        # header (the first non-blank line) that holds none.
        second = next(i for i in nonblank[1:] if i in wordy)
        text = delimiter.join(rows[second])
        text = text if len(text) <= 40 else text[:37] + "..."
        raise InputFileError(f"the first {nonblank[-1] + 1} lines do not end in rows of numbers: after the "
                             f"header the table must hold numbers, but {line_of(second)} reads {text!r}; "
                             "check the format or export the data again", source=source, where=line_of(second))
    first_data = nonblank[cut]
    above = nonblank[:cut]
    if not above:
        raise InputFileError(f"no header row: {line_of(first_data)} already holds numbers; add a header "
                             "row naming the columns with units, like 'time [s],length [mm],force [N]'",
                             source=source, where=line_of(first_data))
    names_index = above[-1]
    units_index = None
    if len(above) >= 2 and _looks_like_units_row(rows[names_index]) \
            and not _looks_like_units_row(rows[above[-2]]) and above[-2] in wordy \
            and len(rows[above[-2]]) >= len([c for c in rows[names_index] if c.strip()]):
        units_index, names_index = names_index, above[-2]
    labels = [c.strip() for c in rows[names_index]]
    width = len(labels)
    names, units = [], []
    for label in labels:
        name, unit = split_label(label)
        names.append(name)
        units.append(unit)
    if units_index is not None:
        unit_cells = [c.strip() for c in rows[units_index]] + [""] * width
        for k in range(width):
            cell = unit_cells[k]
            while len(cell) >= 2 and cell[0] + cell[-1] in ("()", "[]"):
                cell = cell[1:-1].strip()
            if units[k] is None and cell and cell not in NO_UNIT_CELLS:
                units[k] = cell
    return TableLayout(names_index=names_index, units_index=units_index, data_index=first_data,
                       names=names, units=units, preamble=[list(rows[i]) for i in range(names_index)],
                       decimal=decimal, thousands=thousands, delimiter=delimiter)


@dataclass(frozen=True)
class TableHead:
    """The head of a text file read as a table: its lines, delimiter, cells and layout."""

    lines: list[str]
    delimiter: str
    rows: Sequence[list[str]]
    layout: TableLayout


#: Lines of a text file's head that are split and analyzed in Python: the header and enough data
#: rows to tell separators and column widths; the rest of the file goes to pyarrow or pandas' C parser.
HEAD_ROWS = 256


def table_head(probe) -> TableHead:
    """Split and analyze the head of a text file (use ``FileProbe.table_head``, which keeps the result).

    Only the first :data:`HEAD_ROWS` lines are analyzed, whatever the file's size; a file whose
    header reaches past them (a long preamble) is analyzed on its whole head.

    Parameters
    ----------
    probe : FileProbe
        A text file (``probe.encoding`` set).

    Raises
    ------
    InputFileError
        As :func:`analyze_rows`.
    """
    lines = probe.head_lines(HEAD_ROWS + 1)
    if len(lines) > HEAD_ROWS:                       # more text follows the analyzed lines
        try:
            return _analyzed(lines[:HEAD_ROWS], probe, complete=False)
        except InputFileError:
            pass             # a preamble longer than HEAD_ROWS lines: analyze the whole head, as before
    return _analyzed(probe.head_lines(), probe, complete=probe.complete)


def _analyzed(lines: list[str], probe, *, complete: bool) -> TableHead:
    delimiter = sniff_delimiter(lines)
    rows = SplitRows(lines, delimiter)
    layout = analyze_rows(rows, source=probe.path, complete=complete, delimiter=delimiter)
    return TableHead(lines=lines, delimiter=delimiter, rows=rows, layout=layout)


def sniff_delimiter(lines: Sequence[str]) -> str:
    """Pick the delimiter under which the last lines split into equally wide numeric rows."""
    tail = []
    for line in reversed(lines):
        if len(tail) == 40:
            break
        if line.strip():
            tail.append(line)
    tail.reverse()
    joined = "\n".join(tail)
    best, best_score = ",", (-1, -1)
    for delimiter in DELIMITERS:
        if delimiter not in joined:
            score = (0, 1 if tail else 0)       # every line one cell: no table under this delimiter
            if score > best_score:
                best, best_score = delimiter, score
            continue
        rows = SplitRows(tail, delimiter)
        decimal, thousands = choose_separators(rows.cells_from(0), delimiter)
        texts = rows.joined.split("\n")                  # a row's cells joined by NUL
        if uniform_number_rows(rows.joined, decimal, thousands):      # all equally wide numeric rows
            width, numeric_rows = texts[0].count("\x00") + 1, len(texts)
        else:
            widths = [text.count("\x00") + 1 for text in texts]     # no line of the tail is empty
            width = max(set(widths), key=widths.count)
            numbers = rows_of_numbers(rows.joined, decimal, thousands)
            numeric_rows = sum(1 for w, text, all_numbers in zip(widths, texts, numbers)
                               if w == width and all_numbers and text.replace("\x00", "").strip())
        score = (numeric_rows if width > 1 else 0, width)
        if score > best_score:
            best, best_score = delimiter, score
    return best


def make_channels(layout: TableLayout, *, source, line: str) -> list[Channel]:
    """Channels from a layout's names and units; duplicate names are refused.

    Raises
    ------
    InputFileError
        Two columns share a name (case-insensitive).
    """
    channels: list[Channel] = []
    seen: dict[str, int] = {}
    for k, (name, unit) in enumerate(zip(layout.names, layout.units), start=1):
        label = name if unit is None else f"{name} [{unit}]"
        if not name:
            name = f"column {k}"
        key = name.casefold()
        if key in seen:
            raise InputFileError(f"duplicate column name '{name}' (columns {seen[key]} and {k}); rename "
                                 "one of them in the header so each channel can be mapped",
                                 source=source, where=line)
        seen[key] = k
        channels.append(Channel(name=name, unit=unit, label=label, position=k))
    return channels


def numeric_column(values, *, name: str, source, locate, decimal: str = ".",
                   thousands: str | None = None) -> np.ndarray:
    """Return a pandas column as float64, naming the first non-numeric cell if there is one.

    Parameters
    ----------
    values : pandas.Series
        A column as parsed by pandas (numeric, or text when some cell was not a number).
    name : str
        Column name for messages.
    source : path-like
    locate : callable
        Row index within the chunk to a place in the file.

    Raises
    ------
    InputFileError
        A cell is not a number.
    """
    import pandas as pd

    if pd.api.types.is_bool_dtype(values.dtype):
        return values.to_numpy(dtype=np.float64)
    if pd.api.types.is_numeric_dtype(values.dtype):
        return values.to_numpy(dtype=np.float64, na_value=np.nan)
    text = values.astype("string").str.strip()
    if thousands:
        text = text.str.replace(thousands, "", regex=False)
    if decimal != ".":
        text = text.str.replace(decimal, ".", regex=False)
    converted = pd.to_numeric(text, errors="coerce")
    bad = converted.isna() & text.notna() & (text != "")
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        cell = str(values.iloc[i])[:40]
        raise InputFileError(f"non-numeric value '{cell}' in column '{name}'; replace it with a number "
                             "or leave the cell empty and drop the row", source=source,
                             where=f"{locate(i)}, column '{name}'")
    return converted.to_numpy(dtype=np.float64, na_value=np.nan)


def line_offset(handle, lines: int, block: int = 1 << 20) -> int:
    """Byte offset in the binary ``handle`` after its first ``lines`` physical lines (ending in
    ``\n``, ``\r\n`` or ``\r``, as this module counts lines), whatever quotes they hold."""
    handle.seek(0)
    offset, seen = 0, 0
    while seen < lines and (data := handle.read(block)):
        while data.endswith(b"\r") and (extra := handle.read(1)):  # keep a \r\n in one block
            data += extra
        for match in _LINE_END.finditer(data):
            seen += 1
            if seen == lines:
                return offset + match.end()
        offset += len(data)
    return offset


def read_delimited_chunks(path, *, encoding: str, layout: TableLayout, channels: Sequence[Channel],
                          names: Sequence[str], chunksize: int, first_data_line: int,
                          source) -> Iterator[RawChunk]:
    """Stream the data rows of a delimited text table with pandas, as float64 channel arrays.

    Parameters
    ----------
    path : path-like
    encoding : str
    layout : TableLayout
    channels : sequence of Channel
        All channels of the table (their positions select the columns).
    names : sequence of str
        Names of the channels to read.
    chunksize : int
        Rows per chunk.
    first_data_line : int
        1-based line number of the first data row (for messages).
    source : path-like

    Yields
    ------
    RawChunk

    Raises
    ------
    InputFileError
        A row has more cells than the header, a cell is not a number, or the text cannot be decoded.
    """
    import pandas as pd

    by_name = {c.name: c for c in channels}
    wanted = [by_name[n] for n in names]
    col_names = [f"c{k}" for k in range(len(channels))]
    stack = contextlib.ExitStack()
    try:
        # All columns are parsed (no usecols) so that a row with more cells than the header is an error.
        # The lines before the data are skipped by byte offset, so that a quote in a comment or a
        # protocol field above the data (which pandas' skiprows would honour) cannot swallow them.
        handle = stack.enter_context(open(path, "rb"))
        handle.seek(line_offset(handle, first_data_line - 1))
        reader = pd.read_csv(
            handle, sep=layout.delimiter, decimal=layout.decimal, thousands=layout.thousands,
            header=None, names=col_names,
            skip_blank_lines=False, index_col=False, encoding=encoding, chunksize=chunksize,
            quotechar='"', engine="c", dtype=None, na_values=[""],
            keep_default_na=True, encoding_errors="strict",
        )
        start = 0
        while True:
            with warnings.catch_warnings():
                # pandas only warns (and drops cells) when a first row has more cells than the header.
                warnings.simplefilter("error", pd.errors.ParserWarning)
                try:
                    frame = next(reader)
                except StopIteration:
                    break
                except pd.errors.ParserWarning:
                    raise InputFileError(f"a row in the block starting at line {first_data_line + start} has "
                                         f"more cells than the header's {len(channels)}; remove the extra "
                                         "cells or name every column in the header", source=source,
                                         where=f"line {first_data_line + start}") from None
            locate = line_locator(first_data_line, start)
            data = {c.name: numeric_column(frame[f"c{c.position - 1}"], name=c.name, source=source,
                                           locate=locate, decimal=layout.decimal,
                                           thousands=layout.thousands) for c in wanted}
            yield RawChunk(data=data, start_row=start, locate=locate)
            start += len(frame)
    except InputFileError:
        raise
    except pd.errors.EmptyDataError:
        return
    except UnicodeDecodeError as exc:
        raise InputFileError(f"text cannot be decoded as {encoding} near byte {exc.start}; re-save the "
                             "file as UTF-8", source=source) from None
    except (pd.errors.ParserError, ValueError, OverflowError) as exc:
        message = " ".join(str(exc).split())
        match = re.search(r"line (\d+), saw (\d+)", message)
        where = None
        if match:
            where = f"line {int(match.group(1)) + first_data_line - 1}"  # pandas counts from the data
            message = (f"row has {match.group(2)} cells but the header has {len(channels)}; remove the "
                       "extra cells or fix the header")
        else:
            message = f"cannot parse the table ({message}); check the delimiter and the format"
        raise InputFileError(message, source=source, where=where) from None
    finally:
        stack.close()
