"""A fitted (parametric) curve is judged only where it rests on data: its valid range.

The rule mirrors the Table 1 footnotes: a curve is not judged where it is an extrapolation. The
expected values are computed independently here from eq (1) / eq (2) and the band's own edges.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from actuator_design.domain import fit_result as fr
from actuator_design.domain.candidate import Candidate, ForceLengthParameters, ForceVelocityParameters
from actuator_design.domain.envelope import get_envelope
from actuator_design.domain.literature import load_literature
from actuator_design.errors import ValidationError
from actuator_design.models import force_length, hill_force_normalized
from actuator_design.work.candidate_files import load_candidate
from actuator_design.work.compare.score import score_candidate
from actuator_design.work.compare.settings import CompareSettings

# McKibben-like eq (1) constants (the bundled campaign's fit at Lo = 300 mm): convex, so the
# parabola runs far above the band beyond the measured 0.8-1.0 L/Lo and below zero at 0.7 L/Lo.
K = (2.6229, -1.0386, -0.5843)
QUALITY = fr.FitQuality(n=30, dof=27, rms_n=1.0, rms=0.01, r2=0.99)


@pytest.fixture(scope="module")
def envelope():
    return get_envelope("klute2002")


def _criteria(score):
    return {c.name: c for c in score.criteria}


def _fl_fit(lo_m=0.3, lengths=(0.24, 0.30), k=K):
    return fr.ForceLengthFit(*k, lo_m, 500.0, "given", "fit at Lo", float("nan"), float("nan"),
                             lengths[0], lengths[1], QUALITY, "optimal", "CLARABEL")


def _write_fit(tmp_path, fl=None, fv=None, edit=None):
    doc = fr.FitReport(fl, fv, source="rig.csv").to_dict()
    if edit:
        edit(doc)
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def _excursion(x, f, band):
    lo, hi = band.at(x)
    return np.maximum(np.maximum(lo - f, f - hi), 0.0)


def test_fit_result_states_its_normalized_ranges():
    fl = _fl_fit().to_dict()
    assert fl["length_range"] == pytest.approx([0.8, 1.0], rel=1e-12)
    hill = fr.HillSolution(60.0, 0.05, 300.0, 0.2, 0.22, 0.25, 1.0, "force", "optimal", "CLARABEL")
    fv = fr.ForceVelocityFit(hill, hill, "given", 0.23, False, 0.01, 0.2, QUALITY)
    assert fv.to_dict()["velocity_range"] == pytest.approx([0.01 / 0.23, 0.2 / 0.23], rel=1e-12)
    # VLo not given: normalized by the fitted V0 = 0.25 m/s
    fv0 = fr.ForceVelocityFit(hill, hill, "fitted", None, True, 0.0, 0.2, QUALITY)
    assert fv0.velocity_range == pytest.approx((0.0, 0.8), rel=1e-12)
    # older documents without the keys read back the same
    old = dict(fl)
    del old["length_range"]
    assert fr.ForceLengthFit.from_dict(old).length_range == pytest.approx((0.8, 1.0), rel=1e-12)


def test_fit_over_0_8_to_1_0_is_judged_there_only(tmp_path, envelope):
    path = _write_fit(tmp_path, _fl_fit())
    candidate = load_candidate(path)
    assert candidate.force_length.valid_range == pytest.approx((0.8, 1.0), rel=1e-12)
    c = _criteria(score_candidate(candidate, envelope))

    band = envelope.force_length_band
    x = np.concatenate([[0.8], band.x[(band.x >= 0.8) & (band.x <= 1.0)], [1.0]])
    f = force_length(x, *K)
    exc = _excursion(x, f, band)
    excursion = c["force_length.band.excursion"]
    assert excursion.details["assessed_range"] == pytest.approx([0.8, 1.0], abs=1e-9)
    assert excursion.value == pytest.approx(exc.max(), abs=1e-12)
    assert excursion.details["at"] == pytest.approx(x[np.argmax(exc)], abs=1e-12)
    assert 0.8 <= excursion.details["at"] <= 1.0

    coverage = c["force_length.band.coverage"]
    assert coverage.value == pytest.approx(0.4, abs=1e-9)      # (1.0 - 0.8) / (1.2 - 0.7)
    assert coverage.passed is None and coverage.status == "not assessed"
    assert "the fit covers only 0.8–1 L/Lo" in coverage.message
    assert "measuring over 0.7–1.2 L/Lo would let it be judged" in coverage.message

    # sanity on the same interval: eq (1) at 0.8 is its minimum there (it rises on 0.8-1.0)
    non_negative = c["force_length.sanity.non_negative"]
    assert non_negative.passed is True
    assert non_negative.value == pytest.approx(float(force_length(0.8, *K)), abs=1e-12)
    assert "judged over 0.8–1 only" in non_negative.message


def test_the_same_constants_without_a_range_are_judged_on_the_whole_operating_range(envelope):
    c = _criteria(score_candidate(Candidate("k", ForceLengthParameters(*K)), envelope))
    assert "force_length.band.coverage" not in c
    band = envelope.force_length_band
    exc = _excursion(band.x, force_length(band.x, *K), band)
    assert c["force_length.band.excursion"].value == pytest.approx(exc.max(), abs=1e-12)
    assert c["force_length.band.excursion"].where == "L/Lo = 1.200"
    assert c["force_length.sanity.non_negative"].passed is False
    assert c["force_length.sanity.non_negative"].value == pytest.approx(float(force_length(0.7, *K)), abs=1e-12)


def test_a_valid_range_wider_than_the_operating_range_changes_nothing_but_adds_coverage(envelope):
    plain = _criteria(score_candidate(Candidate("k", ForceLengthParameters(*K)), envelope))
    wide = _criteria(score_candidate(Candidate("k", ForceLengthParameters(*K, valid_range=(0.5, 1.5))), envelope))
    for name in ("force_length.band.excursion", "force_length.sanity.non_negative", "force_length.sanity.peak"):
        assert wide[name].value == plain[name].value and wide[name].passed == plain[name].passed
    assert wide["force_length.band.coverage"].passed is True
    assert wide["force_length.band.coverage"].value == pytest.approx(1.0)


def test_human_row_like_a_literature_row(envelope):
    """The human parabola (Table 1, valid 0.82-1.28 Lo) fails at 0.7 when extrapolated, passes the
    band on its own range; with --min-coverage at its coverage the band group passes."""
    human = load_literature().get("t1-human4")
    k = tuple(human.parameters[p] for p in ("k1", "k2", "k3"))
    unrestricted = _criteria(score_candidate(Candidate("h", ForceLengthParameters(*k)), envelope))
    assert unrestricted["force_length.band.excursion"].passed is False
    assert unrestricted["force_length.sanity.non_negative"].value == pytest.approx(float(force_length(0.7, *k)))
    lo, hi = human.length_range
    restricted = Candidate("h", ForceLengthParameters(*k, valid_range=(lo, hi)))
    expected = (min(hi, 1.2) - max(lo, 0.7)) / 0.5
    score = score_candidate(restricted, envelope)
    c = _criteria(score)
    assert c["force_length.band.excursion"].passed is True
    assert c["force_length.band.coverage"].value == pytest.approx(expected)
    assert score.group_status("force_length.band") == "not assessed"
    relaxed = score_candidate(restricted, envelope, CompareSettings(min_coverage=expected - 1e-9))
    assert relaxed.group_status("force_length.band") == "pass"


def test_valid_range_outside_the_operating_range_is_not_assessed(envelope):
    c = _criteria(score_candidate(Candidate("k", ForceLengthParameters(*K, valid_range=(1.3, 1.5))), envelope))
    assert c["force_length.band.excursion"].passed is None
    assert "does not reach the operating range" in c["force_length.band.excursion"].message
    assert c["force_length.band.coverage"].passed is None and c["force_length.band.coverage"].value == 0.0
    assert c["force_length.sanity.non_negative"].passed is None


def test_force_velocity_valid_range(envelope):
    a, b = 1.0, 1.0   # flatter than the band: 0.13 FLo above it at v = 0.28, little near v = 0
    part = ForceVelocityParameters(a, b, valid_range=(0.0, 0.05))
    c = _criteria(score_candidate(Candidate("fv", force_velocity=part), envelope))
    band = envelope.force_velocity_band
    x = np.concatenate([band.x[band.x <= 0.05], [0.05]])
    exc = _excursion(x, hill_force_normalized(x, a, b), band)
    assert c["force_velocity.band.excursion"].value == pytest.approx(exc.max(), abs=1e-12)
    assert c["force_velocity.band.excursion"].details["assessed_range"] == pytest.approx([0.0, 0.05])
    assert c["force_velocity.band.coverage"].value == pytest.approx(0.05)
    assert "V/VLo" in c["force_velocity.band.coverage"].message
    full = _criteria(score_candidate(Candidate("fv", force_velocity=ForceVelocityParameters(a, b)), envelope))
    assert full["force_velocity.band.excursion"].value > 2 * c["force_velocity.band.excursion"].value
    # parameter criteria judge the constants, whatever the range
    for p in ("a_rel", "b_rel"):
        assert c[f"force_velocity.parameter.{p}"].to_dict() == full[f"force_velocity.parameter.{p}"].to_dict()


def test_fit_json_velocity_range_becomes_a_concentric_valid_range(tmp_path):
    hill = fr.HillSolution(60.0, 0.05, 300.0, 0.2, 0.22, 0.25, 1.0, "force", "optimal", "CLARABEL")
    fv = fr.ForceVelocityFit(hill, hill, "given", 0.23, False, 0.02, 0.2, QUALITY)
    candidate = load_candidate(_write_fit(tmp_path, fv=fv))
    assert candidate.force_velocity.valid_range == pytest.approx((0.0, 0.2 / 0.23), rel=1e-12)


def test_fit_json_written_before_the_keys_existed(tmp_path):
    def strip(doc):
        del doc["force_length"]["length_range"]
    candidate = load_candidate(_write_fit(tmp_path, _fl_fit(), edit=strip))
    assert candidate.force_length.valid_range == pytest.approx((0.8, 1.0), rel=1e-12)

    def unknown(doc):
        doc["force_length"]["length_range"] = None
        doc["force_length"]["length_range_mm"] = [None, None]
    assert load_candidate(_write_fit(tmp_path, _fl_fit(), edit=unknown)).force_length.valid_range is None


def test_parameter_file_valid_range(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[force_length]\nk1 = -6.2\nk2 = 12.6\nk3 = -5.4\nvalid_range = [0.75, 1.1]\n"
                    "[force_velocity]\na_rel = 0.25\nb_rel = 0.25\nvalid_range = [0.0, 0.6]\n", encoding="utf-8")
    c = load_candidate(path)
    assert c.force_length.valid_range == (0.75, 1.1)
    assert c.force_velocity.valid_range == (0.0, 0.6)
    assert c.to_dict()["force_length"]["valid_range"] == [0.75, 1.1]
    plain = tmp_path / "p.toml"
    plain.write_text("[force_length]\nk1 = -6.2\nk2 = 12.6\nk3 = -5.4\n", encoding="utf-8")
    assert load_candidate(plain).force_length.valid_range is None


@pytest.mark.parametrize("value, problem", [
    ("[1.0, 0.8]", "is empty"),
    ("[0.0, 1.0]", "non-positive length"),
    ("[0.8]", "is not a pair"),
    ('"0.8-1.0"', "is not a pair"),
    ('[0.8, "x"]', "is not a number"),
])
def test_bad_valid_range_is_a_one_line_error_naming_the_file(tmp_path, value, problem):
    path = tmp_path / "bad.toml"
    path.write_text(f"[force_length]\nk1 = -6.2\nk2 = 12.6\nk3 = -5.4\nvalid_range = {value}\n", encoding="utf-8")
    with pytest.raises(ValidationError) as info:
        load_candidate(path)
    line = info.value.one_line()
    assert "\n" not in line and str(path) in line and problem in line and "valid_range" in line


def test_check_cli_reports_the_coverage_of_a_fit(tmp_path, capsys):
    from actuator_design.cli.main import main

    path = _write_fit(tmp_path, _fl_fit())
    rc = main(["check", str(path), "--rows", "t1-rat1,t1-frog2,t1-cat3,t1-human4", "--json"])
    assert rc == 1   # the curve leaves the band within 0.8-1.0 and k1 > 0
    out = json.loads(capsys.readouterr().out)
    criteria = {c["name"]: c for c in out["candidates"][0]["criteria"]}
    assert criteria["force_length.band.coverage"]["status"] == "not assessed"
    assert criteria["force_length.band.coverage"]["value"] == pytest.approx(0.4, abs=1e-9)


def test_report_figure_draws_the_extrapolation_dashed(tmp_path):
    from actuator_design.report.figures import force_length_figure
    from actuator_design.work.pipeline import PipelineOptions, assess

    assessment = assess([_write_fit(tmp_path, _fl_fit())], PipelineOptions())
    svg = force_length_figure(assessment).svg.decode("utf-8")
    assert "fitted over 0.8–1 L/Lo" in svg
    assert "candidate outside its fitted range (extrapolated, not judged)" in svg
