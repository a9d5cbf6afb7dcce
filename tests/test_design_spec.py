"""Design files: field-level validation, braid geometry derivation, round trip through TOML."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from actuator_design.domain.design import (
    MAX_BRAID_ANGLE_DEG, MAX_SONIC_CONDUCTANCE_DM3_S_BAR, MAX_SUPPLY_PRESSURE_KPA, MIN_BRAID_ANGLE_DEG,
    MIN_REST_FORCE_RATIO, ZERO_FORCE_BRAID_ANGLE_DEG, Design, design_from_mapping, design_to_toml, load_design,
)
from actuator_design.errors import InputFileError, ValidationError
from actuator_design.resources import data_file


def _base(**muscle):
    m = {"rest_length_mm": 300.0, "diameter_mm": 14.0, "braid_angle_deg": 22.0}
    m.update(muscle)
    return {"muscle": {k: v for k, v in m.items() if v is not None},
            "drive": {"max_pressure_kpa": 500.0, "sonic_conductance_dm3_s_bar": 0.5, "critical_pressure_ratio": 0.3}}


def _error(data) -> ValidationError:
    with pytest.raises(ValidationError) as info:
        design_from_mapping(data, source="design.toml")
    return info.value


@pytest.mark.parametrize("angle", [95.0, 90.0, 0.0, -5.0])
def test_braid_angle_outside_open_interval_names_the_field(angle):
    err = _error(_base(braid_angle_deg=angle))
    assert err.one_line().startswith("design.toml: field 'muscle.braid_angle_deg': must be between 0 and 90")
    assert f"(got {angle:g})" in err.one_line()


def test_braid_angle_that_cannot_pull_is_refused():
    err = _error(_base(braid_angle_deg=60.0))
    assert err.where == "field 'muscle.braid_angle_deg'"
    assert "54.74" in err.message and "would not pull" in err.message


def test_angle_limit_is_where_the_rest_force_is_one_percent_of_the_end_pressure_force():
    # independent: Tondu & Lopez at eps = 0, F / (pi r0^2 P) = 3/tan^2 - 1/sin^2, at the limit angle
    a = math.radians(MAX_BRAID_ANGLE_DEG)
    assert 3 / math.tan(a) ** 2 - 1 / math.sin(a) ** 2 == pytest.approx(MIN_REST_FORCE_RATIO, rel=1e-12)
    assert MAX_BRAID_ANGLE_DEG == pytest.approx(54.60, abs=0.005)


@pytest.mark.parametrize("angle", [54.7356, 54.74, MAX_BRAID_ANGLE_DEG + 1e-3, ZERO_FORCE_BRAID_ANGLE_DEG - 1e-9])
def test_degenerate_braid_is_refused_in_one_line_as_at_zero_force(angle):
    err = _error(_base(braid_angle_deg=angle))
    line = err.one_line()
    assert line.startswith("design.toml: field 'muscle.braid_angle_deg': the rest braid angle")
    assert "not below 54.60°" in line and "\n" not in line


def test_braid_just_below_the_limit_is_accepted():
    design = design_from_mapping(_base(braid_angle_deg=MAX_BRAID_ANGLE_DEG - 1e-3))
    assert design.muscle.braid_angle_deg < MAX_BRAID_ANGLE_DEG


def test_degenerate_braid_given_by_threads_names_the_thread_length():
    # B = L0 / cos(54.7356 deg): the thread pair gives the degenerate angle
    b = 300.0 / math.cos(math.radians(54.7356))
    err = _error(_base(braid_angle_deg=None, diameter_mm=None, thread_length_mm=b, turns=3.0))
    assert err.where == "field 'muscle.thread_length_mm'"


@pytest.mark.parametrize("key, value, text", [
    ("rest_length_mm", -300.0, "must be > 0 (got -300)"),
    ("diameter_mm", 0.0, "must be > 0 (got 0)"),
    ("correction_factor", 0.5, "must be >= 1 (got 0.5)"),
    ("braid_angle_deg", "22", "must be a number"),
])
def test_out_of_range_muscle_values(key, value, text):
    err = _error(_base(**{key: value}))
    assert err.where == f"field 'muscle.{key}'"
    assert text in err.message


def test_unknown_keys_are_named_at_any_level():
    data = _base()
    data["muscle"]["colour"] = "red"
    assert _error(data).where == "field 'muscle.colour'"
    data = _base()
    data["pump"] = {}
    assert "unknown key" in _error(data).one_line() and _error(data).where == "field 'pump'"


def test_missing_required_field():
    data = _base()
    del data["drive"]["critical_pressure_ratio"]
    err = _error(data)
    assert err.where == "field 'drive.critical_pressure_ratio'" and err.message == "is required"


def test_the_old_speed_limit_is_refused_naming_the_valve_keys():
    data = _base()
    data["drive"]["max_velocity_mm_s"] = 1500.0
    err = _error(data)
    assert err.where == "field 'drive.max_velocity_mm_s'"
    assert "sonic_conductance_dm3_s_bar" in err.message and "critical_pressure_ratio" in err.message


@pytest.mark.parametrize("drive, given", [({}, "none"),
                                          ({"sonic_conductance_m3_s_pa": 5e-9}, "sonic_conductance_dm3_s_bar, "
                                                                                "sonic_conductance_m3_s_pa")])
def test_exactly_one_valve_conductance(drive, given):
    data = _base()
    del data["drive"]["sonic_conductance_dm3_s_bar"]
    data["drive"].update(drive)
    if drive:
        data["drive"]["sonic_conductance_dm3_s_bar"] = 0.5
    err = _error(data)
    assert err.where == "field 'drive.sonic_conductance_dm3_s_bar'" and f"(given: {given})" in err.message


@pytest.mark.parametrize("pressure", [MAX_SUPPLY_PRESSURE_KPA * (1 + 1e-9), 1e4, 1e9])
def test_a_supply_beyond_a_pneumatic_drive_is_refused(pressure):
    data = _base()
    data["drive"]["max_pressure_kpa"] = pressure
    err = _error(data)
    assert err.where == "field 'drive.max_pressure_kpa'"
    assert "at most 1600 kPa (16 bar" in err.message and f"not {pressure:g} kPa" in err.message


@pytest.mark.parametrize("angle, widen", [(0.001, "4.68e+04"), (MIN_BRAID_ANGLE_DEG * (1 - 1e-9), "4.7")])
def test_a_braid_too_flat_to_widen_as_it_contracts_is_refused(angle, widen):
    """Contracting to 54.74 deg, a braid widens by sin(54.74 deg)/sin(alpha0): 47,000 times at 0.001 deg."""
    err = _error(_base(braid_angle_deg=angle))
    assert err.where == "field 'muscle.braid_angle_deg'"
    assert f"below {MIN_BRAID_ANGLE_DEG:g}°" in err.message and f"widen {widen} times" in err.message
    assert math.sin(math.radians(54.7356)) / math.sin(math.radians(0.001)) == pytest.approx(4.68e4, rel=1e-3)
    assert design_from_mapping(_base(braid_angle_deg=MIN_BRAID_ANGLE_DEG)).muscle.braid_angle_deg == 10.0


def test_a_bladder_wall_that_leaves_no_chamber_is_refused():
    err = _error(_base(bladder_wall_mm=7.0))                # the radius of the 14 mm muscle
    assert err.where == "field 'muscle.bladder_wall_mm'" and "leaves no chamber in a 14 mm muscle" in err.message
    assert design_from_mapping(_base(bladder_wall_mm=6.9)).muscle.bladder_wall_mm == 6.9


@pytest.mark.parametrize("key, value", [("sonic_conductance_dm3_s_bar", 1e9),
                                        ("sonic_conductance_dm3_s_bar", MAX_SONIC_CONDUCTANCE_DM3_S_BAR * 1.001),
                                        ("sonic_conductance_m3_s_pa", 1.001e-6)])
def test_a_valve_beyond_a_pneumatic_one_is_refused(key, value):
    data = _base()
    del data["drive"]["sonic_conductance_dm3_s_bar"]
    data["drive"][key] = value
    err = _error(data)
    assert err.where == f"field 'drive.{key}'" and "beyond a pneumatic valve: at most 100 dm³/(s bar)" in err.message


def test_the_highest_pneumatic_supply_is_accepted():
    data = _base()
    data["drive"]["max_pressure_kpa"] = MAX_SUPPLY_PRESSURE_KPA
    assert design_from_mapping(data).drive.max_pressure_kpa == MAX_SUPPLY_PRESSURE_KPA


def test_conductance_in_the_catalogue_unit_equals_the_si_key():
    """1 dm^3/(s bar) = 1e-3 m^3 / (s 1e5 Pa) = 1e-8 m^3/(s Pa)."""
    si = _base()
    del si["drive"]["sonic_conductance_dm3_s_bar"]
    si["drive"]["sonic_conductance_m3_s_pa"] = 0.5e-8
    assert design_from_mapping(si).drive.sonic_conductance == pytest.approx(
        design_from_mapping(_base()).drive.sonic_conductance, rel=1e-15)
    assert design_from_mapping(_base()).drive.sonic_conductance == pytest.approx(0.5 * 1e-3 / 1e5, rel=1e-15)


def test_degressive_damper_needs_its_cracking_force():
    data = _base()
    data["damper"] = {"type": "degressive", "piston_area_mm2": 314.0, "orifice_area_mm2": 4.0}
    assert _error(data).where == "field 'damper.cracking_force_n'"
    data["damper"]["cracking_force_n"] = 300.0
    assert design_from_mapping(data).damper.orifice_coefficient > 0


def test_thread_length_and_turns_give_the_same_geometry():
    """B = L0/cos(alpha0) and N = B sin(alpha0)/(pi D), computed here by hand."""
    L0, D, alpha = 300.0, 14.0, math.radians(22.0)
    B = L0 / math.cos(alpha)
    N = B * math.sin(alpha) / (math.pi * D)
    by_angle = design_from_mapping(_base())
    by_thread = design_from_mapping(_base(diameter_mm=None, braid_angle_deg=None, thread_length_mm=B, turns=N))
    for d in (by_angle, by_thread):
        assert d.muscle.braid_angle_rad == pytest.approx(alpha, rel=1e-12)
        assert d.muscle.diameter_m == pytest.approx(D * 1e-3, rel=1e-12)
        assert d.muscle.thread_length_m == pytest.approx(B * 1e-3, rel=1e-12)
        assert d.muscle.turn_count == pytest.approx(N, rel=1e-12)
    design_from_mapping(_base(thread_length_mm=B, turns=N))       # all four, consistent
    err = _error(_base(thread_length_mm=B, turns=N * 1.1))
    assert err.where == "field 'muscle.diameter_mm'" and "disagrees" in err.message


def test_incomplete_or_impossible_braid_geometry():
    assert "incomplete" in _error(_base(braid_angle_deg=None)).message
    err = _error(_base(diameter_mm=None, braid_angle_deg=None, thread_length_mm=250.0, turns=3.0))
    assert err.where == "field 'muscle.thread_length_mm'" and "must exceed rest_length_mm" in err.message


@pytest.mark.parametrize("damper, field, text", [
    ({"type": "linear"}, "coefficient_n_s_per_m", "is required"),
    ({"type": "orifice", "piston_area_mm2": 314.0}, "orifice_area_mm2", "is required"),
    ({"type": "orifice", "piston_area_mm2": 3.0, "orifice_area_mm2": 4.0}, "orifice_area_mm2", "smaller"),
    ({"type": "linear", "coefficient_n_s_per_m": 10.0, "orifice_area_mm2": 4.0}, "orifice_area_mm2",
     "does not apply"),
    ({"type": "viscous"}, "type", "must be one of"),
    ({"type": "orifice", "coefficient_n_s2_per_m2": 100.0, "discharge_coefficient": 1.5},
     "discharge_coefficient", "must be <= 1"),
])
def test_damper_rules(damper, field, text):
    err = _error({**_base(), "damper": damper})
    assert err.where == f"field 'damper.{field}'"
    assert text in err.message


def test_orifice_coefficient_from_geometry():
    """c_q = rho A_p^3 / (2 C_d^2 A_o^2), by hand for 314 mm^2 / 4 mm^2 of oil."""
    d = design_from_mapping({**_base(), "damper": {"type": "orifice", "piston_area_mm2": 314.0,
                                                   "orifice_area_mm2": 4.0}})
    assert d.damper.orifice_coefficient == pytest.approx(870 * 314e-6 ** 3 / (2 * 0.61 ** 2 * 4e-6 ** 2), rel=1e-12)
    assert d.damper.linear_coefficient == 0.0


def test_mass_estimate_by_hand():
    d = design_from_mapping(_base())
    bladder = math.pi * 0.014 * 0.3 * 0.0016 * 1100
    sleeve = math.pi * 0.014 * 0.3 * 0.12
    assert d.mass_kg == pytest.approx(bladder + sleeve + 0.040, rel=1e-12)
    measured = design_from_mapping(_base(mass_g=55.0))
    assert measured.mass_kg == pytest.approx(0.055)


@pytest.mark.parametrize("name", ["bare_mckibben.toml", "damped_mckibben.toml"])
def test_shipped_examples_load_and_round_trip(name, tmp_path):
    design = load_design(Path(str(data_file("designs", name))))
    assert isinstance(design, Design)
    out = tmp_path / "again.toml"
    out.write_text(design_to_toml(design, header="round trip\nsecond line"), encoding="utf-8")
    again = load_design(out)
    assert again == design
    assert out.read_text(encoding="utf-8").startswith("# round trip\n# second line\n")


def test_file_errors(tmp_path):
    with pytest.raises(InputFileError, match="file not found"):
        load_design(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[muscle\n", encoding="utf-8")
    with pytest.raises(InputFileError, match="not valid TOML"):
        load_design(bad)
    named = tmp_path / "my_muscle.toml"
    named.write_text(design_to_toml(design_from_mapping(_base())).replace('name = "design"\n', ""),
                     encoding="utf-8")
    assert load_design(named).name == "my_muscle"
