"""Candidates with measured force-velocity samples beside (or instead of) a Hill fit, and how the bench
chain builds those samples (tests/test_fv_normalization.py)."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.domain.candidate import Candidate, ForceVelocityParameters, SampledCurve
from actuator_design.domain.envelope import get_envelope
from actuator_design.models import hill_force_normalized
from actuator_design.work.compare.score import score_candidate


@pytest.fixture(scope="module")
def envelope():
    return get_envelope("klute2002")


def _criterion(score, name):
    return next(c for c in score.criteria if c.name == name)


def _hill_samples(a, b, n=21):
    v = np.linspace(0.0, 1.0, n)
    return SampledCurve("force_velocity", v, hill_force_normalized(v, a, b))


def test_samples_decide_the_band_and_the_fit_decides_the_parameters(envelope):
    """A concave measured curve fails the band although the Hill constants beside it are admissible."""
    v = np.linspace(0.0, 1.0, 11)
    concave = SampledCurve("force_velocity", v, 1.0 - v ** 2)
    c = Candidate("c", force_velocity=ForceVelocityParameters(0.25, 0.25), force_velocity_samples=concave)
    s = score_candidate(c, envelope)
    assert _criterion(s, "force_velocity.parameter.a_rel").passed is True
    band = _criterion(s, "force_velocity.band.excursion")
    # independent: the largest excursion of 1 - v^2 above the band's upper edge on the samples' grid
    lo, hi = envelope.force_velocity_band.at(np.linspace(0, 1, 1001))
    expected = np.max(np.maximum(1 - np.linspace(0, 1, 1001) ** 2 - hi, 0))
    assert band.passed is False and band.value == pytest.approx(expected, abs=2e-3)
    assert _criterion(s, "force_velocity.band.coverage").passed is True
    assert any("measured samples" in n for n in s.notes)


def test_samples_without_a_fit_leave_the_parameters_not_assessed(envelope):
    c = Candidate("c", force_velocity_samples=_hill_samples(0.25, 0.25))
    s = score_candidate(c, envelope)
    assert _criterion(s, "force_velocity.parameter.a_rel").passed is None
    assert _criterion(s, "force_velocity.band.excursion").passed is True
    assert s.verdict != "pass"
    assert c.to_dict()["force_velocity"] is None and c.to_dict()["force_velocity_samples"]["n"] == 21


def test_scoring_samples_equals_scoring_them_as_the_part(envelope):
    samples = _hill_samples(0.3, 0.3)
    with_samples = score_candidate(Candidate("a", force_velocity=ForceVelocityParameters(0.3, 0.3),
                                             force_velocity_samples=samples), envelope)
    as_part = score_candidate(Candidate("b", force_velocity=samples), envelope)
    for name in ("force_velocity.band.excursion", "force_velocity.sanity.decreasing"):
        assert _criterion(with_samples, name).value == _criterion(as_part, name).value


def test_a_stated_eccentric_asymptote_still_counts_beside_concentric_samples(envelope):
    c = Candidate("c", force_velocity=ForceVelocityParameters(0.25, 0.25, eccentric_asymptote=1.3),
                  force_velocity_samples=_hill_samples(0.25, 0.25))
    assert _criterion(score_candidate(c, envelope), "eccentric.asymptote").passed is True


def test_combining_two_sources_of_samples_is_an_error():
    from actuator_design.errors import ValidationError

    a = Candidate("a", force_velocity_samples=_hill_samples(0.25, 0.25))
    with pytest.raises(ValidationError):
        a.combined(Candidate("b", force_velocity_samples=_hill_samples(0.3, 0.3)))
