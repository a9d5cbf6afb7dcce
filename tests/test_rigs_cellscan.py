"""The one-pass row scans of head analysis answer exactly as the cell-by-cell definition does."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from actuator_design.work.rigs import cellscan, textparse

SEPARATORS = [(".", None), (".", ","), (",", None), (",", ".")]

#: Cells that sit near the edges of the number syntax: signs, exponents, grouping, NaN words in odd
#: case, Unicode digits and spaces, control characters str.strip() removes, and what no text cell
#: holds but a spreadsheet cell can (a line break, NUL).
TRICKY_CELLS = ["", " ", "1", "-2.5", "1e3", "1e", "--1", "+.5e-3", ".5", "5.", "1,5", "1.234,5", "1,234.5",
                "12,34", "nan", "NaN", "N/A", "na", "Inf", "-inf", "+inf", "+Infinity", "-infinity",
                "INFINITY", "\u0130nf", "\u212aa", "x", "time [s]", "(mm)", "\t3\t", "\u00a02\u2003",
                "\u0663\u0661", "# c", "a=b", "\x0b7", "7\x1c", "\x85", "a\nb", " \n5", "\x00", "5\x00",
                "\x01", "\r"]


def _is_number(cell: str, decimal: str, thousands: str | None) -> bool:
    return textparse.is_number(cell, decimal, thousands)


def _reference(rows, decimal, thousands):
    """Blank rows, rows with no number, rows of numbers or blanks: cell by cell, with is_number."""
    blank = [i for i, row in enumerate(rows) if not "".join(row).strip()]
    wordy = [i for i, row in enumerate(rows) if not any(_is_number(c, decimal, thousands) for c in row)]
    numbers = [all(_is_number(c, decimal, thousands) or not c.strip() for c in row) for row in rows]
    return blank, wordy, numbers


def _scanned(rows, decimal, thousands):
    text = cellscan.joined_rows(rows)
    numbers = cellscan.rows_of_numbers(text, decimal, thousands)
    return cellscan.blank_rows(text), cellscan.rows_without_number(text, decimal, thousands), numbers


@pytest.mark.parametrize("decimal, thousands", SEPARATORS)
def test_each_tricky_cell_alone_and_in_rows(decimal, thousands):
    rows = [[c] for c in TRICKY_CELLS] + [[c, "1"] for c in TRICKY_CELLS] + [["x", c, ""] for c in TRICKY_CELLS]
    rows += [[], [""], ["", ""], [" ", "\t"]]
    assert _scanned(rows, decimal, thousands) == _reference(rows, decimal, thousands)


@settings(max_examples=300, deadline=None)
@given(rows=st.lists(st.lists(st.one_of(st.sampled_from(TRICKY_CELLS), st.text(max_size=6)), max_size=5),
                     min_size=1, max_size=12),
       separators=st.sampled_from(SEPARATORS))
def test_random_rows_scan_as_cell_by_cell(rows, separators):
    assert _scanned(rows, *separators) == _reference(rows, *separators)


def test_nan_words_match_only_what_lower_case_gives():
    """The NaN/inf words in any case, and nothing a non-ASCII letter lower-cases to."""
    words = ["NaN", "nA", "N/a", "iNF", "+INF", "-Inf", "InFiNiTy", "-INFINITY", "+infinity", "\u0130nf",
             "\u212aa", "na n", "nan."]
    for word in words:
        rows = [[word]]
        assert _scanned(rows, ".", None)[1] == _reference(rows, ".", None)[1], word


def test_analyze_rows_layout_on_a_head_with_preamble_blank_rows_and_a_units_row():
    rows = [['"Sample ID"', "pam-07"], [], ["Rate 1", "5.00000", "mm/min"], [" ", ""], ["Time", "Extension", "Load"],
            ["(s)", "(mm)", "(N)"], ["0.0", "1.5", "nan"], [], ["0.1", "", "2.5"], ["0.2", "1.7", "2.6"]]
    layout = textparse.analyze_rows(rows, source="head.csv", complete=True)
    assert (layout.names_index, layout.units_index, layout.data_index) == (4, 5, 6)
    assert layout.units == ["s", "mm", "N"]
    assert layout.preamble == rows[:4]


@pytest.mark.parametrize("mark", ["-", "–", "—", "--", ""])
def test_a_units_row_may_mark_a_column_without_a_unit(mark):
    """A lab PC writes '-' under a trial counter or a 0/1 valve line: still the units row, not the names."""
    rows = [["Zeit", "Length", "Force", "Druck", "Trial"], ["s", "mm", "N", "kPa", mark],
            ["0,0000", "139,9990", "2,4571", "-3,2733", "1"], ["0,0010", "139,9675", "3,5712", "-1,1755", "1"]]
    layout = textparse.analyze_rows(rows, source="rig.csv", complete=True, delimiter=";")
    assert (layout.names_index, layout.units_index, layout.data_index) == (0, 1, 2)
    assert layout.names == ["Zeit", "Length", "Force", "Druck", "Trial"]
    assert layout.units == ["s", "mm", "N", "kPa", None]


def test_a_row_of_dashes_alone_is_no_units_row():
    rows = [["time [s]", "force [N]"], ["-", "-"], ["0.0", "1.0"], ["0.1", "1.1"]]
    layout = textparse.analyze_rows(rows, source="rig.csv", complete=True)
    assert layout.units_index is None
