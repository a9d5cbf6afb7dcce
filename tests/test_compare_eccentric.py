"""Eccentric criterion: stated asymptotes, asymptotes estimated from lengthening samples."""

import numpy as np
import pytest

from actuator_design.domain.candidate import Candidate, ForceVelocityParameters, SampledCurve
from actuator_design.domain.envelope import get_envelope
from actuator_design.models import force_velocity
from actuator_design.work.compare.eccentric import estimate_asymptote
from actuator_design.work.compare.score import score_candidate
from actuator_design.work.compare.settings import CompareSettings


@pytest.fixture(scope="module")
def env():
    return get_envelope("klute2002")


def _ecc(score):
    return {c.name: c for c in score.group("eccentric")}


@pytest.mark.parametrize("asym, passed, margin", [(1.3, True, 1 / 6), (1.2, True, 0.0), (1.8, True, 0.0),
                                                  (1.1, False, -1 / 6), (2.0, False, -1 / 3)])
def test_stated_asymptote(env, asym, passed, margin):
    c = _ecc(score_candidate(Candidate("c", force_velocity=ForceVelocityParameters(0.25, 0.25, asym)), env))
    assert c["eccentric.asymptote"].passed is passed
    assert c["eccentric.asymptote"].margin == pytest.approx(margin, abs=1e-12)


def test_asymptote_range_is_a_setting(env):
    cand = Candidate("c", force_velocity=ForceVelocityParameters(0.25, 0.25, 2.0))
    score = score_candidate(cand, env, CompareSettings(eccentric_range=(1.5, 2.2)))
    assert score.group_status("eccentric") == "pass"


def test_no_asymptote_is_not_assessed(env):
    score = score_candidate(Candidate("c", force_velocity=ForceVelocityParameters(0.25, 0.25)), env)
    assert _ecc(score)["eccentric.asymptote"].passed is None


@pytest.mark.parametrize("asym, passed", [(1.5, True), (1.25, True), (2.2, False)])
def test_asymptote_estimated_from_hyperbolic_samples(env, asym, passed):
    v = np.linspace(-3, 1, 81)
    f = force_velocity(v, 0.25, 0.25, asymptote=asym)
    c = _ecc(score_candidate(Candidate("c", force_velocity=SampledCurve("force_velocity", v, f)), env))
    assert c["eccentric.rise"].passed is True
    assert c["eccentric.asymptote"].value == pytest.approx(asym, rel=1e-6)
    assert c["eccentric.asymptote"].passed is passed


def test_estimate_is_exact_for_the_model_hyperbola():
    v = np.linspace(-2, -0.05, 30)
    f = force_velocity(v, 0.3, 0.3, asymptote=1.6)
    a_hat, b_e = estimate_asymptote(v, f, 0.0)
    assert a_hat == pytest.approx(1.6, rel=1e-9)


def test_linear_rise_without_levelling_off_is_not_assessed(env):
    v = np.linspace(-0.5, 1, 31)
    c = _ecc(score_candidate(Candidate("damper", force_velocity=SampledCurve("force_velocity", v, 1 - v)), env))
    assert c["eccentric.rise"].passed is True
    assert c["eccentric.asymptote"].passed is None
    assert "1.5" in c["eccentric.asymptote"].message


def test_linear_rise_beyond_the_range_fails(env):
    v = np.linspace(-1.5, 1, 51)
    c = _ecc(score_candidate(Candidate("damper", force_velocity=SampledCurve("force_velocity", v, 1 - v)), env))
    assert c["eccentric.asymptote"].passed is False and c["eccentric.asymptote"].value == pytest.approx(2.5)


def test_force_falling_when_lengthening_fails_rise(env):
    v = np.linspace(-1, 1, 41)
    f = np.where(v < 0, 1 + 0.3 * v, 1 - v)   # yields when stretched
    c = _ecc(score_candidate(Candidate("c", force_velocity=SampledCurve("force_velocity", v, f)), env))
    assert c["eccentric.rise"].passed is False
