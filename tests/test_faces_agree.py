"""Every face gives the same answer: ``report --json`` and ``fit -o`` + ``check --json`` agree.

For the same inputs and options the two paths must give equal verdicts, scores and criteria (status
and margin of every criterion), on the bundled campaign and on other recorded-data cases: several
files, several activation levels, rig recordings, and options that change the fit or the comparison.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.resources import data_file
from report_inputs import write_tidy_table

BENCH = data_file("bench")


def _levels_table(path):
    """A tidy table at three pressures: FLo scales with the level, Hill's law at every level."""
    rng = np.random.default_rng(11)
    rows = []
    for level, f_lo in ((200.0, 150.0), (400.0, 290.0), (600.0, 400.0)):
        for l in np.linspace(0.75, 1.2, 10):
            f = f_lo * (-6.25 * l * l + 12.5 * l - 5.25)
            rows += [(l * 150.0, f + rng.normal(0, 1.5), 0.0, level) for _ in range(2)]
        for v in np.linspace(0.05, 0.9, 9):
            f = f_lo * (0.3 * 1.3 / (v + 0.3) - 0.3)
            rows.append((150.0, f + rng.normal(0, 1.5), v * 300.0, level))
    path.write_text("length [mm],force [N],velocity [mm/s],activation [kPa]\n"
                    + "".join("%.5f,%.5f,%.5f,%.1f\n" % r for r in rows), encoding="utf-8")
    return path


def _split_tables(tmp_path):
    """Isometric rows in one file (no velocity column) and releases in another."""
    full = write_tidy_table(tmp_path / "full.csv").read_text().splitlines()
    holds = [line for line in full[1:] if line.endswith(",0.00000")]
    releases = [line for line in full[1:] if not line.endswith(",0.00000")]
    (tmp_path / "holds.csv").write_text("length [mm],force [N]\n"
                                        + "".join(line.rsplit(",", 1)[0] + "\n" for line in holds))
    (tmp_path / "releases.csv").write_text(full[0] + "\n" + "\n".join(releases) + "\n")
    return [tmp_path / "holds.csv", tmp_path / "releases.csv"]


def _campaign(variant):
    return [BENCH / f"mckibben_{variant}_isometric.csv", BENCH / f"mckibben_{variant}_quick_release.tdms"]


CASES = {
    "campaign-bare": (lambda tmp: _campaign("bare"), ["--lo", "300"], []),
    "campaign-damped": (lambda tmp: _campaign("damped"), ["--lo", "300"], []),
    "campaign-common-target-v-lo": (lambda tmp: _campaign("damped"), ["--lo", "300", "--v-lo", "600"], []),
    "campaign-no-passive-subtraction": (lambda tmp: _campaign("bare"), ["--lo", "300", "--no-passive-subtraction"],
                                        []),
    "campaign-range": (lambda tmp: _campaign("bare"), ["--lo", "300", "--range", "0.85:1.2"], []),
    "levels-range-lo-iterated": (lambda tmp: [_levels_table(tmp / "levels.csv")], ["--range", "0.8:1.15"], []),
    "several-files": (_split_tables, [], []),
    "activation-levels": (lambda tmp: [_levels_table(tmp / "levels.csv")], [], []),
    "isometric-below": (lambda tmp: [write_tidy_table(tmp / "t.csv")], ["--isometric-below", "1"], []),
    "tolerance-and-coverage": (lambda tmp: [write_tidy_table(tmp / "t.csv")], [],
                               ["--tolerance", "0.05", "--min-coverage", "0.5"]),
    "bounds-and-rows": (lambda tmp: _campaign("bare"), ["--lo", "300", "--bounds", "klute2002"],
                        ["--rows", "t1-rat1,t1-frog2,t2-rat1,t2-frog2"]),
}


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr().out
    return code, out


def _criteria(score: dict) -> dict:
    return {c["name"]: (c["passed"], c["margin"]) for c in score["criteria"]}


@pytest.mark.parametrize("case", sorted(CASES))
def test_report_and_fit_then_check_agree(case, tmp_path, capsys):
    make, fit_args, score_args = CASES[case]
    inputs = [str(p) for p in make(tmp_path)]
    code, out = _run(["report", *inputs, *fit_args, *score_args, "-o", str(tmp_path / "r"), "--format", "html",
                      "--json"], capsys)
    assert code == 0, out
    report = json.loads(out)["reports"][0]["assessment"]["score"]
    fit_json = tmp_path / "fit.json"
    code, out = _run(["fit", *inputs, *fit_args, "-o", str(fit_json), "--json"], capsys)
    assert code == 0, out
    code, out = _run(["check", str(fit_json), *score_args, "--json"], capsys)
    assert code in (0, 1), out
    check = json.loads(out)["candidates"][0]
    assert check["verdict"] == report["verdict"]
    assert check["score"] == pytest.approx(report["score"], abs=1e-9)
    mine, theirs = _criteria(report), _criteria(check)
    assert mine.keys() == theirs.keys()
    for name, (passed, margin) in mine.items():
        assert theirs[name][0] == passed, name
        if margin is None:
            assert theirs[name][1] is None, name
        else:
            assert math.isclose(theirs[name][1], margin, rel_tol=1e-9, abs_tol=1e-12), name


def test_the_cases_are_not_all_alike(tmp_path, capsys):
    """Guards the agreement test: its cases reach different verdicts and scores."""
    verdicts, scores = set(), set()
    for case in ("campaign-bare", "isometric-below", "bounds-and-rows"):
        make, fit_args, score_args = CASES[case]
        inputs = [str(p) for p in make(tmp_path)]
        _, out = _run(["report", *inputs, *fit_args, *score_args, "-o", str(tmp_path / case), "--format", "html",
                       "--json"], capsys)
        doc = json.loads(out)["reports"][0]
        verdicts.add(doc["verdict"])
        scores.add(round(doc["score"], 6))
    assert len(verdicts) >= 2 and len(scores) == 3


def test_a_fit_json_keeps_its_points_and_measured_samples(tmp_path, capsys):
    fit_json = tmp_path / "fit.json"
    assert _run(["fit", *map(str, _campaign("bare")), "--lo", "300", "-o", str(fit_json)], capsys)[0] == 0
    from actuator_design.domain.fit_result import load_fit_json

    fit = load_fit_json(fit_json)
    doc = json.loads(fit_json.read_text())
    assert len(fit.points) == len(doc["points"]) > 10
    assert fit.force_velocity_samples is not None
    assert [p.to_dict() for p in fit.points] == doc["points"]
    assert fit.to_dict() == doc


@pytest.mark.parametrize("args, force, passive", [([], "active", "subtracted at"),
                                                   (["--no-passive-subtraction"], "total", "not done")])
def test_a_fit_json_states_its_normalization(tmp_path, capsys, args, force, passive):
    fit_json = tmp_path / "fit.json"
    assert _run(["fit", *map(str, _campaign("bare")), "--lo", "300", *args, "-o", str(fit_json)], capsys)[0] == 0
    n = json.loads(fit_json.read_text())["normalization"]
    assert n["force"] == force and n["passive_subtraction"].startswith(passive)
    assert n["v_lo_source"] == "fitted Hill V0" and "FL at each point's length" in n["rule"]
