"""Reading candidates: parameter files, fit results, samples (normalized and dimensional)."""

import json

import numpy as np
import pytest

from actuator_design.domain.candidate import ForceLengthParameters, ForceVelocityParameters, SampledCurve
from actuator_design.errors import ValidationError
from actuator_design.work.candidate_files import load_candidate, load_candidate_spec, load_samples


def _write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def test_toml_with_part_tables(tmp_path):
    p = _write(tmp_path / "pam.toml", 'name = "PAM-3"\n[force_length]\nk1 = -6.0\nk2 = 12.5\nk3 = -5.5\n'
                                      '[force_velocity]\na_rel = 0.25\nb_rel = 0.3\neccentric_asymptote = 1.5\n')
    c = load_candidate(p)
    assert c.name == "PAM-3"
    assert c.force_length == ForceLengthParameters(-6.0, 12.5, -5.5)
    assert c.force_velocity == ForceVelocityParameters(0.25, 0.3, 1.5)
    assert c.to_dict()["force_velocity"]["eccentric_asymptote"] == 1.5


def test_flat_json_parameters(tmp_path):
    p = _write(tmp_path / "flat.json", json.dumps({"k1": -6, "k2": 12, "k3": -5}))
    c = load_candidate(p)
    assert c.name == "flat" and c.force_velocity is None and c.force_length.k2 == 12.0


def test_fit_result_json(tmp_path):
    doc = {"schema_version": 1, "kind": "fit", "source": "rig.csv",
           "force_length": {"law": "force_length", "k1": -6.1, "k2": 12.3, "k3": -5.2, "lo_mm": 120.0,
                            "f0_n": 410.0, "rms": 0.02, "r2": 0.99, "n": 40, "status": "optimal",
                            "active_bounds": []},
           "force_velocity": {"law": "force_velocity", "a_rel": 0.3, "b_rel": 0.3, "v0_mm_s": 350.0,
                              "rms": 0.03, "r2": 0.97, "n": 30, "status": "optimal", "active_bounds": [],
                              "eccentric": {"asymptote": 1.45, "slope_ratio": 2.0, "n": 8}},
           "activation": None, "notes": []}
    c = load_candidate(_write(tmp_path / "fit.json", json.dumps(doc)))
    assert c.force_length == ForceLengthParameters(-6.1, 12.3, -5.2)
    assert c.force_velocity == ForceVelocityParameters(0.3, 0.3, 1.45)
    assert c.scales == {"lo_mm": 120.0, "f0_n": 410.0, "v0_mm_s": 350.0}


def test_fit_result_without_force_velocity(tmp_path):
    doc = {"schema_version": 1, "kind": "fit", "force_length": {"k1": -6.1, "k2": 12.3, "k3": -5.2},
           "force_velocity": None}
    c = load_candidate(_write(tmp_path / "fit.json", json.dumps(doc)))
    assert c.force_velocity is None


def test_normalized_csv(tmp_path):
    p = _write(tmp_path / "fv.csv", "v,f\n0,1\n0.5,0.3\n1,0\n")
    c = load_candidate(p)
    assert isinstance(c.force_velocity, SampledCurve) and c.force_length is None
    np.testing.assert_array_equal(c.force_velocity.x, [0, 0.5, 1])


def test_dimensional_csv_with_comment_scales(tmp_path):
    p = _write(tmp_path / "fl.csv", "# lo_mm = 200\n# f0_n = 50\nL [mm];F (N)\n140;20\n200;50\n240;40\n")
    curve = load_samples(p)
    np.testing.assert_allclose(curve.x, [0.7, 1.0, 1.2])
    np.testing.assert_allclose(curve.f, [0.4, 1.0, 0.8])
    assert curve.scales == {"lo_mm": 200.0, "f0_n": 50.0}


def test_dimensional_csv_in_other_units_with_command_line_scales(tmp_path):
    p = _write(tmp_path / "fv.csv", "V_m_s,F_kN\n0,2\n0.1,1\n")
    curve = load_samples(p, {"v0_mm_s": 200.0, "f0_n": 2000.0})
    np.testing.assert_allclose(curve.x, [0, 0.5])
    np.testing.assert_allclose(curve.f, [1.0, 0.5])


