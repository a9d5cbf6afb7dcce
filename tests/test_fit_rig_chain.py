"""`fit` on rig recordings: import, extraction and fitting in one command, points recorded in the JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.resources import data_file
from actuator_design.work.fitting import fit_force_velocity


def _bench(name: str) -> str:
    return str(data_file("bench", name))


def test_fit_runs_the_whole_chain_on_the_bundled_recordings(tmp_path, capsys):
    out = tmp_path / "fit.json"
    rc = main(["fit", _bench("mckibben_bare_isometric.csv"), _bench("mckibben_bare_quick_release.tdms"),
               "--lo", "300", "-o", str(out), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == {**json.loads(out.read_text()), "schema_version": doc["schema_version"]}
    protocols = {p["protocol"] for p in doc["points"]}
    assert protocols == {"isometric", "isotonic"}
    for point in doc["points"]:
        assert point["source"].endswith((".csv", ".tdms")) and point["trial"] is not None
        assert len(point["window_s"]) == 2 and point["window_s"][0] < point["window_s"][1]
    truth = json.loads(data_file("bench", "truth.json").read_text())
    assert doc["force_length"]["lo_mm"] == pytest.approx(300.0)
    expected = truth["variants"]["bare"]["normalization"]["f_lo_n"]
    assert doc["force_length"]["f0_n"] == pytest.approx(expected, rel=0.01)
    assert doc["force_velocity"] is not None and doc["force_velocity"]["n"] >= 8


def test_fit_of_rig_recordings_can_be_checked(tmp_path, capsys):
    out = tmp_path / "fit.json"
    assert main(["fit", _bench("mckibben_bare_isometric.csv"), "--lo", "300", "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["check", str(out), "--json"]) == 1          # a McKibben fails the muscle envelope
    result = json.loads(capsys.readouterr().out)["candidates"][0]
    assert result["verdict"] == "fail"


def test_a_linear_force_velocity_curve_is_flagged_as_not_hyperbolic():
    rng = np.random.default_rng(3)
    v = np.linspace(0.0, 0.9, 200)
    force = 300.0 * (1.0 - v / 1.0) + rng.normal(0, 0.3, v.size)      # f = 1 - v: a linear damper
    fit = fit_force_velocity(v * 0.5, force)
    assert fit.refined.a_rel > 100
    assert any("does not describe these data" in w for w in fit.quality.warnings)


def test_a_hill_curve_is_not_flagged():
    v = np.linspace(0.0, 0.9, 200)
    force = 300.0 * (0.25 * 1.25 / (v + 0.25) - 0.25)
    fit = fit_force_velocity(v * 0.5, force)
    assert not any("does not describe" in w for w in fit.quality.warnings)
