"""The ``check`` command: tables, JSON, ranking and exit codes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.models import hill_force_normalized

PASSING = ('[force_length]\nk1 = -6.25\nk2 = 12.5\nk3 = -5.25\n'
           '[force_velocity]\na_rel = 0.224\nb_rel = 0.224\neccentric_asymptote = 1.3\n')
CORNER = "[force_length]\nk1 = -13.5\nk2 = 9.0\nk3 = -14.0\n"


@pytest.fixture
def files(tmp_path):
    (tmp_path / "good.toml").write_text(PASSING)
    (tmp_path / "corner.toml").write_text(CORNER)
    v = np.linspace(0, 1, 21)
    (tmp_path / "damper.csv").write_text("v,f\n" + "".join(f"{a},{1 - a}\n" for a in v))
    (tmp_path / "hill.csv").write_text("v,f\n" + "".join(f"{a},{b}\n" for a, b in
                                                         zip(v, hill_force_normalized(v, 0.25, 0.25))))
    return tmp_path


def _json(capsys, args):
    rc = main(args + ["--json"])
    return rc, json.loads(capsys.readouterr().out)


def test_passing_candidate_exits_0(files, capsys):
    rc = main(["check", str(files / "good.toml")])
    out = capsys.readouterr().out
    assert rc == 0
    assert out.rstrip().splitlines()[-1].startswith("verdict: PASS")


def test_corner_output_says_parameters_pass_and_band_fails(files, capsys):
    rc = main(["check", str(files / "corner.toml")])
    out = capsys.readouterr().out
    assert rc == 1
    assert "force_length.parameter pass" in out and "force_length.band fail" in out
    assert "verdict: FAIL" in out and "failed: force_length.band" in out


def test_json_schema_and_ranking(files, capsys):
    rc, doc = _json(capsys, ["check", str(files / "corner.toml"), str(files / "good.toml"),
                             str(files / "damper.csv")])
    assert rc == 1 and doc["schema_version"] == 1 and doc["envelope"] == "klute2002"
    names = [c["candidate"] for c in doc["candidates"]]
    scores = [c["score"] for c in doc["candidates"]]
    assert names[0] == "good" and scores == sorted(scores, reverse=True)
    assert [c["rank"] for c in doc["candidates"]] == [1, 2, 3]
    for cand in doc["candidates"]:
        assert cand["verdict"] in ("pass", "fail", "incomplete") and 0 <= cand["score"] <= 100
        for crit in cand["criteria"]:
            assert {"name", "passed", "value", "bound", "margin"} <= set(crit)
    damper = next(c for c in doc["candidates"] if c["candidate"] == "damper")
    band = next(c for c in damper["criteria"] if c["name"] == "force_velocity.band.excursion")
    assert band["passed"] is False and band["value"] > 0.2 and band["where"].startswith("V/VLo")


def test_hill_samples_pass_force_velocity(files, capsys):
    rc, doc = _json(capsys, ["check", str(files / "hill.csv")])
    (cand,) = doc["candidates"]
    assert cand["parts"]["force_velocity.band"] == "pass" and cand["parts"]["force_velocity.sanity"] == "pass"
    assert cand["verdict"] == "incomplete" and rc == 1   # no force-length part, no eccentric data


def test_rows_option_and_combined_candidate(files, capsys):
    fl_only = files / "fl.toml"
    fl_only.write_text("[force_length]\nk1 = -6.25\nk2 = 12.5\nk3 = -5.25\n")
    rc, doc = _json(capsys, ["check", str(fl_only), "--rows", "t1-rat1,t1-frog2,t1-cat3,t1-model5"])
    assert rc == 0 and doc["candidates"][0]["verdict"] == "pass"
    rc, doc = _json(capsys, ["check", f"{fl_only}+{files / 'hill.csv'}"])
    assert doc["candidates"][0]["parts"]["force_length.band"] == "pass"


def test_exact_precision_option(files, capsys):
    human = files / "human.toml"
    human.write_text("[force_length]\nk1 = -13.43\nk2 = 28.23\nk3 = -13.96\n")
    _, printed = _json(capsys, ["check", str(human)])
    _, exact = _json(capsys, ["check", str(human), "--precision", "exact"])
    k2 = lambda doc: next(c for c in doc["candidates"][0]["criteria"] if c["name"].endswith(".k2"))  # noqa: E731
    assert k2(printed)["passed"] is True and k2(exact)["passed"] is False


@pytest.mark.parametrize("name, text", [
    ("cols.csv", "x,f\n1,2\n2,3\n"), ("order.csv", "l,f\n1,1\n0.9,1\n"), ("nan.csv", "v,f\n0,1\n1,nan\n"),
    ("one.csv", "v,f\n0,1\n"), ("missing.toml", "[force_velocity]\na_rel = 0.2\n"),
])
def test_bad_candidate_exits_3_with_one_line(files, capsys, name, text):
    bad = files / name
    bad.write_text(text)
    rc = main(["check", str(files / "good.toml"), str(bad)])
    err = capsys.readouterr().err.strip()
    assert rc == 3 and len(err.splitlines()) == 1 and str(bad) in err


def test_envelope_and_rows_together_is_a_usage_error(files, capsys):
    assert main(["check", str(files / "good.toml"), "--envelope", "klute2002", "--rows", "t1-rat1"]) == 2


def test_unknown_envelope_is_a_usage_error(files, capsys):
    """An unknown --envelope is an invalid option value: exit 2, as the README's table says."""
    assert main(["check", str(files / "good.toml"), "--envelope", "nope"]) == 2
    assert capsys.readouterr().err.strip() == ("error: --envelope 'nope' is not an envelope; use one of: "
                                               "klute2002, all-rows")


def test_real_process_exit_code(files):
    proc = subprocess.run([sys.executable, "-m", "actuator_design", "check", str(files / "corner.toml"), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and json.loads(proc.stdout)["candidates"][0]["verdict"] == "fail"
