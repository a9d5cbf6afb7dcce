"""A long tetanus (Aurora protocol Stimulus-Tetanus) gives one isometric point at its plateau."""

from __future__ import annotations

import json

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.work.extract import points_from_rigs
import extract_fixtures as fx

#: The plateau is ACTIVE_N*(1 - exp(-0.5/0.03)) = ACTIVE_N to 1e-7; noise 0.2 mN over ~1000 samples.
FORCE_TOL_N = 1e-3


@pytest.mark.parametrize("protocol, stim, detection", [(True, True, "protocol array"),
                                                      (False, True, "stim channel")])
def test_tetanus_gives_one_point_at_the_plateau(tmp_path, protocol, stim, detection):
    path = fx.write_tetanus_ddf(tmp_path / "tetanus.ddf", protocol=protocol, stim=stim)
    points = points_from_rigs(path)
    assert len(points) == 1
    p = points[0]
    assert p.protocol == "isometric" and p.role == "active" and p.detection.startswith(detection)
    assert p.force_n == pytest.approx(fx.ACTIVE_N, abs=FORCE_TOL_N)
    assert p.passive_force_n == pytest.approx(fx.PASSIVE_N, abs=FORCE_TOL_N)
    assert p.length_m == pytest.approx(fx.LENGTH_M, abs=1e-6)
    t0, t1 = p.window_s
    assert fx.ONSET_S + 3 * fx.RISE_S < t0 < t1 <= fx.ONSET_S + fx.DURATION_S + 1.0 / fx.RATE_HZ
    assert t1 - t0 >= 0.2


def test_tetanus_without_stim_or_protocol_is_refused_with_exit_3(tmp_path, capsys):
    path = fx.write_tetanus_ddf(tmp_path / "bare.ddf", protocol=False, stim=False)
    rc = main(["extract", str(path)])
    err = capsys.readouterr().err.strip()
    assert rc == 3 and "no trials found" in err and "--window" in err and len(err.splitlines()) == 1
    rc = main(["extract", str(path), "--window", "0.45:0.69", "--json"])
    point = json.loads(capsys.readouterr().out)["points"][0]
    assert rc == 0 and point["detection"] == "explicit window"
    assert point["force_n"] == pytest.approx((fx.PASSIVE_N + fx.ACTIVE_N), abs=FORCE_TOL_N)


def test_real_twitch_baseline_window_gives_the_resting_force(shared_dir):
    """Where it applies: an explicit window over the pre-stimulus baseline is a passive isometric point."""
    twitch = shared_dir / "rig-samples" / "aurora-dmc" / "twitch.ddf"
    if not twitch.is_file():
        pytest.skip("twitch.ddf is not present")
    from actuator_design.work.rigs import read_bench

    table = read_bench(twitch)
    (point,) = points_from_rigs(twitch, window="0.01:0.09")
    base = table[(table.time >= 0.01) & (table.time <= 0.09)]
    assert point.force_n == pytest.approx(float(base.force.mean()), rel=1e-12)
    assert point.length_m == pytest.approx(float(base.length.mean()), rel=1e-12)
    assert np.isclose(point.window_s[0], 0.01) and np.isclose(point.window_s[1], 0.09)
