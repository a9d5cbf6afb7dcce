"""The package built as a wheel, installed in a fresh virtual environment, runs and finds its data."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory):
    """A venv (seeing the system site-packages for the heavy dependencies) with the built wheel."""
    if shutil.which("git") is None:
        pytest.skip("git is needed to copy the tracked tree")
    work = tmp_path_factory.mktemp("wheel")
    src = work / "src"
    shutil.copytree(REPO, src, ignore=shutil.ignore_patterns(".git", "reports", "*.egg-info", "build",
                                                             "dist", ".pytest_cache", ".hypothesis",
                                                             "__pycache__", "results"))
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(work / "dist"),
                    str(src)], check=True, capture_output=True)
    wheel = next((work / "dist").glob("actuator_design-*.whl"))
    venv = work / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                   check=True, capture_output=True)
    return python, wheel


def test_wheel_ships_the_data_files(wheel_venv):
    import zipfile

    _, wheel = wheel_venv
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in ("klute2002_table1.csv", "klute2002_table2.csv", "klute2002_footnotes.toml",
                 "klute2002_envelope.toml", "references.bib"):
        assert f"actuator_design/data/literature/{name}" in names


def test_installed_wheel_runs_envelope_show(wheel_venv, tmp_path):
    python, _ = wheel_venv
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = ("import actuator_design, importlib.resources as r; "
            "print(actuator_design.__file__); "
            "print(r.files('actuator_design.data').joinpath('literature/references.bib').is_file())")
    out = subprocess.run([str(python), "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env,
                         check=True).stdout.split()
    assert str(REPO) not in out[0] and out[1] == "True"
    proc = subprocess.run([str(python), "-m", "actuator_design", "envelope", "show"], capture_output=True,
                          text=True, cwd=tmp_path, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "klute2002" in proc.stdout and "Erratum" in proc.stdout
