"""Every row of Klute et al. (2002) Tables 1 and 2 scored against the klute2002 envelope.

The expected outcome per row, and why (default settings: printed precision, 0.02 FLo tolerance):

- Table 1 rows are force-length only, so the force-velocity and eccentric criteria are not
  assessed and the best verdict is "incomplete"; the force-length groups are stated per row.
- t1-rat1: k2 = 8.95 and k3 = −3.45 meet 9.0 ≤ k2 and k3 ≤ −3.5 only at printed precision (they
  round to 9.0 and −3.5); its curve is a band edge. Force-length passes.
- t1-frog2, t1-cat3, t1-model5: inside the bounds, curves inside the band: force-length passes.
- t1-human4: k2 = 28.23 meets "≤ 28.2" by printed precision, so the parameters pass; but its
  parabola, valid only over 0.82–1.28 Lo, is scored on the whole operating range and reaches
  −0.78 FLo at 0.7 Lo: 0.86 FLo below the band (lower edge t1-frog2) and negative. Band and
  sanity fail, verdict fail.
- Table 2 rows are force-velocity only and state no eccentric asymptote: "incomplete" at best.
- t2-human4 (Ralston et al. 1949, 0.81/0.81) fails eq 3d and 3e and lies above the band (upper
  edge t2-human7) by 0.11 FLo near v = 0.27: verdict fail. Klute et al. excluded it.
- t2-human6 (0.41/0.39) has f(1) = −0.014 FLo (b' < a' puts V0 below VLo): within the 0.02 FLo
  tolerance, so sanity passes.
"""

import pytest

from actuator_design.domain.candidate import Candidate, ForceLengthParameters, ForceVelocityParameters
from actuator_design.domain.envelope import get_envelope
from actuator_design.domain.literature import load_literature
from actuator_design.work.compare.score import score_candidate
from actuator_design.work.compare.settings import CompareSettings

P, F, NA = "pass", "fail", "not assessed"

# row id -> (verdict, parameters, band, sanity) of the row's own part
EXPECTED = {
    "t1-rat1": ("incomplete", P, P, P),
    "t1-frog2": ("incomplete", P, P, P),
    "t1-cat3": ("incomplete", P, P, P),
    "t1-human4": ("fail", P, F, F),
    "t1-model5": ("incomplete", P, P, P),
    "t2-rat1": ("incomplete", P, P, P),
    "t2-frog2": ("incomplete", P, P, P),
    "t2-cat3": ("incomplete", P, P, P),
    "t2-human4": ("fail", F, F, P),
    "t2-model5": ("incomplete", P, P, P),
    "t2-human6": ("incomplete", P, P, P),
    "t2-human7": ("incomplete", P, P, P),
    "t2-human8": ("incomplete", P, P, P),
}


def _candidate(row):
    if row.table == 1:
        return Candidate(row.id, force_length=ForceLengthParameters(**row.parameters))
    return Candidate(row.id, force_velocity=ForceVelocityParameters(**row.parameters))


@pytest.fixture(scope="module")
def env():
    return get_envelope("klute2002")


def test_every_row_has_an_expectation():
    assert set(EXPECTED) == {r.id for r in load_literature().rows}


@pytest.mark.parametrize("row_id", sorted(EXPECTED))
def test_row_verdict(env, row_id):
    row = load_literature().get(row_id)
    score = score_candidate(_candidate(row), env)
    verdict, params, band, sanity = EXPECTED[row_id]
    own, other = ("force_length", "force_velocity") if row.table == 1 else ("force_velocity", "force_length")
    assert score.verdict == verdict
    assert score.group_status(f"{own}.parameter") == params
    assert score.group_status(f"{own}.band") == band
    assert score.group_status(f"{own}.sanity") == sanity
    assert score.group_status(other) == NA
    assert score.group_status("eccentric") == NA


def test_human4_force_length_details(env):
    score = score_candidate(_candidate(load_literature().get("t1-human4")), env)
    band = score.group("force_length.band.excursion")[0]
    assert band.value == pytest.approx(0.856, abs=0.002)
    assert band.where == "L/Lo = 0.700" and band.details["edge_row"] == "t1-frog2"
    assert band.details["side"] == "below"
    exact = score_candidate(_candidate(load_literature().get("t1-human4")), env, CompareSettings(precision="exact"))
    assert exact.group_status("force_length.parameter") == F
    assert [c.name for c in exact.failures if ".parameter." in c.name] == ["force_length.parameter.k2"]


def test_rat_bounds_met_only_at_printed_precision(env):
    exact = score_candidate(_candidate(load_literature().get("t1-rat1")), env, CompareSettings(precision="exact"))
    assert {c.name for c in exact.failures} == {"force_length.parameter.k2", "force_length.parameter.k3"}


def test_human4_force_velocity_details(env):
    score = score_candidate(_candidate(load_literature().get("t2-human4")), env)
    failed = {c.name for c in score.failures}
    assert failed == {"force_velocity.parameter.a_rel", "force_velocity.parameter.b_rel",
                      "force_velocity.band.excursion"}
    band = score.group("force_velocity.band.excursion")[0]
    assert band.details["edge_row"] == "t2-human7" and band.details["side"] == "above"
    # independent check: Hill law of the row minus the human7 edge at the reported velocity
    v = band.details["at"]
    expected = 0.81 * 1.81 / (v + 0.81) - 0.81 - (0.41 * 1.41 / (v + 0.41) - 0.41)
    assert band.value == pytest.approx(expected, abs=1e-9)


def test_rows_with_an_eccentric_asymptote_pass_overall(env):
    row_fl, row_fv = load_literature().get("t1-model5"), load_literature().get("t2-model5")
    cand = Candidate("model", ForceLengthParameters(**row_fl.parameters),
                     ForceVelocityParameters(**row_fv.parameters, eccentric_asymptote=1.3))
    score = score_candidate(cand, env)
    assert score.verdict == "pass" and score.score == 100.0
