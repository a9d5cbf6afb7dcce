"""A pneumatic muscle's plain recording (time, length, force, pressure; no trial column, no stim channel) is
read as what it is: one trial per pressure step, at any level, checked against the pneumatic model's
truth (data/tools/generate_bench.py) and against the bundled campaign files with their Trial column;
and a release at constant load is isotonic while a servo ramp stays isovelocity."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.errors import ValidationError
from actuator_design.work.extract import extract_rigs
from actuator_design.work.extract.points import classify
from actuator_design.work.extract.trials import find_trials
from actuator_design.work.rigs import read_bench
import pressure_fixtures as pf
import release_fixtures as rf

BENCH = Path(__file__).resolve().parents[1] / "data" / "bench"
AURORA = Path(__file__).resolve().parents[2] / "shared" / "rig-samples" / "aurora-dmc"
#: Stated tolerances. Active isometric force within 0.3 % + 0.15 N of the model's static force (the
#: sensor noise, 0.25 N, averages to 0.02 N over a 0.2 s plateau; the regulator's ripple to less; the
#: chamber's pressure settles within 0.2 % of the set point in the hold).
FORCE_REL, FORCE_ABS_N = 0.003, 0.15
#: Plain campaign vs the original with its Trial column: the steady windows move with the trial
#: boundaries but barely; isometric force within 0.1 N, lengths within 0.2 mm, velocities within 1.5 %.
SAME_FORCE_N, SAME_LENGTH_M, SAME_VELOCITY_REL = 0.1, 2e-4, 0.015


def _plain(table, path: Path) -> Path:
    """``table`` (tidy, SI) as a pneumatic rig writes it: time, length, force, pressure, nothing else."""
    return pf.write_plain(path, {"time": table["time"].to_numpy(), "length": table["length"].to_numpy(),
                                 "force": table["force"].to_numpy(), "pressure": table["activation"].to_numpy()})


# ---------------------------------------------------------------------------------------------------
# pressure steps on fixtures written the way a pneumatic rig writes them


@pytest.fixture(scope="module")
def campaign(generator, tmp_path_factory):
    """Passive hold at 0 kPa, then steps of 50, 600 and 200 kPa vented between them, a vented move to a
    new length, and a step to 400 kPa there: fill, overshoot, ripple, wobble, noise."""
    holds = [(0.27, 0.0, 1.2), (0.27, 5e4, 1.6), (0.27, 6e5, 1.6), (0.27, 2e5, 1.6)]
    pieces, truth = [], []
    for length, pressure, duration in holds:
        columns, row = pf.hold(generator, length, pressure, duration)
        pieces.append(columns)
        truth.append(row)
    pieces.append(pf.move(generator, 0.27, 0.255))
    columns, row = pf.hold(generator, 0.255, 4e5, 1.6)
    pieces.append(columns)
    truth.append(row)
    path = pf.write_plain(tmp_path_factory.mktemp("pneumatic") / "steps.csv", pf.record(generator, pieces))
    starts = np.cumsum([0] + [p["length"].size for p in pieces]) / generator.RECORDING["sample_rate_hz"]
    offsets = [starts[k] for k in (0, 1, 2, 3, 5)]
    return path, [dict(r, t0=t0) for r, t0 in zip(truth, offsets)]


def test_one_trial_per_pressure_step_at_any_level(campaign):
    """The old stim rule (half the maximum) would lose the 50 kPa step; the passive hold is no trial."""
    path, truth = campaign
    table = read_bench(path)
    trials = find_trials(table)
    steps = [r for r in truth if r["pressure_pa"]]
    assert [t.trial for t in trials] == [f"pressure {k + 1}" for k in range(len(steps))]
    time = table["time"].to_numpy()
    for trial, row in zip(trials, steps):
        level = float(re.match(r"pressure step to ([0-9.]+) kPa from", trial.evidence).group(1))
        assert trial.detection == "pressure steps"
        assert level == pytest.approx(row["pressure_pa"] / 1e3 + 2.0, rel=0.01)    # + the transducer's offset
        t_on, t_off = time[trial.active_start], time[trial.active_stop - 1]
        assert row["t0"] + row["open_s"] < t_on < row["t0"] + row["filled_s"]     # in the fill, after the valve
        assert row["t0"] + row["close_s"] - 0.15 < t_off <= row["t0"] + row["close_s"]   # the vent is not driven
        assert trial.active_start - trial.start > 0.2 * 1000      # a vented baseline before the step


def test_pressure_step_forces_match_the_model(campaign):
    path, truth = campaign
    extraction = extract_rigs(path)
    steps = [r for r in truth if r["pressure_pa"]]
    assert len(extraction.points) == len(steps)
    for p, row in zip(extraction.points, steps):
        assert p.protocol == "isometric" and p.role == "active"
        assert p.length_m == pytest.approx(row["length_m"], abs=1e-4)
        assert p.activation == pytest.approx(row["pressure_pa"] + 2e3, rel=0.01)      # + the transducer offset
        assert p.force_n == pytest.approx(row["active_force_n"], rel=FORCE_REL, abs=FORCE_ABS_N)
        assert p.passive_force_n == pytest.approx(row["passive_force_n"] + 1.5, abs=0.05)   # + load-cell offset
        assert p.diagnostics["passive_subtraction"] == "vented baseline before the pressure step"


def test_baseline_stays_at_the_steps_length(campaign):
    """The step after the vented move: its baseline starts after the move, never on it."""
    path, truth = campaign
    table = read_bench(path)
    last = find_trials(table)[-1]
    length = table["length"].to_numpy()
    assert np.ptp(length[last.start:last.stop]) < 5e-4        # the 15 mm move is outside the trial
    assert table["time"].to_numpy()[last.start] > truth[-1]["t0"] - 0.2


def test_ripple_never_splits_a_step_and_a_fast_vent_does(generator, tmp_path, monkeypatch):
    """A strong ripple (8 % of the level) on a long hold stays one trial; two steps 30 ms apart are two."""
    monkeypatch.setattr(pf, "RIPPLE", 0.08)
    one, _ = pf.hold(generator, 0.27, 3e5, 3.0)
    first, _ = pf.hold(generator, 0.27, 4e5, 1.4, vent=False)
    vent = {c: a[:30] for c, a in pf.hold(generator, 0.27, 0.0, 0.2)[0].items()}    # 30 ms at the exhaust level
    second, _ = pf.hold(generator, 0.27, 4e5, 1.4, open_s=0.0)
    table = read_bench(pf.write_plain(tmp_path / "ripple.csv", pf.record(generator, [one])))
    assert len(find_trials(table)) == 1
    table = read_bench(pf.write_plain(tmp_path / "vent.csv", pf.record(generator, [first, vent, second])))
    assert [t.detection for t in find_trials(table)] == ["pressure steps"] * 2


def test_a_staircase_gives_one_trial_per_level(generator, tmp_path):
    """200 -> 400 -> 600 kPa without venting: each level a trial (the later ones without a baseline),
    each passive-subtracted with the staircase's vented baseline at that length."""
    columns, truth = pf.staircase(generator, 0.29, [2e5, 4e5, 6e5], 0.8)
    path = pf.write_plain(tmp_path / "stairs.csv", pf.record(generator, [pf.hold(generator, 0.29, 0.0, 0.5)[0], columns]))
    trials = find_trials(read_bench(path))
    assert len(trials) == 3
    assert "staircase level" in trials[1].evidence and trials[1].active_start == trials[1].start
    points = extract_rigs(path).points
    for p, row in zip(points, truth):
        assert p.force_n == pytest.approx(row["active_force_n"], rel=FORCE_REL, abs=FORCE_ABS_N)
    assert "vented baseline" in points[2].diagnostics["passive_subtraction"]


