"""Physical sanity criteria and the ranking score."""

import math

import numpy as np
import pytest

from actuator_design.domain.candidate import (
    Candidate, ForceLengthParameters, ForceVelocityParameters, SampledCurve,
)
from actuator_design.domain.envelope import get_envelope
from actuator_design.work.compare.sanity import largest_rise
from actuator_design.work.compare.score import score_candidate


@pytest.fixture(scope="module")
def env():
    return get_envelope("klute2002")


def _crit(score, name):
    (c,) = [c for c in score.criteria if c.name == name]
    return c


def test_convex_parabola_has_no_peak(env):
    c = _crit(score_candidate(Candidate("c", ForceLengthParameters(2.0, -4.0, 3.0)), env), "force_length.sanity.peak")
    assert c.passed is False and "no maximum" in c.message


def test_peak_location_and_margin(env):
    c = _crit(score_candidate(Candidate("c", ForceLengthParameters(-6.0, 8.4, -1.94)), env), "force_length.sanity.peak")
    assert c.value == pytest.approx(0.7) and c.margin == pytest.approx(0.1) and c.passed


def test_sampled_peak_at_data_end_is_not_assessed(env):
    l = np.linspace(0.7, 1.0, 16)
    c = _crit(score_candidate(Candidate("c", SampledCurve("force_length", l, l)), env), "force_length.sanity.peak")
    assert c.passed is None


def test_sampled_force_velocity_rising_fails_decreasing(env):
    v = np.linspace(0, 1, 11)
    f = 1 - v + np.where(v > 0.5, 0.2 * (v - 0.5) * 4, 0)   # creeps up after 0.5
    c = _crit(score_candidate(Candidate("c", force_velocity=SampledCurve("force_velocity", v, f)), env),
              "force_velocity.sanity.decreasing")
    rise, j = largest_rise(f)
    assert c.passed is (rise <= 0.02) and c.value == pytest.approx(rise)


def test_largest_rise_catches_slow_creep():
    f = np.array([1.0, 0.5, 0.51, 0.52, 0.53, 0.54, 0.55])
    assert largest_rise(f)[0] == pytest.approx(0.05)


def test_negative_force_fails(env):
    score = score_candidate(Candidate("c", force_velocity=ForceVelocityParameters(0.41, 0.12)), env)
    c = _crit(score, "force_velocity.sanity.non_negative")
    assert c.passed is False
    assert c.value == pytest.approx(0.12 * 1.41 / 1.12 - 0.41)
    assert score.group_status("force_velocity.parameter") == "pass"   # another box corner


def test_undefined_hill_law_fails_not_crashes(env):
    score = score_candidate(Candidate("c", force_velocity=ForceVelocityParameters(0.3, -0.2)), env)
    assert _crit(score, "force_velocity.band.excursion").passed is False
    assert _crit(score, "force_velocity.sanity.decreasing").passed is False


def test_score_formula(env):
    score = score_candidate(Candidate("c", ForceLengthParameters(-13.5, 9.0, -14.0)), env)
    expected = 100 * sum(c.quality for c in score.criteria) / len(score.criteria)
    assert score.score == pytest.approx(round(expected, 1))
    peak = _crit(score, "force_length.sanity.peak")
    assert peak.quality == pytest.approx(math.exp(peak.margin / 0.1))
    assert all(c.quality == 0 for c in score.not_assessed)
    assert score.to_dict()["verdict"] == "fail"
