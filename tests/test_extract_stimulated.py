"""Twitches, short tetani and work loops read from DMC recordings: classified from the protocol array,
peak (or plateau) minus the pre-stimulus baseline, explicit windows that warn, work loops recognized."""

from __future__ import annotations

import json

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.errors import ValidationError
from actuator_design.work.extract import ExtractSettings, extract_rigs, points_from_rigs
from actuator_design.work.rigs import read_bench
import extract_fixtures as fx

#: Acceptance tolerance: active and total force within 1 % of the truth.
REL_TOL = 0.01


@pytest.fixture
def short_tetanus(tmp_path):
    return fx.write_short_tetanus_ddf(tmp_path / "tetanus.ddf")


@pytest.fixture(scope="module")
def truth():
    t, _, _, _, clean = fx.short_tetanus_signals()
    return {"peak_n": float(clean.max()), "peak_s": float(t[np.argmax(clean)]), "baseline_n": fx.SHORT["baseline_n"]}


def test_short_tetanus_gives_one_isometric_point_from_the_protocol(short_tetanus, truth):
    """81 ms at 275 Hz, 10 kHz, baseline 140 mN, peak 2.6 N, 0.08 mm servo wobble on a 0.6 mm lever:
    one point, classified from the protocol array, the peak minus the baseline."""
    extraction = extract_rigs(short_tetanus)
    assert len(extraction.points) == 1 and not extraction.skipped
    (p,) = extraction.points
    assert p.protocol == "isometric" and p.role == "active"
    assert p.evidence.startswith("protocol array: Stimulus-Tetanus at 0.1 s")
    assert "frequency 275 Hz" in p.evidence and "duration 0.081 s" in p.evidence
    d = p.diagnostics
    assert d["force_measure"] == "peak" and d["stimulus"] == "tetanus"
    assert p.total_force_n == pytest.approx(truth["peak_n"], rel=REL_TOL)
    assert p.force_n == pytest.approx(truth["peak_n"] - truth["baseline_n"], rel=REL_TOL)
    assert p.passive_force_n == pytest.approx(truth["baseline_n"], rel=REL_TOL)
    assert d["passive_subtraction"] == "unstimulated baseline before the stimulus"
    assert d["peak_time_s"] == pytest.approx(truth["peak_s"], abs=0.004)   # the 275 Hz ripple period is 3.6 ms
    assert 0.07 < d["response_length_spread_mm"] < 0.12                  # the wobble is recorded, not refused


def test_short_tetanus_stimulus_timing_from_the_labelled_parameters(short_tetanus):
    (p,) = points_from_rigs(short_tetanus)
    assert p.diagnostics["stimulus_s"][0] == pytest.approx(0.1, abs=1e-4)
    assert p.diagnostics["stimulus_s"][1] == pytest.approx(0.181, abs=2e-4)
    assert p.diagnostics["baseline_s"] == pytest.approx([0.0, 0.0999], abs=1e-9)


@pytest.mark.parametrize("protocol", ["isometric", "auto"])
def test_explicit_window_over_the_rise_warns_and_subtracts_the_baseline(short_tetanus, protocol):
    """The window 0.10-0.18 s covers the rising force: its mean with a warning (not a silent 'plateau'),
    the baseline subtracted; in auto mode the protocol array still says isometric."""
    table = read_bench(short_tetanus)
    inside = table[(table.time >= 0.10) & (table.time <= 0.18)]
    baseline = float(table[table.time < 0.1].force.median())
    (p,) = points_from_rigs(short_tetanus, window="0.10:0.18", protocol=protocol)
    assert p.protocol == "isometric" and p.detection == "explicit window"
    assert p.total_force_n == pytest.approx(float(inside.force.mean()), rel=1e-12)
    assert p.force_n == pytest.approx(float(inside.force.mean()) - baseline, rel=1e-12)
    assert len(p.warnings) == 1 and "not steady" in p.warnings[0]
    if protocol == "auto":
        assert p.evidence.startswith("window inside trial protocol 1; protocol array: Stimulus-Tetanus")


