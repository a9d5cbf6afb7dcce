"""pandas DataFrames from a notebook as tidy tables in SI, with their units made explicit.

A DataFrame's units come from its column labels (``length [mm]``, ``force (N)``, ``velocity / mm/s``)
or from its ``attrs``, as :func:`~actuator_design.work.rigs.read_bench` writes them (a table it read is
already tidy and in SI). A measured column without a unit is refused unless the caller states
``units="SI"``: millimetres are never silently read as metres. Units are converted with pint, once
(:mod:`actuator_design.units`).
"""

from __future__ import annotations

import numpy as np

from actuator_design.errors import UnitError, ValidationError
from actuator_design.work.rigs import textparse, tidy

#: The unit to show in the hint for a column that has none.
_HINTS = {"time": "s", "length": "mm", "force": "N", "velocity": "mm/s", "activation": "kPa"}


def is_tidy(frame) -> bool:
    """True for a table :func:`~actuator_design.work.rigs.read_bench` made (tidy, SI, metadata in attrs)."""
    meta = frame.attrs.get(tidy.ATTRS_KEY) if hasattr(frame, "attrs") else None
    return isinstance(meta, dict) and "units" in meta and "reader" in meta


def _column_si(label, name: str, unit, values, units, source):
    """One measured column's values in SI and that SI unit."""
    from actuator_design.units import check_dimension, parse_unit, si_unit_for, to_si

    if unit is None:
        if units != "SI":
            raise UnitError(f"column {str(label)!r} has no unit, so millimetres could be taken for metres; "
                            f"label it like '{name} [{_HINTS[name]}]', or pass units=\"SI\" if the values are "
                            f"in {tidy.SI_UNITS.get(name, 'SI units')}", source=source, where=f"column {str(label)!r}")
        return values, tidy.SI_UNITS.get(name)
    parsed = parse_unit(unit, column=str(label), source=source)
    if name in tidy.SI_UNITS:
        check_dimension(parsed, tidy.SI_UNITS[name], column=str(label), source=source)
    si = si_unit_for(parsed)
    return to_si(values, parsed, si), si


def tidy_frame(frame, *, units: str | None = None, source: str = "DataFrame"):
    """A DataFrame as a tidy table in SI with its metadata, ready for the pipeline's stages.

    Parameters
    ----------
    frame : pandas.DataFrame
        Columns named after the tidy columns (``time``, ``length``, ``force``, ``velocity``,
        ``activation``, ``stim``, ``trial``), each with its unit in the label; other columns are left out.
    units : {None, "SI"}
        ``"SI"`` states that columns without a unit are in SI (s, m, N, m/s; activation in its SI unit).
    source : str
        The name messages and provenance give the table.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    UnitError
        A measured column without a unit (and no ``units="SI"``), an unknown or wrong-dimension unit.
    ValidationError
        No force column, or a missing or infinite value.
    """
    import pandas as pd

    if is_tidy(frame):
        return frame
    if units not in (None, "SI"):
        raise ValidationError(f"units={units!r} is not understood; give units=\"SI\" or label the columns with "
                              "their units", source=source)
    columns, units_in, activation_unit = {}, {}, None
    for label in frame.columns:
        name, unit = textparse.split_label(str(label))
        name = name.strip().lower()
        if name not in tidy.COLUMNS or name in columns:
            continue
        values = np.asarray(frame[label], dtype=float)
        if name not in tidy.UNITLESS:
            values, si = _column_si(label, name, unit, values, units, source)
            units_in[name] = unit or si
            activation_unit = si if name == "activation" else activation_unit
        tidy.check_values(name, values, source=source, locate=lambda i: f"row {i}")
        columns[name] = values
    if "force" not in columns:
        raise ValidationError("the DataFrame has no 'force' column; name one 'force [N]'", source=source)
    out = pd.DataFrame(columns, columns=tidy.ordered(columns))
    out.attrs = {tidy.ATTRS_KEY: {"source": source, "reader": "dataframe", "units": units_in,
                                  "activation_unit": activation_unit, "protocol": [], "notes": []}}
    return out


__all__ = ["is_tidy", "tidy_frame"]
