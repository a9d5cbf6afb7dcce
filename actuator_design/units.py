"""Unit parsing and conversion to SI with pint, for columns read from test rigs.

Rig files spell units in many ways: ``mm``, ``(mm)``, ``[mN]``, ``kPa``, ``°C``, ``mm/s``, ``V``,
``sq. mm``, ``µm``. :func:`parse_unit` normalizes such a spelling and parses it with one lazily created
:class:`pint.UnitRegistry`; :func:`to_si` converts an array of values to the SI unit of its dimension.
The common bench units (``mm``, ``N``, ``mm/s``, ``kPa``, ...: decimal multiples of an SI unit, see
:data:`SCALED_UNITS`) are parsed from a table into a :class:`ScaledUnit` instead: importing pint and
building its registry takes about half a second, longer than streaming a million-row table.
A missing, unknown, ambiguous or wrongly dimensioned unit raises :class:`~actuator_design.errors.UnitError`
naming the column; no unit is ever guessed.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import numpy as np

from actuator_design.errors import UnitError

#: SI unit chosen for each dimension a bench column can have, tried in this order.
SI_UNITS = ("s", "m", "N", "m/s", "Pa", "V", "A", "K", "W", "Hz", "J", "m**2", "dimensionless")

#: Spellings that pint would read as something the user almost surely did not mean.
_AMBIGUOUS = {
    "c": "'C' is ambiguous (coulomb or degree Celsius); write 'degC' or '°C' for temperature, "
         "'coulomb' for charge",
    "f": "'F' is ambiguous (farad or degree Fahrenheit); write 'degF' or 'farad'",
}

_REPLACEMENTS = (
    (re.compile(r"°\s*C\b|º\s*C\b|℃"), "degC"),
    (re.compile(r"°\s*F\b|º\s*F\b|℉"), "degF"),
    (re.compile(r"°|º"), "degree"),
    (re.compile(r"[µμ]"), "u"),
    (re.compile(r"Ω"), "ohm"),
    (re.compile(r"²"), "**2"),
    (re.compile(r"³"), "**3"),
    (re.compile(r"%"), "percent"),
    (re.compile(r"\bsq\.?\s*(\w+)"), r"\1**2"),
    (re.compile(r"\bcu\.?\s*(\w+)"), r"\1**3"),
)


#: Normalized spelling -> (SI unit, exact factor to it) for the usual bench units; pint is not needed
#: for these (tests check every entry against pint). Any other spelling goes to pint.
SCALED_UNITS = {
    "s": ("s", 1.0), "ms": ("s", 1e-3), "us": ("s", 1e-6), "min": ("s", 60.0),
    "m": ("m", 1.0), "cm": ("m", 1e-2), "mm": ("m", 1e-3), "um": ("m", 1e-6),
    "N": ("N", 1.0), "kN": ("N", 1e3), "mN": ("N", 1e-3), "uN": ("N", 1e-6),
    "m/s": ("m/s", 1.0), "cm/s": ("m/s", 1e-2), "mm/s": ("m/s", 1e-3), "um/s": ("m/s", 1e-6),
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6), "bar": ("Pa", 1e5), "mbar": ("Pa", 1e2),
    "V": ("V", 1.0), "mV": ("V", 1e-3), "A": ("A", 1.0), "mA": ("A", 1e-3),
}


@dataclass(frozen=True)
class ScaledUnit:
    """A unit from :data:`SCALED_UNITS`: an exact multiple ``factor`` of the SI unit ``si_unit``.

    Accepted wherever a :class:`pint.Unit` from :func:`parse_unit` is (``format(unit, "~")`` gives
    its spelling); :meth:`pint_unit` gives the pint equivalent where pint is needed after all.
    """

    text: str
    si_unit: str
    factor: float

    def pint_unit(self):
        """The same unit parsed by pint."""
        return registry().parse_units(self.text)

    def __format__(self, spec: str) -> str:
        return self.text

    def __str__(self) -> str:
        return self.text


def _pint(unit):
    return unit.pint_unit() if isinstance(unit, ScaledUnit) else unit


@functools.lru_cache(maxsize=1)
def registry():
    """Return the package's single :class:`pint.UnitRegistry`, created on first use."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def normalize_unit_text(text: str | None) -> str:
    """Strip brackets, parentheses and blanks around a unit and spell special symbols for pint.

    Parameters
    ----------
    text : str or None
        A unit as written in a file: ``"(mm)"``, ``"[mN]"``, ``" kPa "``, ``"°C"``.

    Returns
    -------
    str
        The unit for pint (``"mm"``, ``"mN"``, ``"kPa"``, ``"degC"``); ``""`` when there is none.
    """
    if text is None:
        return ""
    unit = str(text).strip()
    while len(unit) >= 2 and unit[0] + unit[-1] in ("()", "[]", "{}", "<>"):
        unit = unit[1:-1].strip()
    for pattern, replacement in _REPLACEMENTS:
        unit = pattern.sub(replacement, unit)
    return unit


#: A unit each tidy column can be written in, for the hint of a missing unit.
EXAMPLE_UNITS = {"time": ("time", "s"), "length": ("length", "mm"), "force": ("force", "N"),
                 "velocity": ("velocity", "mm/s"), "activation": ("drive (pressure, voltage, current, temperature)",
                                                              "kPa")}


