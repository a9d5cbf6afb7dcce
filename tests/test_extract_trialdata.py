"""A trial's columns taken once from the table, and its signals computed once (TrialData), against the
direct computations they replace."""

import copy

import numpy as np
import pandas as pd
import pytest

from actuator_design.work.extract.signals import derivative, noise_level, smooth
from actuator_design.work.extract.trialdata import TrialData
from actuator_design.work.extract.trials import STIM_MERGE_GAP_S, find_trials, table_columns
from actuator_design.work.rigs import read_bench
from extract_fixtures import RATE_HZ, tetanus_signals, write_tetanus_ddf


def _release(seed: int = 3, rate_hz: float = 1000.0) -> dict:
    """A quick release as a servo records it: a noisy hold, a recoil and shortening with a 35 Hz wobble,
    then the re-stretch ramp back to the starting length."""
    rng = np.random.default_rng(seed)
    t = np.arange(600) / rate_hz
    length = 0.12 - 0.004 * np.clip((t - 0.2) / 0.08, 0, 1) + 0.004 * np.clip((t - 0.45) / 0.1, 0, 1)
    length = length + 2e-6 * np.sin(2 * np.pi * 35 * t) + rng.normal(0, 3e-6, t.size)
    force = np.where(t < 0.2, 150.0, 90.0 + 20.0 * np.exp(-(t - 0.2) / 0.01)) + rng.normal(0, 0.1, t.size)
    return {"time": t, "length": length, "force": force}


@pytest.mark.parametrize("span_s", [0.021, 0.011, 0.002])
def test_trial_signals_are_the_helpers_bit_for_bit(span_s):
    columns = _release()
    data = TrialData(columns, 1000.0)
    assert np.array_equal(data.smooth("force", span_s), smooth(columns["force"], 1000.0, span_s))
    assert np.array_equal(data.derivative("length", span_s), derivative(columns["length"], 1000.0, span_s))
    assert np.array_equal(data.shortening(span_s), -derivative(columns["length"], 1000.0, span_s))
    assert data.noise("force") == noise_level(columns["force"])


def test_trial_signals_are_computed_once_and_read_only():
    data = TrialData(_release(), 1000.0)
    first = data.smooth("length")
    assert data.smooth("length") is first and data.shortening(0.011) is data.shortening(0.011)
    assert data.smooth("length", 0.011) is not first                   # another span, another signal
    with pytest.raises(ValueError):
        first[0] = 0.0                                                  # no rule can change what others read


def test_a_trials_head_is_a_new_trial():
    columns = _release()
    data = TrialData(columns, 1000.0)
    data.smooth("force")
    head = data.head(400)
    assert len(head["force"]) == 400 and set(head) == set(columns)
    assert np.array_equal(head.smooth("force"), smooth(columns["force"][:400], 1000.0))   # not the whole's edge
    assert not np.array_equal(head.smooth("force"), data.smooth("force")[:400])


def test_of_keeps_a_trial_and_wraps_a_dict():
    data = TrialData(_release(), 1000.0)
    assert TrialData.of(data, 1000.0) is data
    assert TrialData.of(data, 500.0) is not data                       # another rate: signals differ
    assert isinstance(TrialData.of(_release(), 1000.0), TrialData)


def test_table_columns_are_the_tables_columns(tmp_path):
    table = read_bench(write_tetanus_ddf(tmp_path / "tetanus.ddf"))    # a rig recording, metadata and all
    attrs = copy.deepcopy(table.attrs)
    columns = table_columns(table)
    for name in ("time", "length", "force"):
        assert np.array_equal(columns[name], table[name].to_numpy(dtype=float))
        assert columns[name].dtype == float
    assert np.array_equal(columns["stim"], table["stim"].to_numpy())
    assert table.attrs == attrs                                         # the input is left alone


def test_table_columns_of_a_mixed_table_keep_trial_ids_whole():
    t, length, force, stim = tetanus_signals()
    table = pd.DataFrame({"trial": np.repeat([3, 4], t.size // 2), "time": t, "length": length,
                          "force": force, "stim": stim.astype(bool), "note": "bench 2"})
    columns = table_columns(table)
    assert columns["trial"].dtype == table["trial"].dtype and np.array_equal(columns["trial"], table["trial"])
    assert np.array_equal(columns["force"], force) and np.array_equal(columns["stim"].astype(float), stim)
    assert [tr.trial for tr in find_trials(table)] == [3, 4]


@pytest.mark.parametrize("dtype", ["Float64", "double[pyarrow]"])
def test_table_columns_of_nullable_columns_are_pandas_conversions(dtype):
    t, length, force, stim = tetanus_signals()
    table = pd.DataFrame({"time": t, "length": length, "force": force, "stim": stim}).astype(dtype)
    table.loc[40, "force"] = None                                       # a dropped sample
    columns = table_columns(table)
    for name in ("time", "length", "force"):
        assert np.array_equal(columns[name], table[name].to_numpy(dtype=float), equal_nan=True)
    assert np.isnan(columns["force"][40]) and np.array_equal(columns["force"][41:], force[41:])


def _merged_trains(time, stim):
    """Stimulus trains by a plain walk over the pulses (the independent reference)."""
    high = stim > 0.5 * stim.max()
    trains, start = [], None
    for i in range(len(high) + 1):
        on = i < len(high) and high[i]
        if on and start is None:
            start = i
        elif not on and start is not None:
            if trains and time[start] - time[trains[-1][1] - 1] <= STIM_MERGE_GAP_S:
                trains[-1][1] = i
            else:
                trains.append([start, i])
            start = None
    return [tuple(tr) for tr in trains]


@pytest.mark.parametrize("seed", range(4))
def test_stim_pulses_merge_into_trains(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(int(3 * RATE_HZ)) / RATE_HZ
    stim = np.zeros(t.size)
    for onset in np.sort(rng.uniform(0.1, 2.7, 4)):                     # trains of 100 Hz pulses, some close
        pulses = np.arange(onset, onset + rng.uniform(0.02, 0.3), 0.01)
        stim[np.round(pulses * RATE_HZ).astype(int)] = 5.0 + rng.normal(0, 0.05, pulses.size)
    table = pd.DataFrame({"time": t, "length": 0.01 + rng.normal(0, 1e-7, t.size),
                          "force": 0.1 + rng.normal(0, 2e-4, t.size), "stim": stim})
    found = [(tr.active_start, tr.active_stop) for tr in find_trials(table)]
    assert found == _merged_trains(t, stim)
