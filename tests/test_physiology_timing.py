"""Isometric timing: workloopR's published twitch values, tetanus fixtures, bad input."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from actuator_design.errors import ValidationError
from actuator_design.work.physiology import isometric_timing
from tests.physiology_fixtures import RATE_HZ, tetanus_signals, write_ddf

#: workloopR's isometric_timing(read_ddf("twitch.ddf")): (time [s] on its 1-based clock, force [mN]).
WORKLOOPR_TWITCH = {("stimulus", None): (0.1002, 224.067), ("peak", None): (0.1141, 412.4495),
                    ("rising", 10.0): (0.1048, 244.389), ("rising", 90.0): (0.1107, 393.9015),
                    ("relaxing", 90.0): (0.1198, 394.063), ("relaxing", 50.0): (0.1311, 318.2585)}


def test_real_twitch_matches_workloopr_on_its_clock(shared_dir):
    path = shared_dir / "rig-samples" / "aurora-dmc" / "twitch.ddf"
    if not path.is_file():
        pytest.skip("twitch.ddf is not present")
    trial, = isometric_timing(path).trials
    assert trial.type == "twitch"
    for (name, percent), (time_s, force_mn) in WORKLOOPR_TWITCH.items():
        point = trial.point(name, percent)
        assert abs(point.time_workloopr_s - time_s) <= 1 / RATE_HZ * 1e-6 + 1e-12, (name, percent)
        assert point.time_s == pytest.approx(time_s - 1 / RATE_HZ, abs=1e-12)
        assert point.force_n * 1e3 == pytest.approx(force_mn, abs=5e-4), (name, percent)
    assert trial.intervals_s["time_to_peak"] == pytest.approx(0.1141 - 0.1002, abs=1e-9)
    assert trial.intervals_s["rise_10_90"] == pytest.approx(0.1107 - 0.1048, abs=1e-9)
    assert trial.intervals_s["peak_to_relax_50"] == pytest.approx(0.1311 - 0.1141, abs=1e-9)


def _restated(force, stim, rise, relax):
    """workloopR's isometric_timing restated sample by sample (0-based indices)."""
    stim_i = max(range(len(stim)), key=lambda i: (stim[i], -i))
    peak_i = max(range(len(force)), key=lambda i: (force[i], -i))
    level = lambda p: force[stim_i] + p / 100 * (force[peak_i] - force[stim_i])  # noqa: E731
    out = {("stimulus", None): stim_i, ("peak", None): peak_i}
    for p in rise:
        out[("rising", p)] = next(i for i in range(len(force)) if force[i] > level(p))
    for p in relax:
        out[("relaxing", p)] = max(i for i in range(len(force)) if force[i] > level(p))
    return out


def test_tetanus_fixture_matches_restatement_and_closed_form(tmp_path):
    t, length, force, stim = tetanus_signals()
    path = write_ddf(tmp_path / "tetanus.ddf", length, force, stim,
                     ["0.000000\tStimulus-Tetanus\tStimulator\t.1,100,.2,.2\t", "0.500000\tStop\t\t\t"])
    trial, = isometric_timing(path, rise=(10, 50, 90), relax=(90, 50, 20)).trials
    assert trial.type == "tetanus"
    table_force = np.round(force / 500.0, 6) * 500.0
    expected = _restated(list(table_force), list(stim), (10, 50, 90), (90, 50, 20))
    for (name, percent), index in expected.items():
        assert trial.point(name, percent).sample == index, (name, percent)
    # closed form of the first-order rise (12 ms) and fall (25 ms), within 1 ms of noise and ripple
    for p in (10, 50, 90):
        assert trial.point("rising", p).time_s == pytest.approx(0.1 - 0.012 * np.log(1 - p / 100), abs=1e-3)
    end = trial.point("stimulus_end")
    assert end.time_s == pytest.approx(0.2901, abs=1e-9)  # last pulse at 0.29 s, 2 samples wide
    for p in (50, 20):  # the force falls from 0.3 s, one pulse period after the last pulse
        expected_s = (0.3 - end.time_s) - 0.025 * np.log(p / 100)
        assert trial.intervals_s[f"stimulus_end_to_relax_{p}"] == pytest.approx(expected_s, abs=1e-3)
    assert trial.peak_force_n == pytest.approx(1.080, abs=3e-3)


def test_pulse_count_decides_twitch_or_tetanus_without_protocol(tmp_path):
    t, length, force, stim = tetanus_signals(duration_s=0.2)
    tetanus = write_ddf(tmp_path / "train.ddf", length, force, stim, [])
    single = stim.copy()
    single[np.flatnonzero(stim)[2:]] = 0
    twitch = write_ddf(tmp_path / "single.ddf", length, force, single, [])
    assert isometric_timing(tetanus).trials[0].type == "tetanus"
    assert isometric_timing(twitch).trials[0].type == "twitch"


def test_each_trial_of_a_table_is_timed_on_its_own():
    t, length, force, stim = tetanus_signals()
    one = pd.DataFrame({"time": t, "length": length * 1e-3, "force": force * 1e-3, "stim": stim, "trial": 1})
    two = one.assign(trial=2, force=one["force"] * 2.0, time=one["time"] + 1.0)
    table = pd.concat([one, two], ignore_index=True)
    table.attrs = {"actuator_design": {"sample_rate_hz": RATE_HZ, "source": "two.parquet"}}
    first, second = isometric_timing(table).trials
    assert (first.trial, second.trial) == (1, 2)
    assert second.point("peak").sample == first.point("peak").sample
    assert second.point("peak").time_s == pytest.approx(first.point("peak").time_s + 1.0)
    assert second.active_force_n == pytest.approx(2 * first.active_force_n)


@pytest.mark.parametrize("rise", [(0, 90), (10, 100), (-5,), ()])
def test_set_points_outside_0_100_are_refused(rise):
    t, length, force, stim = tetanus_signals()
    table = pd.DataFrame({"time": t, "force": force * 1e-3, "stim": stim})
    with pytest.raises(ValidationError, match="between 0 and 100"):
        isometric_timing(table, rise=rise)


def test_cli_json_report_and_bad_input(tmp_path, run_cli):
    t, length, force, stim = tetanus_signals()
    good = write_ddf(tmp_path / "good.ddf", length, force, stim, [])
    done = run_cli("timing", good, "--json")
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert doc["schema_version"] == 1 and doc["trials"][0]["type"] == "tetanus"
    assert "counts samples from 1" in doc["clock"]
    nostim = write_ddf(tmp_path / "nostim.ddf", length, force, None, [])
    done = run_cli("timing", nostim)
    assert done.returncode == 3
    assert "nostim.ddf: trial 1: no stim channel" in done.stderr and len(done.stderr.splitlines()) == 1
    assert run_cli("timing", good, "--rise", "0,50").returncode == 2


def test_result_reports_itself(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    t, length, force, stim = tetanus_signals()
    result = isometric_timing(write_ddf(tmp_path / "t.ddf", length, force, stim, []))
    assert repr(result).startswith("<TimingResult 1 trial(s): tetanus")
    assert "peak to 50 % relaxation" in result.report() and "workloopR" in result.report()
    frame = result.to_frame()
    assert list(frame["point"])[:3] == ["stimulus", "peak", "stimulus_end"]
    assert "<pre>" in result._repr_html_()
    ax = result.plot()
    assert ax.get_xlabel() == "time [s]" and len(ax.lines) == 1 + len(frame)
    json.dumps(result.to_dict(), allow_nan=False)