def test_stim_mapped_to_a_pressure_is_refused(campaign, capsys):
    """Before, the half-maximum threshold merged and dropped steps and called a hold a release."""
    path, _ = campaign
    with pytest.raises(ValidationError, match=r"the stim channel is a pressure \(kPa\): map that channel as the "
                                              r"activation"):
        find_trials(read_bench(path, mapping={"stim": "pressure"}))
    assert main(["extract", str(path), "--map", "stim=pressure"]) == 3
    assert "--map activation=<channel>" in capsys.readouterr().err


def test_a_pressure_that_never_steps_names_the_pressure_column(tmp_path):
    rng = np.random.default_rng(2)
    n = 2000
    columns = {"time": np.arange(n) / 1e3, "length": 0.25 + rng.normal(0, 1e-5, n),
               "force": 3.0 + rng.normal(0, 0.2, n), "pressure": 2e3 + rng.normal(0, 1e3, n)}
    table = read_bench(pf.write_plain(tmp_path / "flat.csv", columns))
    with pytest.raises(ValidationError, match="no pressure column that steps"):
        find_trials(table)


# ---------------------------------------------------------------------------------------------------
# the bundled campaign without its Trial column


@pytest.fixture(scope="module", params=["bare", "damped"])
def plain_campaign(request, tmp_path_factory):
    variant = request.param
    folder = tmp_path_factory.mktemp(f"plain-{variant}")
    originals = [BENCH / f"mckibben_{variant}_isometric.csv", BENCH / f"mckibben_{variant}_quick_release.tdms"]
    plains = [_plain(read_bench(originals[0]), folder / "isometric.csv"),
              _plain(read_bench(originals[1]), folder / "quick_release.csv")]
    return variant, originals, plains


