"""The ``fit`` command: tidy CSV/parquet in, JSON out, exit codes 0/2/3/4/5 with one-line messages."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from actuator_design.cli.main import main
from actuator_design.domain.fit_result import load_fit_json
from fit_data import force_length_samples, force_velocity_samples, parabola_from_vertex


def _write(tmp_path, name="bench.csv", *, k1=-8.0, activation=True):
    L, F = force_length_samples(parabola_from_vertex(k1, 1.0), 0.027, 10.0, seed=1)
    V, FV = force_velocity_samples(10.0, 0.25, 0.1, seed=2, eccentric=10)
    table = pd.concat([pd.DataFrame({"length [mm]": L * 1e3, "force [N]": F, "velocity [mm/s]": 0.0}),
                       pd.DataFrame({"length [mm]": 27.0, "force [N]": FV, "velocity [mm/s]": V * 1e3})],
                      ignore_index=True)
    if activation:
        table["activation [kPa]"] = 300.0
    path = tmp_path / name
    table.to_parquet(path) if name.endswith(".parquet") else table.to_csv(path, index=False)
    return path


def _error_line(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize("name", ["bench.csv", "bench.parquet"])
def test_fit_json_has_the_documented_keys_and_units(tmp_path, capsys, name):
    path = _write(tmp_path, name)
    assert main(["fit", str(path), "--json", "--bounds", "klute2002"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["schema_version"] == 1
    fl, fv = doc["force_length"], doc["force_velocity"]
    assert fl["lo_mm"] == pytest.approx(27.0, rel=1e-3) and fl["f0_n"] == pytest.approx(10.0, rel=1e-2)
    assert fv["v0_mm_s"] == pytest.approx(100.0, rel=0.03) and fv["b_rel_equals_a_rel"] is True
    assert doc["activation"]["unit"] == "Pa" and doc["activation"]["maximal"] == 300e3


def test_output_file_is_loadable_and_refuses_to_overwrite(tmp_path, capsys):
    path = _write(tmp_path)
    out = tmp_path / "fit.json"
    assert main(["fit", str(path), "-o", str(out), "--lo", "27", "--f0", "10", "--v-lo", "120"]) == 0
    report = load_fit_json(out)
    assert report.force_length.lo_m == pytest.approx(0.027) and report.force_length.lo_source == "given"
    assert report.force_velocity.v_lo_m_s == pytest.approx(0.12)
    assert "Force-length" in capsys.readouterr().out
    assert main(["fit", str(path), "-o", str(out)]) == 5
    assert "--force" in _error_line(capsys)
    assert main(["fit", str(path), "-o", str(out), "--force"]) == 0


def test_nan_in_the_table_exits_3_with_one_line(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("length [mm],force [N]\n20,0.1\n25,\n30,0.2\n28,0.25\n")
    assert main(["fit", str(path)]) == 3
    assert "bad.csv" in _error_line(capsys)


def test_all_lengths_equal_exits_3(tmp_path, capsys):
    path = tmp_path / "flat.csv"
    path.write_text("length [mm],force [N]\n" + "".join(f"27,{0.2 + 0.01 * i}\n" for i in range(6)))
    assert main(["fit", str(path)]) == 3
    assert "lengths are equal" in _error_line(capsys)


def test_infeasible_bounds_exit_4_naming_the_bounds(tmp_path, capsys):
    L = np.linspace(20, 34, 30)
    F = 3000.0 * (L / 1e3 - 0.02) ** 2
    path = tmp_path / "convex.csv"
    pd.DataFrame({"length [mm]": L, "force [N]": F}).to_csv(path, index=False)
    assert main(["fit", str(path)]) == 4
    assert "not concave" in _error_line(capsys)


def test_bad_law_is_a_usage_error(tmp_path, capsys):
    path = _write(tmp_path)
    assert main(["fit", str(path), "--law", "isotonic"]) == 2
    assert "--law" in _error_line(capsys)