def parse_unit(text: str | None, *, column: str, source=None, needs: str | None = None, header: str | None = None):
    """Parse a unit string into a :class:`ScaledUnit` or a :class:`pint.Unit`.

    Parameters
    ----------
    text : str or None
        The unit as written in the file or the mapping.
    column : str
        Column (channel) the unit belongs to, named in error messages.
    source : path-like, optional
        File the column comes from, named in error messages.
    needs : str, optional
        The tidy column it feeds (``"time"``, ``"force"``, ...): the hint of a missing unit names that
        dimension and one of its units (:data:`EXAMPLE_UNITS`).
    header : str, optional
        The column's name as written in the file, for the hint (default ``column``).

    Returns
    -------
    ScaledUnit or pint.Unit
        A :class:`ScaledUnit` for the spellings in :data:`SCALED_UNITS`, else the pint unit.

    Raises
    ------
    UnitError
        The unit is missing, unknown to pint or ambiguous.
    """
    unit = normalize_unit_text(text)
    if not unit:
        dimension, example = EXAMPLE_UNITS.get(needs, ("", "unit"))
        name = header or column
        needed = f"; it needs a {dimension} unit" if dimension else ""
        mapped = f"{needs}={name}[{example}]" if needs else f"{name}[{example}]"
        raise UnitError(f"column '{column}' has no unit{needed}: write it in the header like '{name} [{example}]' "
                        f"or give it in the mapping like {mapped} or in the rig profile",
                        source=source, where=f"column '{column}'")
    if unit.lower() in _AMBIGUOUS:
        raise UnitError(f"column '{column}': unit {_AMBIGUOUS[unit.lower()]}", source=source,
                        where=f"column '{column}'")
    if unit in SCALED_UNITS:
        return ScaledUnit(unit, *SCALED_UNITS[unit])
    try:
        parsed = registry().parse_units(unit)
    except Exception as exc:  # pint raises several unrelated types for malformed text
        raise UnitError(f"column '{column}' has unknown unit '{text}' ({type(exc).__name__}); "
                        "use a unit pint understands such as mm, N, mN, kPa, V, A, degC, mm/s",
                        source=source, where=f"column '{column}'") from None
    return parsed


def si_unit_for(unit) -> str:
    """Return the SI unit (from :data:`SI_UNITS`) with the same dimension as ``unit``.

    Parameters
    ----------
    unit : ScaledUnit or pint.Unit

    Returns
    -------
    str
        For example ``"m"`` for mm, ``"N"`` for mN, ``"Pa"`` for psi, ``"K"`` for degC; for any other
        dimension the unit's SI base-unit expression.
    """
    if isinstance(unit, ScaledUnit):
        return unit.si_unit
    ureg = registry()
    dims = ureg.Quantity(1, unit).dimensionality
    for candidate in SI_UNITS:
        if ureg.Quantity(1, candidate).dimensionality == dims:
            return candidate
    return f"{ureg.Quantity(1, unit).to_base_units().units:~}"


def check_dimension(unit, expected_si: str, *, column: str, source=None) -> None:
    """Raise :class:`UnitError` when ``unit`` cannot be converted to ``expected_si``.

    Parameters
    ----------
    unit : ScaledUnit or pint.Unit
        Parsed unit of the column.
    expected_si : str
        SI unit the tidy column is stored in (``"m"``, ``"N"``, ``"s"``, ``"m/s"``).
    column, source
        Named in the message.
    """
    if isinstance(unit, ScaledUnit):
        if unit.si_unit == expected_si:
            return
        unit = unit.pint_unit()
    ureg = registry()
    if ureg.Quantity(1, unit).dimensionality != ureg.Quantity(1, expected_si).dimensionality:
        raise UnitError(f"column '{column}' has unit '{unit:~}' of dimension "
                        f"{ureg.Quantity(1, unit).dimensionality}, which cannot be converted to "
                        f"'{expected_si}'; map a channel of the right kind or correct its unit",
                        source=source, where=f"column '{column}'")


def to_si(values, unit, si_unit: str) -> np.ndarray:
    """Convert ``values`` in ``unit`` to ``si_unit``, handling offset units such as degC.

    Parameters
    ----------
    values : array_like of float
    unit : ScaledUnit or pint.Unit
        Unit of ``values``.
    si_unit : str
        Target unit of the same dimension (see :func:`si_unit_for`).

    Returns
    -------
    numpy.ndarray of float64
    """
    array = np.asarray(values, dtype=np.float64)
    if isinstance(unit, ScaledUnit) and unit.si_unit == si_unit:
        return array if unit.factor == 1.0 else array * unit.factor
    unit = _pint(unit)
    ureg = registry()
    if unit == ureg.parse_units(si_unit):
        return array
    return np.asarray(ureg.Quantity(array, unit).to(si_unit).magnitude, dtype=np.float64)


def dimension_name(unit) -> str:
    """A short human name of the unit's dimension, for tables: ``length``, ``force``, ``pressure``."""
    names = {"s": "time", "m": "length", "N": "force", "m/s": "velocity", "Pa": "pressure",
             "V": "voltage", "A": "current", "K": "temperature", "W": "power", "Hz": "frequency",
             "J": "energy", "m**2": "area", "dimensionless": "dimensionless"}
    return names.get(si_unit_for(unit), str(registry().Quantity(1, _pint(unit)).dimensionality))
