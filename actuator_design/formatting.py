"""Numbers as text for table cells, shared by the terminal tables and the reports (stdlib only)."""

from __future__ import annotations

import math


def fmt(value, digits: int = 4) -> str:
    """A value for a table cell.

    Parameters
    ----------
    value : float, int, bool, sequence or None
        ``None`` and non-finite floats give ``—``; booleans ``yes``/``no``; floats ``%g`` with
        ``digits`` significant digits; integers as they are; sequences ``[a, b]``; anything else
        ``str(value)``.
    digits : int
        Significant digits of a float.
    """
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if math.isfinite(value) else "—"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(fmt(v, digits) for v in value) + "]"
    return str(value)


def activation_text(value, unit) -> str:
    """An activation level for a cell: pressures in kPa to 4 digits (``601.8 kPa``), other drives in
    their SI unit to 6 (``12.5 V``, ``300000`` without a unit).

    Parameters
    ----------
    value : float or None
        The level in the SI unit ``unit``.
    unit : str or None
        ``"Pa"``, ``"V"``, ``"A"``, ``"K"``, ...
    """
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if unit == "Pa":
        return f"{value / 1e3:.4g} kPa"
    return f"{value:g} {unit or ''}".strip()


def labelled_values_text(labels) -> str:
    """Labelled protocol values as text: ``{"offset_s": 0.012, "pulses": 4.0}`` ->
    ``offset 0.012 s, pulses 4`` (the unit is the key's suffix: ``_s``, ``_hz``, ``_ms``, ``_mm``)."""
    units = {"s": "s", "hz": "Hz", "ms": "ms", "mm": "mm"}
    parts = []
    for key, value in (labels or {}).items():
        name, _, suffix = key.rpartition("_")
        if suffix not in units:
            name, suffix = key, ""
        number = f"{value:g}" if isinstance(value, (int, float)) else str(value)
        parts.append(f"{name.replace('_', ' ')} {number} {units.get(suffix, '')}".rstrip())
    return ", ".join(parts)
