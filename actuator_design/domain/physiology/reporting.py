"""Shared pieces of the physiology results' self-reporting (HTML from the text report and the frame)."""

from __future__ import annotations

import html

SCHEMA_VERSION = 1


class SelfReporting:
    """Mixin: ``_repr_html_`` from ``report()`` and ``to_frame()``, which the class defines."""

    def _repr_html_(self) -> str:
        """The text report and the tidy frame as HTML (for notebooks)."""
        return f"<pre>{html.escape(self.report())}</pre>" + self.to_frame().to_html(index=False)


def new_axes(ax):
    """``ax``, or the axes of a new matplotlib figure (matplotlib imported only here)."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(7, 4))[1]


def plain(value):
    """A JSON-ready Python scalar from a numpy scalar (trial ids, indices)."""
    return value.item() if hasattr(value, "item") else value