def test_plain_campaign_gives_the_original_points(plain_campaign):
    """Same points, trial for trial: holds (passive from the vented baselines instead of the 0 kPa
    trials) and releases (classified isotonic from the signals: the plain file has no protocol header)."""
    _, originals, plains = plain_campaign
    for original, plain in zip(originals, plains):
        a = [p for p in extract_rigs(original).points if p.role == "active"]
        b = extract_rigs(plain).points
        assert [p.protocol for p in b] == [p.protocol for p in a] and len(a) in (8, 15)
        for p, q in zip(a, b):
            assert q.length_m == pytest.approx(p.length_m, abs=SAME_LENGTH_M)
            assert q.activation == pytest.approx(p.activation, rel=1e-3)
            if p.protocol == "isometric":
                assert q.force_n == pytest.approx(p.force_n, abs=SAME_FORCE_N)
                assert q.passive_force_n == pytest.approx(p.passive_force_n, abs=SAME_FORCE_N)
            else:
                assert q.velocity_m_s == pytest.approx(p.velocity_m_s, rel=SAME_VELOCITY_REL)
                assert q.force_n == pytest.approx(p.force_n, abs=SAME_FORCE_N)


def test_plain_campaign_fits_and_checks_like_the_original(plain_campaign, tmp_path, capsys):
    """fit (at Lo = 300 mm, the campaign's normalization) and check agree: force-length coefficients
    within 3 % (five lengths; the points differ by < 0.1 N), Hill's V0 and F0 within 1 %, the score
    within 0.5 and the same verdict."""
    variant, originals, plains = plain_campaign
    docs = {}
    for name, files in (("original", originals), ("plain", plains)):
        fit = tmp_path / f"{name}.json"
        assert main(["fit", *map(str, files), "--lo", "300", "-o", str(fit)]) == 0
        capsys.readouterr()
        main(["check", str(fit), "--json"])
        docs[name] = (json.loads(fit.read_text()), json.loads(capsys.readouterr().out))
    (fa, ca), (fb, cb) = docs["original"], docs["plain"]
    for key in ("k1", "k2", "k3"):
        assert fb["force_length"][key] == pytest.approx(fa["force_length"][key], rel=0.03)
    for key in ("v0_mm_s", "f0_n"):
        assert fb["force_velocity"][key] == pytest.approx(fa["force_velocity"][key], rel=0.01)
    score_a, score_b = ca["candidates"][0], cb["candidates"][0]
    assert score_b["score"] == pytest.approx(score_a["score"], abs=0.5)
    assert score_b["verdict"] == score_a["verdict"]


# ---------------------------------------------------------------------------------------------------
# releases under a held pressure, and release vs ramp


@pytest.mark.parametrize("variant", ["bare", "damped"])
def test_releases_under_a_held_pressure_are_one_trial_each(generator, variant, tmp_path):
    """The lab's continuous series (re-stretch after each release, supply left on) without its trigger."""
    columns, truth = rf.continuous_releases(generator, variant)
    path = pf.write_plain(tmp_path / "releases.csv", columns)
    trials = find_trials(read_bench(path))
    assert len(trials) == len(truth)
    assert all(t.evidence.startswith(("pressure held", "release under a held pressure")) for t in trials)
    with_trigger = extract_rigs(rf.write_csv(tmp_path / "trigger.csv", columns)).points
    points = extract_rigs(path).points
    assert [p.protocol for p in points] == ["isotonic"] * len(truth)
    for p, q in zip(points, with_trigger):
        assert p.velocity_m_s == pytest.approx(q.velocity_m_s, rel=SAME_VELOCITY_REL)
        assert p.force_n == pytest.approx(q.force_n, abs=SAME_FORCE_N)


def _release(generator, damper, load_n, stop_m, seed, force_noise_n=0.02, length_noise_m=1e-6):
    """A quick release on the campaign's rig with ``damper``, recorded with low noise (a clean rig)."""
    from actuator_design.domain.pneumatic import Load
    from actuator_design.work.simulation import simulate_quick_release

    rig = dataclasses.replace(generator.rig("damped"), damper=damper)
    rec = simulate_quick_release(rig, Load(generator.RIG["load_mass_kg"], load_n), 0.3, 0.5, 0.9, 1000.0, stop_m)
    rng = np.random.default_rng(seed)
    return {"time": rec.time_s, "length": rec.length_m + rng.normal(0, length_noise_m, rec.time_s.size),
            "force": rec.force_n + rng.normal(0, force_noise_n, rec.time_s.size)}


