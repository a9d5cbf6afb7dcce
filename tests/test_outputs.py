"""Output safety: refuse to overwrite inputs, refuse existing files without force, write atomically."""

from __future__ import annotations

import os

import pytest

from actuator_design.errors import OutputError
from actuator_design.outputs import atomic_path, check_output_path, write_text_atomic


def test_refuses_to_write_over_an_input_even_with_force(tmp_path):
    src = tmp_path / "rig.csv"
    src.write_text("x")
    with pytest.raises(OutputError, match="over an input"):
        check_output_path(src, inputs=[src], force=True)
    link = tmp_path / "alias.csv"
    os.symlink(src, link)
    with pytest.raises(OutputError, match="over an input"):
        check_output_path(link, inputs=[src], force=True)


def test_existing_output_needs_force(tmp_path):
    out = tmp_path / "fit.json"
    out.write_text("old")
    with pytest.raises(OutputError, match="--force"):
        check_output_path(out)
    assert check_output_path(out, force=True) == out


@pytest.mark.parametrize("make_parent", ["missing", "read-only"])
def test_unwritable_directories_are_refused(tmp_path, make_parent):
    parent = tmp_path / "reports"
    if make_parent == "read-only":
        parent.mkdir()
        parent.chmod(0o500)
    try:
        if make_parent == "read-only" and os.access(parent, os.W_OK):
            pytest.skip("running as a user that ignores directory permissions")
        with pytest.raises(OutputError, match="does not exist|not writable"):
            check_output_path(parent / "out.html")
    finally:
        if parent.exists():
            parent.chmod(0o700)


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    out = tmp_path / "report.html"
    out.write_text("old report")
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("half a rep")
            raise RuntimeError("renderer crashed")
    assert out.read_text() == "old report"
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]
    write_text_atomic(out, "new report")
    assert out.read_text() == "new report"
