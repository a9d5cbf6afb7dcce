"""The literature and envelope commands, user literature files, exit codes and lazy start-up."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest

from actuator_design.cli.main import main


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_literature_list_json_has_schema_version_and_rows(capsys):
    assert main(["literature", "list", "--table", "2", "--json"]) == 0
    doc = _json(capsys)
    assert doc["schema_version"] == 1
    assert [r["id"] for r in doc["rows"]][:2] == ["t2-rat1", "t2-frog2"]
    assert doc["rows"][4]["f_lo_n"] is None          # Woittiez: a printed dash, not 0


def test_envelope_show_json_carries_bounds_erratum_and_sources(capsys):
    assert main(["envelope", "show", "--json"]) == 0
    env = _json(capsys)["envelope"]
    assert env["bounds"]["k3"] == [-14.0, -3.5]
    assert "reversed" in env["erratum"]
    assert env["eccentric"] == {"asymptote": 1.3, "literature_range": [1.2, 1.8]}
    assert "klute2002" in env["sources"]


def test_envelope_show_human_output_names_the_erratum(capsys):
    assert main(["envelope", "show"]) == 0
    out = capsys.readouterr().out
    assert "Erratum" in out and "−4.5 ≤ k1 ≤ −13.5" in out


def test_envelope_derive_reports_differences_from_the_preset(capsys):
    assert main(["envelope", "derive", "--rows", "t1-rat1,t1-frog2,t1-cat3,t1-human4,t1-model5", "--json"]) == 0
    doc = _json(capsys)
    assert doc["envelope"]["bounds"]["k2"] == [8.95, 28.23]
    k2 = next(d for d in doc["differences"] if d["parameter"] == "k2")
    assert k2["differs"] and k2["delta"] == [-0.05, 0.03]


def test_unknown_row_is_bad_input(capsys):
    assert main(["envelope", "derive", "--rows", "t9-unicorn"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown literature row 't9-unicorn'" in err


USER_ROWS = "id,label,citation_key,k1,k2,k3,l_min,l_max\nmy-pam,PAM,lab2026,-5.0,10.2,-4.2,0.75,1.1\n"


def test_user_literature_rows_join_the_database(tmp_path, capsys):
    path = tmp_path / "mine.csv"
    path.write_text(USER_ROWS)
    assert main(["literature", "list", "--literature", str(path), "--json"]) == 0
    rows = {r["id"]: r for r in _json(capsys)["rows"]}
    assert rows["my-pam"]["k2"] == 10.2 and rows["my-pam"]["length_range"] == [0.75, 1.1]
    assert main(["envelope", "derive", "--rows", "my-pam,t1-rat1", "--literature", str(path), "--json"]) == 0
    assert _json(capsys)["envelope"]["bounds"]["k1"] == [-5.0, -4.5]


@pytest.mark.parametrize("content, words", [
    ("id,label,citation_key,k1,k2\nx,X,c,-5,10\n", ["missing column 'k3'", "header"]),
    ("id,label,citation_key,k1,k2,k3\nx,X,c,-5,ten,-4\n", ["line 2", "row 'x'", "'k2'", "'ten'", "not a number"]),
    ("id,label,citation_key,k1,k2,k3\nx,X,c,-5,10,-4\nx,Y,c,-6,11,-4\n", ["line 3", "duplicate id 'x'"]),
    ("id,label,citation_key,k1,k2,k3\nt1-rat1,X,c,-5,10,-4\n", ["t1-rat1", "duplicates an existing"]),
    ("id,label,citation_key,k1,k2,k3,colour\nx,X,c,-5,10,-4,red\n", ["unknown column 'colour'"]),
    ("", ["file is empty"]),
    ("id,label,citation_key,k1,k2,k3\n", ["header but no rows"]),
])
def test_bad_user_literature_exits_3_with_one_line_and_no_traceback(tmp_path, run_cli, content, words):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    proc = run_cli("envelope", "derive", "--literature", path)
    assert proc.returncode == 3
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert str(path) in proc.stderr
    for word in words:
        assert word in proc.stderr
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before


def test_debug_shows_the_traceback(tmp_path, run_cli):
    path = tmp_path / "bad.csv"
    path.write_text("id,label\n")
    proc = run_cli("envelope", "derive", "--literature", path, "--debug")
    assert proc.returncode != 0 and "Traceback" in proc.stderr


def test_usage_error_exits_2(run_cli):
    proc = run_cli("literature", "list", "--table", "7")
    assert proc.returncode == 2


def test_help_imports_no_heavy_module():
    code = ("import sys; from actuator_design.cli.main import main; rc = main(['--help']); "
            "heavy = [m for m in ('numpy', 'pandas', 'scipy', 'cvxpy', 'matplotlib', 'pint', 'rich') "
            "if m in sys.modules]; print(rc, heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "0 []"


def test_force_length_fit_of_a_tidy_table_imports_no_scipy(tmp_path):
    rng = np.random.default_rng(11)
    l = rng.uniform(0.7, 1.2, 2000)
    force = 300.0 * ((-6.79 * l + 14.69) * l - 6.88) + 3.0 * rng.standard_normal(l.size)
    path = tmp_path / "isometric.csv"
    np.savetxt(path, np.column_stack([l * 200.0, force]), delimiter=",", fmt="%.6f",
               header="length [mm],force [N]", comments="")
    code = ("import sys; from actuator_design.cli.main import main; "
            f"rc = main(['fit', {str(path)!r}, '--law', 'force-length', '--lo', '200', '--bounds', 'klute2002', "
            "'--json']); print(rc, sorted({m.split('.')[0] for m in sys.modules if m.startswith('scipy')}))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().splitlines()[-1] == "0 []"