@pytest.mark.parametrize("kind, coefficient, load_n, stop_m", [
    ("laminar", 5000.0, 38.0, 0.295),     # a strong damper: the muscle reaches a steady speed
    ("orifice", 30000.0, 202.0, 0.295),
    ("orifice", 30000.0, 38.0, 0.29),
    ("none", 0.0, 122.0, 0.215),
])
def test_a_clean_release_at_constant_load_is_isotonic(generator, kind, coefficient, load_n, stop_m):
    """The first case was 'isovelocity' before (80 % of the moving samples at constant velocity, 75 %
    at constant force)."""
    from actuator_design.domain.pneumatic import Damper

    data = _release(generator, Damper(kind, coefficient), load_n, stop_m, seed=4)
    kind_found, evidence = classify(data, 1000.0)
    assert kind_found == "isotonic", evidence
    assert "constant force" in evidence


@pytest.mark.parametrize("speed, end", [(0.01, 0.29), (0.03, 0.27), (0.1, 0.29), (0.3, 0.27)])
def test_a_servo_ramp_with_wobble_stays_isovelocity(generator, speed, end):
    """Held at 600 kPa with regulator ripple in the force, the servo's wobble on the length and sensor
    noise; with the wobble the shares rule called most of these isotonic."""
    from actuator_design.work.simulation import Supply, simulate_length_ramp

    rec = simulate_length_ramp(generator.rig("bare"), 0.3, end, speed, 0.5, 0.5 + (0.3 - end) / speed + 0.3, 1000.0,
                               Supply(), 6e5)
    rng = np.random.default_rng(5)
    t = rec.time_s
    ripple = 0.002 * rec.force_n * np.sin(2 * np.pi * pf.RIPPLE_HZ * t)
    data = {"time": t, "length": rec.length_m + pf.WOBBLE_M * np.sin(2 * np.pi * pf.WOBBLE_HZ * t)
            + rng.normal(0, 1e-5, t.size), "force": rec.force_n + ripple + rng.normal(0, 0.25, t.size)}
    kind_found, evidence = classify(data, 1000.0)
    assert kind_found == "isovelocity", evidence


@pytest.mark.skipif(not AURORA.is_dir(), reason="the shared Aurora DMC samples are not present")
@pytest.mark.parametrize("name", ["twitch.ddf", "workloop.ddf"])
def test_aurora_recordings_read_as_before(name):
    """The DMC trials come from the protocol array, not from pressure steps; from the signals alone they
    are what the protocol commands (an isometric twitch, a work loop: the release-or-ramp rule is never
    reached)."""
    table = read_bench(AURORA / name)
    rate = table.attrs["actuator_design"]["sample_rate_hz"]
    for trial in find_trials(table):
        assert trial.detection == "protocol array"
        data = {c: table[c].to_numpy(dtype=float)[trial.start:trial.stop] for c in ("time", "length", "force")}
        assert classify(data, rate)[0] == trial.hint


def test_a_trial_column_recording_takes_each_trials_vented_start_as_its_baseline(generator, tmp_path):
    """A rig that numbers its trials and starts each at 0 kPa before the valve opens: the step inside each
    trial is its active segment and the vented start its passive force, as without the trial column
    (before, the whole trial was active and no passive force was subtracted)."""
    import pandas as pd

    pieces, truth = [], []
    for pressure in (6e5, 2e5, 4e5):
        columns, row = pf.hold(generator, 0.27, pressure, 1.6)
        pieces.append(columns)
        truth.append(row)
    columns = pf.record(generator, pieces)
    trial = np.repeat(np.arange(1, 4), [p["length"].size for p in pieces])
    numbered = tmp_path / "numbered.csv"
    pd.DataFrame({"time [s]": columns["time"], "length [mm]": columns["length"] * 1e3, "force [N]": columns["force"],
                  "pressure [kPa]": columns["pressure"] / 1e3, "trial": trial}).to_csv(numbered, index=False,
                                                                                      float_format="%.6f")
    plain = pf.write_plain(tmp_path / "plain.csv", columns)
    with_ids, without = extract_rigs(numbered).points, extract_rigs(plain).points
    assert [p.trial for p in with_ids] == [1, 2, 3] and len(without) == 3
    for p, q, row in zip(with_ids, without, truth):
        assert p.detection.startswith("pressure steps in a trial column")
        assert p.passive_force_n == pytest.approx(row["passive_force_n"] + 1.5, abs=0.05)   # + load-cell offset
        assert p.force_n == pytest.approx(row["active_force_n"], rel=FORCE_REL, abs=FORCE_ABS_N)
        assert p.force_n == pytest.approx(q.force_n, abs=SAME_FORCE_N)
