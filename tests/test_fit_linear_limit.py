"""Degenerate Hill fits: on the bundled damped campaign (concave data) the best Hill member is its linear
limit; the outputs say so in words, never print a_rel or b_rel above 1e3, give no interval, evaluate
the RMS stably, and the a_rel/b_rel criteria fail with that message. A concave algebraic hyperbola is a
finding."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.models import hill_force, hill_force_normalized
from actuator_design.resources import data_file
from actuator_design.work.fitting import fit_force_velocity

NUMBER_LIMIT = 1e3


@pytest.fixture(scope="module")
def damped_files():
    return [str(data_file("bench", "mckibben_damped_isometric.csv")),
            str(data_file("bench", "mckibben_damped_quick_release.tdms"))]


@pytest.fixture(scope="module")
def fit_doc(damped_files, tmp_path_factory):
    out = tmp_path_factory.mktemp("fit") / "damped.json"
    assert main(["fit", *damped_files, "--lo", "300", "-o", str(out)]) == 0
    return json.loads(out.read_text(encoding="utf-8")), out


def _big_hill_numbers(doc, path="") -> list[str]:
    """Every a_rel or b_rel in a JSON document whose magnitude exceeds NUMBER_LIMIT."""
    found = []
    if isinstance(doc, dict):
        for key, value in doc.items():
            if key in ("a_rel", "b_rel") and isinstance(value, (int, float)) and abs(value) > NUMBER_LIMIT:
                found.append(f"{path}.{key} = {value}")
            found += _big_hill_numbers(value, f"{path}.{key}")
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            found += _big_hill_numbers(value, f"{path}[{i}]")
    return found


def test_stable_hill_forms_equal_the_textbook_form():
    """(F0 b - a V)/(V + b) is (F0 + a) b/(V + b) - a, without its cancellation near the linear limit."""
    v = np.linspace(0.0, 0.4, 9)
    assert hill_force(v, 300.0, 80.0, 0.1) == pytest.approx((300.0 + 80.0) * 0.1 / (v + 0.1) - 80.0, rel=1e-13)
    assert hill_force_normalized(v, 0.25, 0.25) == pytest.approx(0.25 * 1.25 / (v + 0.25) - 0.25, rel=1e-13)
    # At a = b = 1e13 the line f = 1 - v: the textbook form has lost every digit, the stable one none.
    assert hill_force_normalized(v, 1e13, 1e13) == pytest.approx(1.0 - v, abs=1e-12)


def test_damped_fit_is_reported_as_the_linear_limit(fit_doc):
    doc, _ = fit_doc
    fv = doc["force_velocity"]
    assert fv["linear_limit"] is True and fv["refined"]["linear_limit"] is True
    assert fv["a_rel"] is None and fv["b_rel"] is None and fv["refined"]["a_rel"] is None
    assert fv["ci95"] == {} and fv["covariance"] is None
    text = fv["findings"][0]
    assert text.startswith("Hill's law does not apply: the data are concave; the best Hill member is its linear "
                           "limit, F0 = ")
    assert re.search(r"F0 = 3\d\d(\.\d)? N, V0 = \d{3}(\.\d)? mm/s", text)
    assert any(f.startswith("the algebraic step found a concave hyperbola (a_rel = -2.") for f in fv["findings"])
    assert _big_hill_numbers(doc) == []


def test_linear_limit_rms_is_that_of_the_best_line(fit_doc, damped_files):
    """Evaluated stably, the limit's RMS is the least-squares straight line's (np.polyfit) through the
    same samples, to 0.1 %, and its F0 and V0 are the line's intercept and zero crossing (0.5 %). The
    samples are the forces the fit sees: each normalized by FL at its length (eq 1 of the force-length
    fit, evaluated here in closed form) and expressed at Lo."""
    from actuator_design.work.bench_fit import fit_bench
    from actuator_design.work.options import FitOptions, PipelineOptions
    from pathlib import Path

    bench = fit_bench([Path(p) for p in damped_files], PipelineOptions(fit=FitOptions(lo_m=0.3)))
    import pandas as pd

    table = pd.DataFrame(bench.table)
    top = table[table["activation"] > 0.9 * table["activation"].max()]
    fv = bench.fit.force_velocity
    used = top[(top["velocity"] > 0) | (np.abs(top["length"] / 0.3 - 1) <= 0.02)]
    fl = bench.fit.force_length
    l = used["length"] / fl.lo_m
    force = used["force"] / (fl.k1 * l * l + fl.k2 * l + fl.k3)
    slope, intercept = np.polyfit(used["velocity"], force, 1)
    residual = force - (intercept + slope * used["velocity"])
    assert fv.quality.n == len(used)
    assert fv.refined.rms_n == pytest.approx(float(np.sqrt(np.mean(residual ** 2))), rel=1e-3)
    assert fv.refined.f0_n == pytest.approx(intercept, rel=5e-3)
    assert fv.refined.v0_m_s == pytest.approx(-intercept / slope, rel=5e-3)


def test_linear_limit_criteria_fail_with_the_finding(fit_doc, capsys):
    _, path = fit_doc
    assert main(["check", str(path), "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    criteria = {c["name"]: c for c in doc["candidates"][0]["criteria"]}
    for name in ("force_velocity.parameter.a_rel", "force_velocity.parameter.b_rel"):
        c = criteria[name]
        assert c["passed"] is False and c["value"] is None and c["margin"] is None
        assert "Hill's law does not apply" in c["message"] and "linear limit" in c["message"]
    assert _big_hill_numbers(doc) == []
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "linear limit" in out and not re.search(r"e\+\d", out)


def test_terminal_and_report_name_the_linear_limit(damped_files, tmp_path, capsys):
    assert main(["fit", *damped_files, "--lo", "300"]) == 0
    out = capsys.readouterr().out
    assert "finding: Hill's law does not apply" in out and not re.search(r"e\+\d", out)
    assert main(["report", *damped_files, "--lo", "300", "-o", str(tmp_path / "damped"), "--format", "html"]) in (0, 1)
    import html

    page = (tmp_path / "damped.html").read_text(encoding="utf-8")
    text = html.unescape(re.sub(r"<[^>]+>", " ", re.sub(r"<(svg|style).*?</\1>", "", page, flags=re.S)))
    assert "linear limit (Hill's law does not apply)" in text and "Hill's law does not apply: the data are concave" in text
    assert "How each trial's protocol was decided" in text and "file metadata: Test type = 'Isometric holds'" in text
    assert not re.search(r"\d\.\d+e\+\d", text)


def test_assessment_json_has_no_runaway_constants(damped_files):
    from actuator_design.work.options import FitOptions
    from actuator_design.work.pipeline import PipelineOptions, assess

    doc = assess(damped_files, PipelineOptions(fit=FitOptions(lo_m=0.3))).to_dict()
    assert _big_hill_numbers(json.loads(json.dumps(doc, default=str))) == []


def test_convex_data_keep_their_constants():
    """A true hyperbola (a_rel 0.25) is not touched: constants and intervals as before, no finding."""
    v = np.linspace(0.0, 0.8, 12)
    f = hill_force(v, 100.0, 25.0, 0.25) + np.random.default_rng(4).normal(0, 0.2, v.size)
    fit = fit_force_velocity(v, f)
    assert not fit.linear_limit and fit.findings == ()
    assert fit.refined.a_rel == pytest.approx(0.25, rel=0.1) and fit.quality.ci95