def test_manifest_pointing_at_samples_and_combination(tmp_path):
    _write(tmp_path / "fl.csv", "l,f\n0.7,0.5\n1.0,1.0\n1.2,0.8\n")
    _write(tmp_path / "fv.csv", "v,f\n0,1\n1,0\n")
    m = _write(tmp_path / "m.toml", '[force_length]\nsamples = "fl.csv"\n[force_velocity]\na_rel = 0.2\nb_rel = 0.2\n')
    c = load_candidate(m)
    assert isinstance(c.force_length, SampledCurve) and isinstance(c.force_velocity, ForceVelocityParameters)
    joined = load_candidate_spec(f"{tmp_path / 'fl.csv'}+{tmp_path / 'fv.csv'}")
    assert joined.force_length is not None and joined.force_velocity is not None
    with pytest.raises(ValidationError, match="both"):
        load_candidate_spec(f"{tmp_path / 'fl.csv'}+{m}")


@pytest.mark.parametrize("name, text, problem", [
    ("cols.csv", "x,y\n1,2\n3,4\n", "unknown column 'x'"),
    ("order.csv", "l,f\n0.8,1\n0.7,0.9\n", "decreasing l"),
    ("dup.csv", "l,f\n0.8,1\n0.8,0.9\n1.0,1\n", "duplicate l"),
    ("nan.csv", "v,f\n0,1\n0.5,nan\n", "not finite"),
    ("empty.csv", "v,f\n0,1\n0.5,\n", "is not a number"),
    ("one.csv", "l,f\n1.0,1.0\n", "only 1 sample"),
    ("nounit.csv", "L,F\n1,2\n2,3\n", "has no unit"),
    ("noscale.csv", "L [mm],F [N]\n1,2\n2,3\n", "need f0_n, lo_mm"),
    ("badunit.csv", "L [parsec per fortnight],f\n1,2\n2,3\n", "unit"),
    ("wrongdim.csv", "# lo_mm = 10\nL [N],f\n1,2\n2,3\n", "cannot be converted"),
    ("missing.toml", "[force_length]\nk1 = -6.0\nk2 = 12.0\n", "missing k3"),
    ("flatmissing.toml", "k1 = -6.0\nk2 = 12.0\n", "missing k3"),
    ("typo.toml", "[force_velocity]\na_rel = 0.2\nb = 0.2\n", "unknown key 'b'"),
    ("str.toml", "[force_velocity]\na_rel = 'x'\nb_rel = 0.2\n", "not a number"),
    ("nothing.toml", "name = 'x'\n", "no force-length"),
    ("broken.toml", "[force_length\n", "not valid TOML"),
    ("broken.json", "{", "not valid JSON"),
    ("candidate.xlsx", "", "unknown candidate file type"),
])
def test_bad_files_raise_one_line_errors_naming_the_file(tmp_path, name, text, problem):
    p = _write(tmp_path / name, text)
    with pytest.raises(ValidationError) as info:
        load_candidate(p)
    line = info.value.one_line()
    assert "\n" not in line and str(p) in line and problem in line


def test_missing_file(tmp_path):
    with pytest.raises(ValidationError, match="not found"):
        load_candidate(tmp_path / "nope.toml")


def test_reads_the_document_written_by_fit_result(tmp_path):
    fr = pytest.importorskip("actuator_design.domain.fit_result")
    quality = fr.FitQuality(n=20, dof=17, rms_n=1.0, rms=0.01, r2=0.99)
    fl = fr.ForceLengthFit(-6.0, 12.2, -5.1, 0.1, 300.0, "given", "given", 1.01, 1.1, 0.07, 0.12,
                           quality, "optimal", "CLARABEL")
    hill = fr.HillSolution(60.0, 0.05, 300.0, 0.2, 0.22, 0.25, 1.0, "force", "optimal", "CLARABEL")
    fv = fr.ForceVelocityFit(hill, hill, "given", 0.23, False, 0.0, 0.2, quality,
                             fr.EccentricFit(1.4, 2.0, 6, 1.0, (1.3, 1.5)))
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fr.FitReport(fl, fv, source="rig.csv").to_dict()))
    c = load_candidate(path)
    # the fit's measured ranges become the parts' valid ranges: lengths 70-120 mm over Lo = 100 mm,
    # velocities 0-200 mm/s over the given VLo = 230 mm/s
    assert c.force_length == ForceLengthParameters(-6.0, 12.2, -5.1, valid_range=c.force_length.valid_range)
    assert c.force_length.valid_range == pytest.approx((0.7, 1.2), rel=1e-12)
    assert c.force_velocity == ForceVelocityParameters(0.2, 0.22, 1.4, valid_range=c.force_velocity.valid_range)
    assert c.force_velocity.valid_range == pytest.approx((0.0, 0.2 / 0.23), rel=1e-12)
    assert c.scales["lo_mm"] == pytest.approx(100.0)
