"""The one writer of CSV cells that come from input: neutralized against formula injection.

A file name, a rig header field or a column name may start with ``=``, ``+``, ``-`` or ``@`` (or a tab
or carriage return); opened in a spreadsheet such a cell runs as a formula (``=HYPERLINK(…)``,
``=cmd|…``). Following the OWASP guidance on CSV injection, :func:`csv_cell` prefixes such a string
with ``'`` so that spreadsheets show it as text; numbers are never changed. Every CSV this package
writes goes through :func:`frame_to_csv` or :func:`csv_cell`; the real values stay unchanged in the
parquet and JSON outputs. :func:`json_for_csv` writes a JSON document for a CSV comment line with no
formula character left raw inside its strings (``\\u003d`` for ``=``), which JSON readers decode to
the exact value.

Reference: OWASP, "CSV Injection", https://owasp.org/www-community/attacks/CSV_Injection
"""

from __future__ import annotations

import re

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_JSON_ESCAPES = {"=": "\\u003d", "+": "\\u002b", "-": "\\u002d", "@": "\\u0040"}


def csv_cell(value):
    """``value``, with a leading ``'`` when it is a string a spreadsheet would run as a formula."""
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def frame_to_csv(frame) -> str:
    """A DataFrame as CSV text (no index, ``\\n`` line ends) with every string cell, and every
    column name, passed through :func:`csv_cell`."""
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    safe = frame.rename(columns=lambda name: csv_cell(str(name)))
    for column in safe.columns:
        if not (is_numeric_dtype(safe[column]) or is_bool_dtype(safe[column])):
            safe[column] = safe[column].astype(object).map(csv_cell)
    return safe.to_csv(index=False, lineterminator="\n")


def json_for_csv(text: str) -> str:
    """JSON ``text`` with ``= + - @`` inside its strings written as ``\\uXXXX`` escapes (numbers and
    structure untouched), so no cell of the line it is written on can start a formula."""
    return _JSON_STRING.sub(lambda m: re.sub("[=+\\-@]", lambda c: _JSON_ESCAPES[c.group()], m.group()), text)


__all__ = ["FORMULA_START", "csv_cell", "frame_to_csv", "json_for_csv"]
