"""Unit parsing and SI conversion (actuator_design.units), checked against hand conversion factors."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.errors import UnitError
from actuator_design.units import check_dimension, normalize_unit_text, parse_unit, si_unit_for, to_si


@pytest.mark.parametrize("text, si, value, expected", [
    ("mm", "m", 12.5, 0.0125),
    ("(mm)", "m", 1.0, 1e-3),
    ("[mN]", "N", 250.0, 0.25),
    ("kN", "N", 1.5, 1500.0),
    ("kPa", "Pa", 300.0, 3.0e5),
    ("psi", "Pa", 1.0, 6894.757293168361),
    ("bar", "Pa", 2.0, 2.0e5),
    ("mm/s", "m/s", 80.0, 0.08),
    ("mm/min", "m/s", 60.0, 1e-3),
    ("ms", "s", 2.0, 2e-3),
    ("µm", "m", 3.0, 3e-6),
    ("mV", "V", 5.0, 5e-3),
    ("mA", "A", 250.0, 0.25),
    ("°C", "K", 25.0, 298.15),
    ("degC", "K", -273.15, 0.0),
    ("%", "dimensionless", 50.0, 0.5),
    ("lbf", "N", 1.0, 4.4482216152605),
])
def test_conversion_to_si(text, si, value, expected):
    unit = parse_unit(text, column="x")
    assert si_unit_for(unit) == si
    np.testing.assert_allclose(to_si(np.array([value]), unit, si), [expected], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("text, normalized", [
    ("(mm)", "mm"), ("[mN]", "mN"), (" kPa ", "kPa"), ("°C", "degC"), ("sq. mm", "mm**2"),
    ("mm²", "mm**2"), ("μm", "um"), (None, ""), ("([mm])", "mm"),
])
def test_normalize(text, normalized):
    assert normalize_unit_text(text) == normalized


@pytest.mark.parametrize("text", ["TTL", "furlongs per fortnight x", "", None, "()", "C", "F", "m/", "**"])
def test_unknown_missing_or_ambiguous_unit_names_column(text):
    with pytest.raises(UnitError) as err:
        parse_unit(text, column="Load", source="rig.csv")
    line = err.value.one_line()
    assert line.startswith("rig.csv: column 'Load'")
    assert "\n" not in line


def test_dimension_mismatch_is_refused():
    with pytest.raises(UnitError, match="cannot be converted to 'm'"):
        check_dimension(parse_unit("mN", column="AI1"), "m", column="AI1", source="x.ddf")


def test_identity_conversion_returns_values_unchanged():
    values = np.array([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(to_si(values, parse_unit("m", column="x"), "m"), values)


@pytest.mark.parametrize("text", sorted(__import__("actuator_design.units", fromlist=["x"]).SCALED_UNITS))
def test_scaled_unit_table_agrees_with_pint(text):
    """Every table entry is parsed without pint; its SI unit and factor are pint's (rtol 1e-15)."""
    from actuator_design.units import ScaledUnit, registry

    unit = parse_unit(text, column="x")
    assert isinstance(unit, ScaledUnit)
    ureg = registry()
    pint_unit = ureg.parse_units(text)
    si = si_unit_for(pint_unit)
    assert si_unit_for(unit) == si
    values = np.array([1.0, -2.5, 1234.5678])
    expected = ureg.Quantity(values, pint_unit).to(si).magnitude
    np.testing.assert_allclose(to_si(values, unit, si), expected, rtol=1e-15, atol=0)


def test_scaled_unit_of_wrong_dimension_gets_pint_message():
    with pytest.raises(UnitError, match=r"unit 'mm / s' of dimension .* cannot be converted to 'm'"):
        check_dimension(parse_unit("mm/s", column="AI0"), "m", column="AI0", source="x.csv")
