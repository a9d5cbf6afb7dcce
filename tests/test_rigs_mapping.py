"""Channel mapping: defaults, --map items, TOML rig profiles (gear ratio, zero offset, sign), validation."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.errors import InputFileError, UnitError, UsageError, ValidationError
from actuator_design.work.rigs import inspect_rig, load_profile, profile_to_toml, read_bench
from actuator_design.work.rigs.bench import prepare
from actuator_design.work.rigs.mapping import parse_map_items

import rig_fixtures as F

RTOL = 1e-12


@pytest.fixture()
def rig_csv(tmp_path):
    return F.write_rig_named_csv(tmp_path / "daq.csv")


def test_defaults_by_name_and_unit(rig_csv):
    df = read_bench(rig_csv)
    mapping = {m["column"]: (m["channel"], m["origin"]) for m in df.attrs["actuator_design"]["mapping"]}
    assert mapping["length"][0] == "AI0" and "length units" in mapping["length"][1]
    assert mapping["force"][0] == "AI1"
    assert mapping["activation"] == ("Pressure", "default: named 'Pressure'")
    assert mapping["velocity"][0] == "V_raw"
    assert "time" not in df.columns  # t_ms is not a time name and time is never mapped by unit alone


def test_map_items_and_shortening_sign(rig_csv, tmp_path):
    profile = tmp_path / "rig.toml"
    profile.write_text('shortening_velocity = "negative"\n')
    df = read_bench(rig_csv, mapping="time=t_ms length=AI0 force=AI1", profile=profile)
    expected = F.expected_tidy(("time", "length", "force", "velocity", "activation"))
    np.testing.assert_allclose(df.to_numpy(), expected.to_numpy(), rtol=RTOL, atol=1e-15)


def test_profile_gear_ratio_zero_offset_and_sign(rig_csv, tmp_path):
    profile = tmp_path / "rig.toml"
    profile.write_text(
        'name = "lever rig"\n'
        "[columns.length]\nchannel = \"AI0\"\nzero_offset = 140.0\ngear_ratio = 0.5\n"
        "[columns.force]\nchannel = \"AI1\"\nunit = \"N\"\ngear_ratio = 2.0\nsign = -1\n"
        "[columns.time]\nchannel = \"t_ms\"\n")
    df = read_bench(rig_csv, profile=profile)
    rec = F.reference_recording()
    # physical = sign * gear_ratio * (raw - zero_offset) in the channel unit, then SI.
    np.testing.assert_allclose(df["length"], 0.5 * (rec["length"] - 140.0) * 1e-3, rtol=RTOL)
    np.testing.assert_allclose(df["force"], -2.0 * rec["force"], rtol=RTOL)
    np.testing.assert_allclose(df["time"], rec["time"], rtol=RTOL)


def test_unit_override_in_map_item(rig_csv):
    df = read_bench(rig_csv, mapping=["force=AI1[kN]"])
    np.testing.assert_allclose(df["force"], F.reference_recording()["force"] * 1e3, rtol=RTOL)
    assert any("replaces the file's 'N'" in n for n in df.attrs["actuator_design"]["notes"])


def test_saved_profile_reproduces_import(rig_csv, tmp_path):
    prepared, _ = prepare(rig_csv, mapping="time=t_ms", profile={"shortening_velocity": "negative"})
    saved = prepared[0].plan.to_profile()
    path = tmp_path / "saved.toml"
    path.write_text(profile_to_toml(saved))
    assert load_profile(path) == saved
    first = read_bench(rig_csv, mapping="time=t_ms", profile={"shortening_velocity": "negative"})
    again = read_bench(rig_csv, profile=path)
    np.testing.assert_array_equal(first.to_numpy(), again.to_numpy())


@pytest.mark.parametrize("text, field", [
    ("colour = 1\n", "colour"),
    ("[columns.force]\nchannel = \"AI1\"\ngear_ratio = \"abc\"\n", "columns.force.gear_ratio"),
    ("[columns.force]\nchannel = \"AI1\"\ngear_ratio = 0\n", "columns.force.gear_ratio"),
    ("[columns.force]\nchannel = \"AI1\"\nsign = 2\n", "columns.force.sign"),
    ("[columns.lenght]\nchannel = \"AI0\"\n", "columns.lenght"),
    ("sample_rate_hz = -5\n", "sample_rate_hz"),
    ("format = \"matlab\"\n", "format"),
    ("shortening_velocity = \"up\"\n", "shortening_velocity"),
])
def test_profile_errors_name_the_field(tmp_path, text, field):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValidationError) as err:
        load_profile(path)
    line = err.value.one_line()
    assert line.startswith(f"{path}: field '{field}")
    assert "fix" in line and "\n" not in line


def test_invalid_toml_is_an_input_file_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[columns.force\n")
    with pytest.raises(InputFileError, match="not valid TOML"):
        load_profile(path)


def test_map_to_missing_channel_lists_channels(rig_csv):
    with pytest.raises(ValidationError) as err:
        read_bench(rig_csv, mapping="force=AI9")
    assert "AI9" in err.value.one_line() and "AI0, AI1" in err.value.one_line()


@pytest.mark.parametrize("items", ["lenght=AI0", "length", "=AI0"])
def test_bad_map_items_are_usage_errors(items):
    with pytest.raises(UsageError):
        parse_map_items(items)


def test_map_items_forms():
    assert parse_map_items("length=AI0 force=Standard force[kN], activation=Pressure") == {
        "length": ("AI0", None), "force": ("Standard force", "kN"), "activation": ("Pressure", None)}
    assert parse_map_items({"length": "AI0"}) == {"length": ("AI0", None)}


def test_mapped_column_without_unit_is_refused(tmp_path):
    path = tmp_path / "nounits.csv"
    path.write_text("time [s],length,force [N]\n0,1,2\n0.1,1,2\n")
    with pytest.raises(UnitError) as err:
        read_bench(path)
    assert "column 'length'" in err.value.one_line() and "no unit" in err.value.one_line()


def test_wrong_dimension_is_refused(tmp_path):
    path = tmp_path / "dim.csv"
    path.write_text("time [s],length [N],force [N]\n0,1,2\n0.1,1,2\n")
    with pytest.raises(UnitError, match="cannot be converted to 'm'"):
        read_bench(path)


def test_ambiguous_default_is_not_guessed(tmp_path):
    path = tmp_path / "two.csv"
    path.write_text("time [s],A [mm],B [mm],F [N]\n0,1,2,3\n0.1,1,2,3\n")
    df = read_bench(path)
    assert "length" not in df.columns
    info = inspect_rig(path)
    assert info["unmapped"]["length"].startswith("ambiguous: A, B")


@pytest.mark.parametrize(("label", "unit"), [("Druck [kPa]", "Pa"), ("Supply pressure [bar]", "Pa"), ("Valve [V]", "V")])
def test_a_drive_is_the_activation_by_its_unit(tmp_path, label, unit):
    """A channel named unlike any default but the only one in a drive's units is the activation."""
    import pandas as pd

    from actuator_design.work.rigs import read_bench

    path = tmp_path / "holds.csv"
    pd.DataFrame({"length [mm]": [100.0, 110.0, 120.0], "force [N]": [1.0, 2.0, 3.0], label: [2.0, 2.0, 2.0]}) \
        .to_csv(path, index=False)
    table = read_bench(path)
    meta = table.attrs["actuator_design"]
    assert "activation" in table.columns and meta["activation_unit"] == unit
    origin = next(m["origin"] for m in meta["mapping"] if m["column"] == "activation")
    assert origin.startswith("default: only input in a drive's")
