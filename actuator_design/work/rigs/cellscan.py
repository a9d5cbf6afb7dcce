"""Number-cell syntax of rig tables, and scans that classify many rows of cells in one regex pass.

A cell is a number when, stripped of surrounding whitespace, it matches the number syntax of the
table's separators (:data:`NUMBER_BODIES`) or is a NaN/inf word (:data:`NAN_WORDS`, any case).
Head analysis (:mod:`.textparse`) asks of every row of a file's head whether it is blank, whether it
holds a number and whether it holds only numbers; instead of a Python loop over cells, the rows are
joined into one text (:func:`joined_rows`: cells separated by NUL, rows by ``\\n``) and scanned by a
compiled pattern, so Python only touches the few rows that are text (header, preamble, comments).
The answers are those of the cell-by-cell definition, exactly (``tests/test_rigs_cellscan.py``).
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Sequence

_EXP = r"(?:[eE][+-]?\d+)?"
#: Number syntax (without anchors) by ``(decimal, thousands)`` separators.
NUMBER_BODIES = {
    (".", None): rf"[+-]?(?:\d+\.?\d*|\.\d+){_EXP}",
    (".", ","): rf"[+-]?(?:\d{{1,3}}(?:,\d{{3}})+(?:\.\d*)?|\d+\.?\d*|\.\d+){_EXP}",
    (",", None): rf"[+-]?(?:\d+,?\d*|,\d+){_EXP}",
    (",", "."): rf"[+-]?(?:\d{{1,3}}(?:\.\d{{3}})+(?:,\d*)?|\d+,?\d*|,\d+){_EXP}",
}
#: Cells (lower-cased) that read as NaN or infinity.
NAN_WORDS = frozenset({"nan", "na", "n/a", "inf", "+inf", "-inf", "infinity", "-infinity"})
# NAN_WORDS in any case: only ASCII letters lower-case to ASCII letters ("İ" gives "i" and a
# combining dot), so explicit classes match exactly what ``cell.lower() in NAN_WORDS`` accepts.
_NAN_BODY = r"(?:[nN][aA][nN]|[nN][aA]|[nN]/[aA]|[+-]?[iI][nN][fF]|-?[iI][nN][fF][iI][nN][iI][tT][yY])"

_CELL_END = "\x00"     # no text cell holds NUL: a file with one is binary (FileProbe.encoding)
_ROW_END = "\n"        # nor a line break: lines are split at them
_SPACE = r"[^\S\n]"    # whitespace within a row: what str.strip() removes (str.isspace), but "\n"
# Row patterns start at the line break before a row (the text gets one in front), a literal the regex
# engine finds fast: it does not try a match at every character.
_BLANK_ROW = re.compile(rf"\n(?:{_SPACE}|\x00)*(?=\n|\Z)")
_ROW_END_AHEAD = r"(?:\x00|\n|\Z)"


@lru_cache(maxsize=None)
def _number_cell(decimal: str, thousands: str | None) -> str:
    return rf"{_SPACE}*(?:{NUMBER_BODIES[(decimal, thousands)]}|{_NAN_BODY}){_SPACE}*"


@lru_cache(maxsize=None)
def _row_without_number(decimal: str, thousands: str | None) -> re.Pattern:
    """A whole row none of whose cells is a number."""
    return re.compile(rf"\n(?!(?:[^\x00\n]*\x00)*?{_number_cell(decimal, thousands)}{_ROW_END_AHEAD})[^\n]*")


@lru_cache(maxsize=None)
def _row_of_numbers(decimal: str, thousands: str | None) -> re.Pattern:
    """A row each of whose cells is a number or blank (to be full-matched)."""
    cell = rf"(?:{_number_cell(decimal, thousands)}|{_SPACE}*)"
    return re.compile(rf"{cell}(?:\x00{cell})*")


def joined_rows(rows: Sequence[Sequence[str]]) -> str:
    """``rows`` (at least one) as one text: cells joined by NUL, rows by ``\\n``.

    A cell holding NUL or a line break (a spreadsheet cell can) has them replaced by ``\\x01`` and
    ``\\r``: neither is a digit, a sign or a separator, and each is whitespace exactly when the
    character it replaces is, so every answer of this module is unchanged.
    """
    text = _ROW_END.join(map(_CELL_END.join, rows))
    separators = sum(map(len, rows)) - sum(map(bool, rows))
    if text.count(_CELL_END) == separators and text.count(_ROW_END) == max(len(rows) - 1, 0):
        return text
    cleaned = [[cell.replace("\x00", "\x01").replace("\n", "\r") for cell in row] for row in rows]
    return _ROW_END.join(map(_CELL_END.join, cleaned))


def _matching_rows(pattern: re.Pattern, text: str) -> list[int]:
    """0-based indices of the rows of ``text`` (:func:`joined_rows`) that ``pattern`` matches from the
    line break before them."""
    text = _ROW_END + text
    found, row, seen = [], -1, 0
    for match in pattern.finditer(text):
        row += text.count(_ROW_END, seen, match.start() + 1)
        seen = match.start() + 1
        found.append(row)
    return found


def blank_rows(text: str) -> list[int]:
    """Rows of ``text`` (:func:`joined_rows`) whose cells are all empty or whitespace, in order."""
    return _matching_rows(_BLANK_ROW, text)


def rows_without_number(text: str, decimal: str, thousands: str | None) -> list[int]:
    """Rows of ``text`` (:func:`joined_rows`) none of whose cells is a number, in order (blank rows
    included)."""
    return _matching_rows(_row_without_number(decimal, thousands), text)


def rows_of_numbers(text: str, decimal: str, thousands: str | None) -> list[bool]:
    """Per row of ``text`` (:func:`joined_rows`): True when each of its cells is a number or blank."""
    full = _row_of_numbers(decimal, thousands).fullmatch
    return [full(row) is not None for row in text.split(_ROW_END)]


@lru_cache(maxsize=64)
def _rows_of_width(width: int, decimal: str, thousands: str | None) -> re.Pattern:
    cell = rf"(?:{_number_cell(decimal, thousands)}|{_SPACE}*)"
    row = rf"{cell}(?:\x00{cell}){{{width - 1}}}"
    return re.compile(rf"{row}(?:\n{row})*")


def uniform_number_rows(text: str, decimal: str, thousands: str | None) -> bool:
    """True when every row of ``text`` (:func:`joined_rows`) has as many cells as the first, each a
    number or blank, and no row is blank: the common tail of a table, told in one regex pass."""
    width = text.split(_ROW_END, 1)[0].count(_CELL_END) + 1
    return (_rows_of_width(width, decimal, thousands).fullmatch(text) is not None
            and _BLANK_ROW.search(_ROW_END + text) is None)
