"""The assessment pipeline shared by `report` and `demo`: input classification, fits, findings, power."""

from __future__ import annotations

import hashlib
import math

import pytest
from scipy.optimize import minimize_scalar

from actuator_design.domain.candidate import Candidate, ForceVelocityParameters, SampledCurve
from actuator_design.errors import InputFileError, UsageError
from actuator_design.models import hill_force_normalized
from actuator_design.work.options import EnvelopeOptions, FitOptions
from actuator_design.work.pipeline import PipelineOptions, assess, classify, key_findings, peak_power
from report_inputs import MCKIBBEN, MUSCLE, write_candidate, write_tidy_table


@pytest.mark.parametrize("name, text, role", [
    ("a.toml", "k1 = -6\n", "candidate"),
    ("a.json", '{"kind": "fit", "schema_version": 1}', "fit"),
    ("a.json", '{"k1": -6, "k2": 12, "k3": -5}', "candidate"),
    ("fl.csv", "l,f\n0.8,0.7\n1.0,1.0\n", "candidate"),
    ("fv.csv", "# samples\nV/VLo,F/FLo\n0,1\n0.5,0.3\n", "candidate"),
    ("dim.csv", "# lo_mm = 200\nL [mm],F [N]\n150,10\n200,20\n", "candidate"),
    ("bench.csv", "length [mm],force [N]\n150,10\n200,20\n", "bench"),
    ("rig.ddf", "DMCv5.3 Data File\n", "bench"),
])
def test_classify_by_content_and_suffix(tmp_path, name, text, role):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    assert classify(path) == role


def test_assess_candidate_file_records_provenance_and_verdict(tmp_path):
    path = write_candidate(tmp_path / "pam.toml", MCKIBBEN, name="PAM-3")
    a = assess([path])
    assert a.candidate.name == "PAM-3"
    assert a.verdict == "fail"
    assert a.inputs[0].sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert a.inputs[0].role == "candidate" and a.inputs[0].size == path.stat().st_size
    assert a.fit is None and a.points == () and a.extraction == ()
    failed = {c.name for c in a.score.failures}
    assert {"force_length.parameter.k1", "force_velocity.parameter.a_rel", "eccentric.asymptote"} <= failed
    assert a.to_dict()["verdict"] == "fail"


def test_muscle_model_rows_pass(tmp_path):
    a = assess([write_candidate(tmp_path / "muscle.toml", MUSCLE)])
    assert a.verdict == "pass"
    # With nothing failing, the summary shows the passes closest to their bounds, smallest margin first.
    margins = [next(c.margin for c in a.score.criteria if c.name == f.criterion) for f in a.findings]
    assert [f.status for f in a.findings] == ["pass"] * 3
    assert margins == sorted(margins)


def test_key_findings_worst_failure_first(tmp_path):
    score = assess([write_candidate(tmp_path / "m.toml", MCKIBBEN)]).score
    findings = key_findings(score)
    assert len(findings) == 3 and all(f.status == "fail" for f in findings)
    qualities = [next(c.quality for c in score.criteria if c.name == f.criterion) for f in findings]
    assert qualities == sorted(qualities)
    assert min(qualities) == min(c.quality for c in score.failures)
    assert f"(and {len(score.failures) - 3} more failed criteria" in findings[-1].text


@pytest.mark.parametrize("a_rel, b_rel", [(0.25, 0.25), (0.12, 0.41), (0.6, 0.3)])
def test_peak_power_matches_numerical_maximum(a_rel, b_rel):
    candidate = Candidate("c", force_velocity=ForceVelocityParameters(a_rel, b_rel),
                          scales={"f0_n": 200.0, "v0_mm_s": 500.0})
    peak = peak_power(candidate)
    best = minimize_scalar(lambda v: -float(hill_force_normalized(v, a_rel, b_rel)) * v,
                           bounds=(0.0, b_rel / a_rel), method="bounded", options={"xatol": 1e-10})
    assert peak.v_rel == pytest.approx(best.x, abs=1e-6)
    assert peak.p_rel == pytest.approx(-best.fun, rel=1e-9)
    assert peak.power_w == pytest.approx(peak.p_rel * 200.0 * 0.5, rel=1e-12)
    assert peak.velocity_mm_s == pytest.approx(peak.v_rel * 500.0, rel=1e-12)


def test_peak_power_of_samples_is_the_sample_maximum():
    curve = SampledCurve("force_velocity", [-0.5, 0.0, 0.2, 0.4, 0.8], [1.2, 1.0, 0.5, 0.3, 0.05])
    peak = peak_power(Candidate("s", force_velocity=curve))
    assert (peak.v_rel, peak.p_rel) == (0.4, pytest.approx(0.12))
    assert peak.power_w is None