def test_explicit_window_over_an_unsteady_force_is_refused_under_strict(short_tetanus, capsys):
    with pytest.raises(ValidationError, match="refused under strict: the force is not steady"):
        extract_rigs(short_tetanus, window="0.10:0.18", settings=ExtractSettings(strict=True))
    assert main(["extract", str(short_tetanus), "--window", "0.10:0.18", "--strict"]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "strict" in err
    assert main(["extract", str(short_tetanus), "--window", "0.01:0.09", "--strict"]) == 0   # the resting force is steady


def test_extract_prints_the_evidence_and_json_carries_it(short_tetanus, capsys):
    assert main(["extract", str(short_tetanus)]) == 0
    out = capsys.readouterr().out
    assert "trial protocol 1: isometric from protocol array: Stimulus-Tetanus" in out.replace("\n", " ")
    assert main(["extract", str(short_tetanus), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"][0]["evidence"].startswith("protocol array: Stimulus-Tetanus") and doc["skipped"] == []


def test_long_tetanus_uses_its_plateau(tmp_path):
    """A 0.5 s tetanus that fuses: the plateau mean, not the noise-raised peak."""
    (p,) = points_from_rigs(fx.write_tetanus_ddf(tmp_path / "long.ddf"))
    assert p.diagnostics["force_measure"] == "plateau mean"
    assert p.force_n == pytest.approx(fx.ACTIVE_N, abs=1e-3)


def _moving_average_peak(force, rate_hz, span_s=0.002):
    n = int(round(span_s * rate_hz)) | 1
    return float(np.max(np.convolve(force, np.ones(n) / n, mode="valid")))


def test_real_twitch_gives_its_peak_minus_the_baseline(shared_dir):
    """Where it applies: the real twitch.ddf (Stimulus-Twitch .1,.2) gives one point, its peak less the
    resting force, against an independent 2 ms moving-average peak and the median before 0.1 s."""
    twitch = shared_dir / "rig-samples" / "aurora-dmc" / "twitch.ddf"
    if not twitch.is_file():
        pytest.skip("twitch.ddf is not present")
    table = read_bench(twitch)
    force, time = table.force.to_numpy(), table.time.to_numpy()
    baseline = float(np.median(force[time < 0.1]))
    peak = _moving_average_peak(force, 10000.0)
    (p,) = points_from_rigs(twitch)
    assert p.evidence.startswith("protocol array: Stimulus-Twitch at 0.1 s")
    assert p.diagnostics["force_measure"] == "peak" and p.diagnostics["stimulus"] == "twitch"
    assert p.total_force_n == pytest.approx(peak, rel=REL_TOL)
    assert p.force_n == pytest.approx(peak - baseline, rel=REL_TOL)
    assert p.diagnostics["peak_time_s"] == pytest.approx(float(time[np.argmax(force)]), abs=1e-3)
    assert main(["extract", str(twitch)]) == 0


@pytest.mark.parametrize("protocol", [True, False])
def test_work_loop_fixture_is_recognized(tmp_path, protocol, capsys):
    """A Sine Wave protocol (or, without it, a length that oscillates) is a work loop, never 'not shortening'."""
    path = fx.write_work_loop_ddf(tmp_path / "loop.ddf", protocol=protocol)
    with pytest.raises(ValidationError) as caught:
        extract_rigs(path)
    message = caught.value.message
    assert "is a work-loop trial" in message and "actuator-design workloop" in message
    assert "shorten" not in message
    assert ("Sine Wave at 0.05 s" in message) if protocol else ("length oscillates" in message)
    assert main(["extract", str(path)]) == 3
    assert "work-loop trial" in capsys.readouterr().err


def test_real_workloop_is_recognized(shared_dir):
    path = shared_dir / "rig-samples" / "aurora-dmc" / "workloop.ddf"
    if not path.is_file():
        pytest.skip("workloop.ddf is not present")
    with pytest.raises(ValidationError, match=r"trial protocol 1 is a work-loop trial \(protocol array: Sine Wave "
                                              r"at 0\.01 s \(frequency 28 Hz, amplitude 3\.15 mm, cycles 6\) during "
                                              r"Stimulus-Train at 0\.012 s .*pulses 4, cycle frequency 28 Hz"):
        extract_rigs(path)


def test_work_loop_beside_a_tetanus_is_skipped_not_fatal(tmp_path):
    """In a file with a tetanus and a sine wave, the tetanus gives its point and the loop is listed."""
    t, length, force, stim, _ = fx.short_tetanus_signals()
    rate = fx.SHORT["rate_hz"]
    t2 = np.arange(int(0.5 * rate)) / rate
    loop_length = length[-1] + 0.3e-3 * np.sin(2 * np.pi * 20 * np.clip(t2 - 0.1, 0, 0.2))
    loop_force = force[-1] + 50.0 * (loop_length - length[-1])
    lines = ["0.000000\tStimulus-Tetanus\tStimulator\t0.1,275,0.2,0.081\t",
             "0.500000\tSine Wave\tLength Out\t20,0.3,4\t", "0.200000\tStop\t\t\t"]
    path = fx.write_ddf(tmp_path / "both.ddf", rate, np.r_[length[:5000], loop_length],
                        np.r_[force[:5000], loop_force], np.r_[stim[:5000], np.zeros(t2.size, int)], lines)
    extraction = extract_rigs(path)
    assert [p.protocol for p in extraction.points] == ["isometric"]
    assert [s.protocol for s in extraction.skipped] == ["work loop"]
    assert "Sine Wave at 0.5 s" in extraction.skipped[0].evidence


def test_extraction_reports_itself(short_tetanus):
    import matplotlib

    matplotlib.use("Agg")
    extraction = extract_rigs(short_tetanus)
    assert repr(extraction) == "Extraction(1 points, 0 trials skipped)"
    assert "protocol array: Stimulus-Tetanus at 0.1 s" in extraction.report()
    assert extraction._repr_html_().startswith("<pre>Extraction(1 points")
    assert extraction.to_dict()["schema_version"] == 1
    frame = extraction.to_frame()
    assert frame.loc[0, "force_n"] == extraction.points[0].force_n and frame.loc[0, "protocol"] == "isometric"
    assert extraction.plot().get_xlabel() == "length [mm]"
