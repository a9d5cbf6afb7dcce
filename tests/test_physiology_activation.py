"""Activation dynamics: model functions against closed forms; fits recover τ from noisy synthetic records."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from actuator_design.errors import ValidationError
from actuator_design.models.activation import asymmetric_first_order, first_order, two_stage
from actuator_design.work.physiology import fit_activation
from tests.physiology_fixtures import RATE_HZ, write_ddf

DT = 1.0 / RATE_HZ


def _two_stage_step(t, tau1, tau2):
    """Closed-form response of the two-stage cascade to a unit step at t = 0 (0 before)."""
    t = np.clip(t, 0.0, None)
    if np.isclose(tau1, tau2):
        return 1 - np.exp(-t / tau1) * (1 + t / tau1)
    return 1 - (tau1 * np.exp(-t / tau1) - tau2 * np.exp(-t / tau2)) / (tau1 - tau2)


def _first_order_pulse(t, on, off, tau_act, tau_deact):
    """Closed-form asymmetric first-order response to u = 1 on [on, off)."""
    peak = 1 - np.exp(-(off - on) / tau_act)
    rising = np.where(t > on, 1 - np.exp(-(t - on) / tau_act), 0.0)
    return np.where(t < off, rising, peak * np.exp(-(t - off) / tau_deact))


def test_model_functions_match_closed_forms():
    u = np.zeros(6000)
    u[1000:4000] = 1.0
    t = (np.arange(u.size) - 1000) * DT  # q[k] has been driven by u[1000..k-1]: k - 1000 samples
    assert np.allclose(first_order(u, DT, 0.015), _first_order_pulse(t, 0.0, 0.3, 0.015, 0.015), atol=1e-12)
    step = _two_stage_step(t, 0.008, 0.03) - _two_stage_step(t - 0.3, 0.008, 0.03)
    assert np.allclose(two_stage(u, DT, 0.008, 0.03), step, atol=1e-10)
    assert np.allclose(two_stage(u, DT, 0.03, 0.008), step, atol=1e-10)  # the pair, not the order
    equal = _two_stage_step(t, 0.01, 0.01) - _two_stage_step(t - 0.3, 0.01, 0.01)
    assert np.allclose(two_stage(u, DT, 0.01, 0.01), equal, atol=1e-10)
    assert np.allclose(asymmetric_first_order(u, DT, 0.015, 0.05),
                       _first_order_pulse(t, 0.0, 0.3, 0.015, 0.05), atol=1e-10)


def _stim_train(t, on, off, pulse_hz=100.0):
    stim = np.zeros(t.size, dtype=int)
    starts = np.round(np.arange(on, off - 1e-9, 1 / pulse_hz) * RATE_HZ).astype(int)
    stim[starts] = 1
    stim[starts + 1] = 1
    return stim


def _record(tmp_path, name, force_mn, stim, seed):
    rng = np.random.default_rng(seed)
    length = 5.0 + 0.002 * np.sin(2 * np.pi * 60 * np.arange(force_mn.size) * DT) + rng.normal(0, 5e-4, force_mn.size)
    return write_ddf(tmp_path / name, length, force_mn + rng.normal(0, 1.0, force_mn.size), stim, [], seed=seed)


def test_two_stage_fit_recovers_tau1_tau2_from_a_noisy_tetanus(tmp_path):
    t = np.arange(5000) * DT
    on, off, delay = 0.1, 0.3, 0.00235  # u ends one pulse interval after the last pulse at 0.29 s
    psi = _two_stage_step(t - on - delay, 0.006, 0.025) - _two_stage_step(t - off - delay, 0.006, 0.025)
    path = _record(tmp_path, "tetanus.ddf", 150.0 + 800.0 * psi, _stim_train(t, on, off), seed=21)
    fit, = fit_activation(path).fits
    assert fit.drive == "stim train"
    assert fit.parameters_s["tau1_s"] == pytest.approx(0.006, rel=0.03)
    assert fit.parameters_s["tau2_s"] == pytest.approx(0.025, rel=0.03)
    assert fit.delay_s == pytest.approx(delay, abs=3e-4)
    assert fit.gain_n == pytest.approx(0.8, rel=0.01) and fit.rms_n == pytest.approx(1e-3, rel=0.1)


def test_two_stage_fit_recovers_a_twitch(tmp_path):
    t = np.arange(4000) * DT
    on, width, delay = 0.1, 2 * DT, 0.0015
    psi = _two_stage_step(t - on - delay, 0.004, 0.018) - _two_stage_step(t - on - width - delay, 0.004, 0.018)
    stim = np.zeros(t.size, dtype=int)
    stim[1000:1002] = 1
    path = _record(tmp_path, "twitch.ddf", 220.0 + 300.0 * psi / psi.max(), stim, seed=22)
    fit, = fit_activation(path).fits
    assert fit.drive == "stim pulse"
    assert fit.parameters_s["tau1_s"] == pytest.approx(0.004, rel=0.05)
    assert fit.parameters_s["tau2_s"] == pytest.approx(0.018, rel=0.05)


def test_first_order_fit_recovers_activation_and_deactivation(tmp_path):
    t = np.arange(6000) * DT
    q = _first_order_pulse(t - 0.002, 0.1, 0.3, 0.020, 0.060)
    path = _record(tmp_path, "tetanus.ddf", 150.0 + 800.0 * q, _stim_train(t, 0.1, 0.3), seed=23)
    fit, = fit_activation(path, model="first-order").fits
    assert fit.parameters_s["tau_act_s"] == pytest.approx(0.020, rel=0.03)
    assert fit.parameters_s["tau_deact_s"] == pytest.approx(0.060, rel=0.03)
    assert fit.rise_time_s == pytest.approx(0.020 * np.log(9), rel=0.03)
    assert fit.fall_time_s == pytest.approx(0.060 * np.log(9), rel=0.03)


def test_pressure_step_of_a_pneumatic_muscle_uses_the_activation_command():
    rate = 1000.0
    t = np.arange(3000) / rate
    command = np.where((t >= 0.5) & (t < 1.5), 400e3, 0.0)  # valve command, Pa
    q = _first_order_pulse(t - 0.004, 0.5, 1.5, 0.080, 0.150)
    rng = np.random.default_rng(4)
    table = pd.DataFrame({"time": t, "length": 0.25, "force": 20.0 + 180.0 * q + rng.normal(0, 0.3, t.size),
                          "activation": command})
    table.attrs = {"actuator_design": {"sample_rate_hz": rate, "source": "pam.csv"}}
    fit, = fit_activation(table, model="first-order", max_delay_s=0.02).fits
    assert fit.drive == "activation"
    assert fit.parameters_s["tau_act_s"] == pytest.approx(0.080, rel=0.03)
    assert fit.parameters_s["tau_deact_s"] == pytest.approx(0.150, rel=0.03)
    slow = [c for c in fit.criteria if not c.passed]
    assert slow and all(c.ratio > 2 for c in slow)


def test_criteria_print_their_cited_values(tmp_path):
    t = np.arange(5000) * DT
    q = _first_order_pulse(t, 0.1, 0.3, 0.030, 0.030)
    result = fit_activation(_record(tmp_path, "t.ddf", 100 + 500 * q, _stim_train(t, 0.1, 0.3), 5), model="first-order")
    text = result.report()
    assert "Thelen's Hill-type muscle, Thelen (2003) 33.0 ms (tau 15 ms)" in text
    assert "Thelen (2003) 109.9 ms (tau 50 ms)" in text
    assert "MuJoCo's default muscle, Todorov et al. (2012) 22.0 ms (tau 10 ms)" in text
    assert "Todorov et al. (2012) 87.9 ms (tau 40 ms)" in text
    doc = result.to_dict()
    json.dumps(doc, allow_nan=False)
    criteria = doc["fits"][0]["criteria"]
    assert {c["reference"] for c in criteria} == {"thelen2003", "mujoco"} and len(criteria) == 4
    assert len(result.to_frame()) == 4 and repr(result).startswith("<ActivationResult 1 fit(s): first-order")


def test_bad_drive_is_refused(tmp_path):
    t = np.arange(3000) * DT
    nostim = write_ddf(tmp_path / "nostim.ddf", np.full(t.size, 5.0), np.full(t.size, 100.0), None, [])
    with pytest.raises(ValidationError, match="trial 1: no stimulus"):
        fit_activation(nostim)
    stim = np.zeros(t.size, dtype=int)
    stim[1000:1002] = 1
    twitch = write_ddf(tmp_path / "tw.ddf", np.full(t.size, 5.0), 100.0 + np.arange(t.size) * 0.0, stim, [])
    with pytest.raises(ValidationError, match="too short to resolve"):
        fit_activation(twitch, model="first-order")


def test_cli_prints_cited_criteria_and_json(tmp_path, run_cli):
    t = np.arange(5000) * DT
    q = _first_order_pulse(t, 0.1, 0.3, 0.030, 0.030)
    path = _record(tmp_path, "t.ddf", 100 + 500 * q, _stim_train(t, 0.1, 0.3), 6)
    done = run_cli("activation", path, "--model", "first-order")
    assert done.returncode == 0, done.stderr
    assert "Thelen (2003) 33.0 ms (tau 15 ms)" in done.stdout
    doc = json.loads(run_cli("activation", path, "--model", "first-order", "--json").stdout)
    assert doc["schema_version"] == 1 and doc["fits"][0]["model"] == "first-order"
    nostim = write_ddf(tmp_path / "nostim.ddf", np.full(t.size, 5.0), np.full(t.size, 100.0), None, [])
    done = run_cli("activation", nostim)
    assert done.returncode == 3 and "nostim.ddf: trial 1: no stimulus" in done.stderr