def test_tidy_table_is_fitted_and_points_normalized(tmp_path):
    path = write_tidy_table(tmp_path / "bench.csv", lo_mm=150.0, f0_n=400.0)
    a = assess([path])
    fl, fv = a.fit.force_length, a.fit.force_velocity
    assert fl.lo_m == pytest.approx(0.150, rel=5e-3) and fl.f0_n == pytest.approx(400.0, rel=5e-3)
    assert a.candidate.force_length.k1 == pytest.approx(-6.25, abs=0.3)
    assert fv.a_rel == pytest.approx(0.3, abs=0.03)
    (fl_points,) = a.points_of("force_length")
    assert len(fl_points.x) == 33
    # The normalized points lie on the fitted normalized curve to within the noise (2 N of 400 N).
    k1, k2, k3 = fl.k1, fl.k2, fl.k3
    worst = max(abs(k1 * x * x + k2 * x + k3 - f) for x, f in zip(fl_points.x, fl_points.f))
    assert worst < 6 * 2.0 / 400.0
    assert a.inputs[0].role == "bench" and a.inputs[0].units == {"length": "mm", "force": "N", "velocity": "mm/s"}


def test_lo_option_is_passed_to_the_fit(tmp_path):
    path = write_tidy_table(tmp_path / "bench.csv", lo_mm=150.0)
    a = assess([path], PipelineOptions(fit=FitOptions(lo_m=0.140)))
    assert a.fit.force_length.lo_m == 0.140 and a.fit.force_length.lo_source == "given"


def test_parts_from_two_files_are_combined(tmp_path):
    fl = tmp_path / "fl.csv"
    fl.write_text("l,f\n0.7,0.6\n0.85,0.9\n1.0,1.0\n1.1,0.97\n1.2,0.85\n", encoding="utf-8")
    fv = write_candidate(tmp_path / "fv.toml", MUSCLE)
    fv.write_text("[force_velocity]\na_rel = 0.25\nb_rel = 0.25\n", encoding="utf-8")
    a = assess([fl, fv])
    assert isinstance(a.candidate.force_length, SampledCurve)
    assert a.candidate.force_velocity.a_rel == 0.25
    assert [i.role for i in a.inputs] == ["candidate", "candidate"]


def test_rows_option_derives_the_envelope(tmp_path):
    a = assess([write_candidate(tmp_path / "m.toml", MUSCLE)], PipelineOptions(envelope=EnvelopeOptions(rows=("t1-rat1", "t1-cat3"))))
    assert a.envelope.name == "derived"
    assert {r.id for r in a.envelope.rows} == {"t1-rat1", "t1-cat3"}


def test_bad_inputs_raise_package_errors(tmp_path):
    with pytest.raises(UsageError):
        assess([])
    with pytest.raises(InputFileError):
        assess([tmp_path / "missing.toml"])
    broken = tmp_path / "broken.toml"
    broken.write_text("k1 = = 3\n", encoding="utf-8")
    with pytest.raises(InputFileError, match="broken.toml"):
        assess([broken])
    assert math.isfinite(assess([write_candidate(tmp_path / "ok.toml", MUSCLE)]).score.score)


def test_each_bench_file_is_hashed_once_and_its_digest_recorded(tmp_path, monkeypatch):
    """The pipeline's provenance and the importer's metadata share one read of each file."""
    from actuator_design.resources import data_file

    paths = [str(data_file("bench", "mckibben_bare_isometric.csv")),
             str(data_file("bench", "mckibben_bare_quick_release.tdms"))]
    hashed = []
    real = hashlib.file_digest

    def counting(handle, name):
        hashed.append(handle.name)
        return real(handle, name)

    from actuator_design import digest

    digest._sha256_of_version.cache_clear()
    monkeypatch.setattr(hashlib, "file_digest", counting)
    a = assess(paths, PipelineOptions(fit=FitOptions(lo_m=0.3)))
    assert sorted(hashed) == sorted(paths)
    for path, record in zip(paths, a.inputs):
        with open(path, "rb") as handle:
            assert record.sha256 == hashlib.sha256(handle.read()).hexdigest()


def test_a_changed_file_is_hashed_again(tmp_path):
    from actuator_design.digest import file_sha256

    path = tmp_path / "a.csv"
    path.write_text("length [mm],force [N]\n1,2\n")
    first = file_sha256(path)
    path.write_text("length [mm],force [N]\n1,2\n3,4\n")
    assert file_sha256(path) == hashlib.sha256(path.read_bytes()).hexdigest() != first
