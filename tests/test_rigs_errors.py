"""Bad rig files: exit code 3, one line naming the file, the line or column and the fix, no traceback,
and the input byte-for-byte unchanged."""

from __future__ import annotations

import hashlib
import subprocess
import sys

import pytest

from actuator_design.cli.main import main

import rig_fixtures as F

GOOD = "time [s],length [mm],force [N]\n0.0,150.0,1000.0\n0.001,150.5,1001.0\n0.002,151.0,1002.0\n"


def _ddf_truncated(tmp_path):
    path = F.write_aurora(tmp_path / "cut.ddf", end_row=False)
    data = path.read_bytes()
    path.write_bytes(data[: data.rindex(b"\t", 0, len(data) - 2)])  # cut inside the last row
    return path


def _ddf_truncated_header(tmp_path):
    path = F.write_aurora(tmp_path / "cut.ddf")
    data = path.read_bytes()
    path.write_bytes(data[: data.index(b"Protocol Array")])
    return path


# (name, writer, expected substrings of the message besides the file name)
CASES = {
    "empty": (lambda p: p.write_bytes(b""), ["empty"]),
    "binary": (lambda p: p.write_bytes(bytes(range(256)) * 8), ["binary"]),
    "truncated_csv": (lambda p: p.write_text(GOOD + "0.003,151"), ["line 5", "column 'force'", "truncated"]),
    "no_header": (lambda p: p.write_text("0.0,150.0,1000.0\n0.001,150.5,1001.0\n"),
                  ["line 1", "no header row", "add a header"]),
    "header_no_data": (lambda p: p.write_text("time [s],length [mm],force [N]\n"),
                       ["line 1", "no data rows"]),
    "duplicate_columns": (lambda p: p.write_text("time [s],force [N],force [mN]\n0,1,2\n0.1,1,2\n"),
                          ["line 1", "duplicate column name 'force'", "rename"]),
    "unknown_unit": (lambda p: p.write_text("time [s],length [furlong2],force [N]\n0,1,2\n0.1,1,2\n"),
                     ["column 'length'", "unknown unit 'furlong2'"]),
    "non_numeric": (lambda p: p.write_text(GOOD + "0.003,abc,1003.0\n"),
                    ["line 5", "column 'length'", "non-numeric value 'abc'"]),
    "non_increasing_time": (lambda p: p.write_text(GOOD + "0.002,151.5,1003.0\n"),
                            ["line 5", "time does not increase", "sort the rows"]),
    "nan": (lambda p: p.write_text(GOOD.replace("150.5", "NaN")), ["line 3", "column 'length'", "missing"]),
    "extra_cells": (lambda p: p.write_text(GOOD + "0.003,1,2,3\n"), ["line 5", "header has 3"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_exit_3_one_line(tmp_path, capsys, case):
    writer, expected = CASES[case]
    path = tmp_path / f"{case}.csv"
    writer(path)
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    out = tmp_path / "out.parquet"
    rc = main(["import", str(path), "-o", str(out)])
    captured = capsys.readouterr()
    assert rc == 3
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"error: {path}")
    for text in expected:
        assert text in lines[0]
    assert "Traceback" not in captured.err
    assert not out.exists()
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before


@pytest.mark.parametrize("make, expected", [
    (_ddf_truncated, ["line 83", "column 'Stim' (mapped to stim)", "truncated"]),
    (_ddf_truncated_header, ["Test Data in Volts", "truncated"]),
])
def test_truncated_ddf(tmp_path, capsys, make, expected):
    path = make(tmp_path)
    before = path.read_bytes()
    assert main(["inspect", str(path)]) == 3
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}") and len(err.splitlines()) == 1
    for text in expected:
        assert text in err
    assert path.read_bytes() == before


def test_real_process_prints_no_traceback(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text(GOOD + "0.003,abc,1003.0\n")
    proc = subprocess.run([sys.executable, "-m", "actuator_design", "import", str(path), "-o",
                           str(tmp_path / "o.csv")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 3
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "line 5" in proc.stderr and "bad.csv" in proc.stderr


def test_extra_cell_in_first_row_is_not_silently_dropped(tmp_path, capsys):
    # pandas would drop the 4th cell with only a warning; the reader refuses instead.
    path = tmp_path / "wide.csv"
    path.write_text("time [s],length [mm],force [N]\n0,1,2,3\n0.1,1,2\n")
    assert main(["inspect", str(path)]) == 3
    err = capsys.readouterr().err
    assert "line 2" in err and "more cells than the header" in err


def test_trailing_delimiters_are_accepted(tmp_path):
    from actuator_design.work.rigs import read_bench

    path = tmp_path / "trailing.csv"
    path.write_text("time [s],length [mm],force [N]\n0,1,2,\n0.1,1,2,\n")
    assert list(read_bench(path)["force"]) == [2.0, 2.0]
