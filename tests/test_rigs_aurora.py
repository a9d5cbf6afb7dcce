"""Aurora DMC .ddf import: the real twitch.ddf (from ../shared, skipped when absent) and own fixtures."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from actuator_design.work.rigs import inspect_rig, read_bench

import rig_fixtures as F

TWITCH = Path(__file__).resolve().parents[2] / "shared" / "rig-samples" / "aurora-dmc" / "twitch.ddf"
needs_twitch = pytest.mark.skipif(not TWITCH.exists(), reason="../shared/rig-samples not present")


@pytest.fixture(scope="module")
def twitch():
    return read_bench(TWITCH)


@needs_twitch
def test_twitch_rate_count_and_time_step(twitch):
    meta = twitch.attrs["actuator_design"]
    # Header: "Sample Frequency (Hz): 10000"; the protocol stops at 0.4 s -> 4000 samples (0..3999);
    # the file's last row (sample 4000, all channels exactly 0 V) is DMC's end-of-record row.
    assert meta["sample_rate_hz"] == 10000.0
    assert len(twitch) == 4000 == round(meta["protocol"][-1]["wait_s"] * meta["sample_rate_hz"])
    np.testing.assert_allclose(np.diff(twitch["time"]), 1e-4, rtol=1e-9)
    assert twitch["time"].iloc[0] == 0.0
    assert twitch["time"].iloc[-1] == pytest.approx(0.3999, abs=1e-12)
    assert list(twitch.columns) == ["time", "length", "force", "stim"]


@needs_twitch
@pytest.mark.parametrize("sample, ai0_volts, ai1_volts, stim", [
    (0, -6.004655, 0.446521, 0),      # line 24 of the file
    (1000, -6.002075, 0.447811, 0),   # line 1024
    (1001, -6.006591, 0.448134, 1),   # line 1025: first stimulus sample
    (3999, -5.999816, 0.442973, 0),   # line 4023: last sample
])
def test_twitch_rows_by_hand(twitch, sample, ai0_volts, ai1_volts, stim):
    # Calibration block: AI0 mm, 1.000000 mm/V, offset 0 V; AI1 mN, 500.000000 mN/V, offset 0 V.
    row = twitch.iloc[sample]
    assert row["time"] == pytest.approx(sample / 10000.0, abs=1e-15)
    assert row["length"] == pytest.approx((ai0_volts + 0.0) * 1.0 / 1000.0, rel=1e-12)   # mm -> m
    assert row["force"] == pytest.approx((ai1_volts + 0.0) * 500.0 / 1000.0, rel=1e-12)  # mN -> N
    assert row["stim"] == stim


@needs_twitch
def test_twitch_metadata(twitch):
    meta = twitch.attrs["actuator_design"]
    assert meta["source"] == "twitch.ddf"
    assert meta["sha256"] == hashlib.sha256(TWITCH.read_bytes()).hexdigest()
    assert meta["reader"] == "aurora_ddf"
    assert meta["units"] == {"length": "mm", "force": "mN"}
    assert meta["calibration"]["AI1"] == {"units": "mN", "scale_units_per_volt": 500.0,
                                          "offset_volts": 0.0, "tads": 0.0}
    assert meta["protocol"][0]["action"] == "Stimulus-Twitch"
    assert meta["protocol"][0]["parameter_values"] == [0.1, 0.2]
    assert meta["protocol"][1]["action"] == "Stop"
    assert meta["header"]["Reference Force"] == "NaN mN"
    assert {m["column"]: m["channel"] for m in meta["mapping"]} == {"length": "AI0", "force": "AI1",
                                                                   "stim": "Stim"}


@needs_twitch
def test_twitch_inspect(twitch):
    info = inspect_rig(TWITCH)
    assert info["format"] == "aurora_ddf"
    assert info["n_samples"] == 4000
    assert info["duration_s"] == pytest.approx(0.4, rel=1e-12)
    units = {c["name"]: c["unit"] for c in info["channels"]}
    assert units["AI0"] == "mm" and units["AI1"] == "mN" and units["AO0"] == "mm"
    assert info["ranges"]["force"]["max"] == pytest.approx(twitch["force"].max(), rel=1e-12)


def test_fixture_matches_hand_arithmetic(tmp_path):
    path = F.write_aurora(tmp_path / "fixture.ddf")
    df = read_bench(path)
    expected = F.aurora_expected()
    assert list(df.columns) == list(expected.columns)
    np.testing.assert_allclose(df.to_numpy(), expected.to_numpy(), rtol=1e-13, atol=0)
    # The 6-decimal volts reproduce the reference recording to half a volt digit times the scale.
    ref = F.expected_tidy(("time", "length", "force", "stim"))
    np.testing.assert_allclose(df["length"], ref["length"], atol=0.5e-6 * 10.0 * 1e-3)
    np.testing.assert_allclose(df["force"], ref["force"], atol=0.5e-6 * 200.0)


def test_offset_applied_once(tmp_path):
    path = F.write_aurora(tmp_path / "fixture.ddf")
    df = read_bench(path)
    volts = F.aurora_volts()
    # (V + offset) x scale with offset 0.5 V, scale 10 mm/V: offset applied once, not twice or never.
    assert df["length"].iloc[5] == pytest.approx((volts["AI0"].iloc[5] + 0.5) * 10.0 / 1000, rel=1e-13)
    assert df["length"].iloc[5] != pytest.approx(volts["AI0"].iloc[5] * 10.0 / 1000, rel=1e-6)


def test_end_row_only_dropped_when_zero(tmp_path):
    with_end = read_bench(F.write_aurora(tmp_path / "a.ddf", end_row=True))
    without = read_bench(F.write_aurora(tmp_path / "b.ddf", end_row=False))
    assert len(with_end) == len(without) == F.N_ROWS
    assert without.attrs["actuator_design"]["notes"] == []
    assert "end-of-record" in with_end.attrs["actuator_design"]["notes"][0]


WORKLOOP = TWITCH.with_name("workloop.ddf")


@pytest.mark.skipif(not WORKLOOP.exists(), reason="../shared/rig-samples not present")
def test_workloop_protocol_values_are_labelled():
    """The file's 'Stimulus-Train .012, 300, 0.2, 4, 28': offset [s], pulse frequency [Hz], pulse width
    [ms], pulses per train (a count, not 4 s) and train frequency [Hz]; 'Sine Wave 28,3.15,6'."""
    steps = read_bench(WORKLOOP).attrs["actuator_design"]["protocol"]
    assert steps[0]["parameter_values"] == [0.012, 300.0, 0.2, 4.0, 28.0]
    assert steps[0]["parameter_labels"] == {"offset_s": 0.012, "frequency_hz": 300.0, "pulse_width_ms": 0.2,
                                            "pulses": 4.0, "cycle_frequency_hz": 28.0}
    assert steps[1]["parameter_labels"] == {"frequency_hz": 28.0, "amplitude_mm": 3.15, "cycles": 6.0}
    assert "parameter_labels" not in steps[3]  # Stop has no values


@needs_twitch
def test_twitch_protocol_values_are_labelled(twitch):
    step = twitch.attrs["actuator_design"]["protocol"][0]
    assert step["parameter_labels"] == {"offset_s": 0.1, "pulse_width_ms": 0.2}
