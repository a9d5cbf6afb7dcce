"""Format the literature a report uses from the shipped BibTeX file (pybtex, "plain" style).

Only the cited keys are formatted. A key that ``references.bib`` does not hold (a user's literature
row citing a work of their own) is listed by its key, marked as missing from the file, rather than
dropped silently.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable

from actuator_design.resources import data_file


@dataclass(frozen=True)
class Reference:
    """One formatted reference.

    Attributes
    ----------
    key : str
        BibTeX key (``klute2002``).
    label : str
        Number shown in the list (``"1"``).
    text : str
        Plain-text form (for the PDF).
    html : str
        HTML form (escaped by pybtex; safe to insert).
    """

    key: str
    label: str
    text: str
    html: str


@lru_cache(maxsize=1)
def _bibliography():
    from pybtex.database import parse_string

    return parse_string(data_file("literature", "references.bib").read_text("utf-8"), "bibtex")


def format_references(keys: Iterable[str]) -> tuple[Reference, ...]:
    """Format the references ``keys`` (duplicates ignored), sorted as pybtex's plain style sorts.

    Parameters
    ----------
    keys : iterable of str
        Citation keys used by the report.

    Returns
    -------
    tuple of Reference
        The known keys formatted and numbered, then any unknown key as a bare entry.
    """
    from html import escape

    from pybtex.style.formatting.plain import Style

    wanted = list(dict.fromkeys(keys))
    bib = _bibliography()
    known = [bib.entries[k] for k in wanted if k in bib.entries]
    out = []
    for entry in Style().format_entries(known):
        out.append(Reference(entry.key, entry.label, entry.text.render_as("text"),
                             entry.text.render_as("html")))
    for n, key in enumerate((k for k in wanted if k not in bib.entries), start=len(out) + 1):
        note = f"{key} (cited by a literature row; not in references.bib)"
        out.append(Reference(key, str(n), note, escape(note)))
    return tuple(out)


__all__ = ["Reference", "format_references"]
