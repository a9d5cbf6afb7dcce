"""Band criteria: box corners, sampled curves, coverage, and where a curve leaves the band."""

import numpy as np
import pytest

from actuator_design.domain.candidate import Candidate, ForceLengthParameters, SampledCurve
from actuator_design.domain.envelope import get_envelope
from actuator_design.models import force_length, hill_force_normalized
from actuator_design.work.compare.score import score_candidate
from actuator_design.work.compare.settings import CompareSettings


@pytest.fixture(scope="module")
def env():
    return get_envelope("klute2002")


def _crit(score, name):
    (c,) = [c for c in score.criteria if c.name == name]
    return c


def test_box_corner_passes_parameters_and_fails_band(env):
    score = score_candidate(Candidate("corner", ForceLengthParameters(-13.5, 9.0, -14.0)), env)
    assert score.group_status("force_length.parameter") == "pass"
    assert score.group_status("force_length.band") == "fail"
    band = _crit(score, "force_length.band.excursion")
    # independent: corner minus the band's lower edge; at 1.2 only the human row can be lowest
    f = force_length(1.2, -13.5, 9.0, -14.0)
    human = force_length(1.2, -13.43, 28.23, -13.96)
    assert band.value == pytest.approx(human - f, abs=1e-9)
    assert band.where == "L/Lo = 1.200" and band.details["fraction_inside"] == 0.0
    assert "below" in band.message and "t1-human4" in band.message
    assert score.verdict == "fail"


def test_linear_damper_fails_force_velocity_with_largest_excursion(env):
    v = np.linspace(0, 1, 21)
    score = score_candidate(Candidate("damper", force_velocity=SampledCurve("force_velocity", v, 1 - v)), env)
    band = _crit(score, "force_velocity.band.excursion")
    assert band.passed is False
    # independent: max over a fine grid of (1 - v) minus the highest Table 2 band row curve
    rows = [(0.356, 0.38), (0.27, 0.28), (0.27, 0.30), (0.224, 0.224), (0.41, 0.39), (0.41, 0.41), (0.12, 0.12)]
    x = np.linspace(0, 1, 100001)
    upper = np.max([hill_force_normalized(x, a, b) for a, b in rows], axis=0)
    expected = np.max((1 - x) - upper)
    assert band.value == pytest.approx(expected, abs=2e-4)
    assert float(band.where.split("=")[1]) == pytest.approx(x[np.argmax((1 - x) - upper)], abs=0.01)
    assert band.details["side"] == "above" and band.details["outside"]
    assert score.group_status("force_velocity") == "fail"


def test_sampled_hill_quarter_passes_force_velocity(env):
    v = np.linspace(0, 1, 41)
    curve = SampledCurve("force_velocity", v, hill_force_normalized(v, 0.25, 0.25))
    score = score_candidate(Candidate("hill", force_velocity=curve), env)
    assert score.group_status("force_velocity.band") == "pass"
    assert score.group_status("force_velocity.sanity") == "pass"
    assert _crit(score, "force_velocity.band.coverage").value == pytest.approx(1.0)
    assert score.group_status("force_velocity") == "pass"
    assert not score.group("force_velocity.parameter") and score.notes  # eq 3d/3e bounds: n/a to samples


def test_simulator_overestimating_short_lengths_reports_where(env):
    l = np.linspace(0.7, 1.2, 26)
    f = np.where(l < 0.85, 0.9, force_length(l, -6.25, 12.5, -5.25))  # model row, but flat 0.9 below 0.85
    score = score_candidate(Candidate("sim", SampledCurve("force_length", l, f)), env)
    band = _crit(score, "force_length.band.excursion")
    assert band.passed is False and band.details["side"] == "above"
    (run,) = band.details["outside"]
    assert run["side"] == "above" and run["from"] == pytest.approx(0.7) and run["to"] < 0.86
    assert band.where == "L/Lo = 0.700"


def test_partial_coverage_is_not_assessed_not_passed(env):
    l = np.linspace(0.9, 1.1, 11)
    curve = SampledCurve("force_length", l, force_length(l, -6.25, 12.5, -5.25))
    score = score_candidate(Candidate("short", curve), env)
    cov = _crit(score, "force_length.band.coverage")
    assert cov.passed is None and cov.value == pytest.approx(0.4)
    assert _crit(score, "force_length.band.excursion").passed is True
    assert score.group_status("force_length.band") == "not assessed"
    relaxed = score_candidate(Candidate("short", curve), env, CompareSettings(min_coverage=0.3))
    assert relaxed.group_status("force_length.band") == "pass"


def test_samples_are_never_extrapolated(env):
    # a curve that is fine on 0.95-1.2 but whose straight-line extension would leave the band
    l = np.array([0.95, 1.0, 1.2])
    curve = SampledCurve("force_length", l, force_length(l, -6.25, 12.5, -5.25))
    band = _crit(score_candidate(Candidate("c", curve), env), "force_length.band.excursion")
    assert band.details["assessed_range"][0] == pytest.approx(0.95)
    assert band.details["coverage"] == pytest.approx(0.5)


def test_samples_outside_the_range_are_not_assessed(env):
    curve = SampledCurve("force_length", np.array([1.3, 1.4]), np.array([0.5, 0.3]))
    score = score_candidate(Candidate("c", curve), env)
    assert _crit(score, "force_length.band.excursion").passed is None
    assert score.verdict == "incomplete"


def test_rms_and_fraction_inside_are_length_weighted(env):
    # f shifted up by a constant over the whole range: fraction inside depends on band height
    l = np.linspace(0.7, 1.2, 501)
    f = force_length(l, -6.25, 12.5, -5.25) + 0.5
    band = _crit(score_candidate(Candidate("c", SampledCurve("force_length", l, f)), env),
                 "force_length.band.excursion")
    lo, hi = env.force_length_band.at(l)
    exc = np.maximum(f - hi, 0)
    assert band.details["rms_excursion"] == pytest.approx(np.sqrt(np.trapezoid(exc ** 2, l) / 0.5), rel=1e-6)
    assert band.details["fraction_inside"] == pytest.approx(np.mean(exc == 0), abs=0.01)


def test_derived_force_length_envelope_checks_force_length_only():
    from actuator_design.domain.envelope import envelope_from_selection
    from actuator_design.domain.literature import load_literature

    env = envelope_from_selection(load_literature(), ids=["t1-rat1", "t1-frog2", "t1-cat3", "t1-model5"])
    score = score_candidate(Candidate("model", ForceLengthParameters(-6.25, 12.5, -5.25)), env)
    assert score.verdict == "pass"
    assert not score.group("force_velocity") and not score.group("eccentric")
