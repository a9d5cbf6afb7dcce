"""A recording that changes while it is read (a rig still writing it) is refused, not taken whole."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.cli.main import main
from actuator_design.errors import InputFileError
from actuator_design.work.rigs.stream import open_bench
from study_fixtures import LENGTHS, isometric_trial, write_recording


@pytest.fixture
def recording(tmp_path):
    return write_recording(tmp_path / "growing.csv", [isometric_trial(np.random.default_rng(3), "pam-a", 400, l)
                                                      for l in LENGTHS])


def _append_rows(path, rows=50):
    lines = path.read_text(encoding="utf-8").splitlines()
    with open(path, "a", encoding="utf-8") as handle:
        handle.write("\n".join(lines[-rows:]) + "\n")


def test_a_file_that_grows_after_it_was_opened_is_refused(recording):
    stream = open_bench(recording)
    _append_rows(recording)                         # the rig writes on while the table is read
    with pytest.raises(InputFileError, match=r"changed while it was read \(it had \d+ bytes and now has \d+\)"):
        stream.table()


def test_an_unchanged_file_reads_whole(recording):
    rows = len(recording.read_text(encoding="utf-8").splitlines()) - 1          # the header row
    assert len(open_bench(recording).table()) == rows


def test_the_cli_says_so_in_one_line(recording, monkeypatch, capsys):
    from actuator_design.work.rigs import bench

    original = bench._check_unchanged
    monkeypatch.setattr(bench, "_check_unchanged", lambda source: (_append_rows(recording), original(source)))
    assert main(["extract", str(recording)]) == 3
    err = capsys.readouterr().err
    assert "changed while it was read" in err and "still be being written" in err and err.count("\n") == 1
