"""The one bridge from library warnings to the tool's own notes (stdlib only).

npTDMS ("Last segment metadata is incomplete"), numpy ("invalid value encountered in multiply"),
fpdf2 and others report through :mod:`warnings` (or :mod:`logging`), which would print them raw on stderr beside the
tool's one ``error:`` line. :func:`captured_warnings` records, instead of printing, every warning the
active filters would show; :func:`warning_notes` turns the records into one-line notes (distinct,
in order) that the CLI prints as ``note:`` lines after a successful run or adds to the error line
when they may explain a failure.
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from typing import Iterator

_MAX_NOTE = 200


class _LogToWarnings(logging.Handler):
    """Hands log records of level WARNING and above (fpdf2 logs missing glyphs) to :mod:`warnings`."""

    def emit(self, record: logging.LogRecord) -> None:
        warnings.warn_explicit(record.getMessage(), UserWarning, record.pathname, record.lineno,
                               module=record.name)


@contextlib.contextmanager
def captured_warnings() -> Iterator[list]:
    """Record the warnings raised in the block (``warnings.WarningMessage`` objects) instead of
    printing them; the active filters still decide which are shown (so ignored ones stay ignored).
    Log records of level WARNING and above, which Python would otherwise print raw on stderr, are
    recorded as warnings too."""
    handler = _LogToWarnings(logging.WARNING)
    root = logging.getLogger()
    with warnings.catch_warnings(record=True) as caught:
        root.addHandler(handler)
        try:
            yield caught
        finally:
            root.removeHandler(handler)


def warning_notes(records) -> list[str]:
    """Distinct one-line notes ``"Category: message"`` from warning records, in order of first
    appearance, each at most 200 characters."""
    notes: list[str] = []
    for record in records:
        text = " ".join(str(record.message).split())
        note = f"{record.category.__name__}: {text}"
        if len(note) > _MAX_NOTE:
            note = note[: _MAX_NOTE - 1] + "…"
        if note not in notes:
            notes.append(note)
    return notes


def reissue(notes) -> None:
    """Raise each note (from :func:`warning_notes`, e.g. of a worker process) as a ``UserWarning``
    here, so the caller's bridge reports it."""
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)


__all__ = ["captured_warnings", "reissue", "warning_notes"]
