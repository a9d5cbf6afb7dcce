"""Nothing lost: outputs appear atomically, interrupted runs (SIGINT, SIGTERM) leave the old file or
the complete new one and no temporary files, concurrent runs end with one complete file, ``--force``
is needed to replace an output, and no command writes over its input.

Interrupted runs are real processes: ``import`` of a 400 000-row table is signalled once its temporary
output exists (so the signal lands mid-write); ``report`` is signalled part-way through its run.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "corpus"))
import make_corpus as C  # noqa: E402

from actuator_design.cli.main import main  # noqa: E402

OLD = b"old content: this file must survive an interrupted run\n"
EXPECTED_CODE = {signal.SIGINT: 130, signal.SIGTERM: 143}
SIGNALS = [pytest.param(signal.SIGINT, id="SIGINT"), pytest.param(signal.SIGTERM, id="SIGTERM")]


def _cli(*args) -> list[str]:
    return [sys.executable, "-m", "actuator_design", *map(str, args)]


def _env() -> dict:
    return {**{k: v for k, v in os.environ.items() if k != "ACTUATOR_DESIGN_DEBUG"},
            "SOURCE_DATE_EPOCH": "1700000000"}


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def big_table(tmp_path_factory) -> Path:
    """A 400 000-row rig table (~13 MB): long enough that an import is still writing when signalled."""
    path = tmp_path_factory.mktemp("big") / "big.csv"
    t = np.arange(400_000) / 1000.0
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("time [s],length [mm],force [N]\n")
        np.savetxt(handle, np.c_[t, 150 + 10 * np.sin(t), 300 + 50 * np.cos(t)], fmt="%.6f", delimiter=",")
    return path


@pytest.fixture(scope="module")
def import_reference(big_table, tmp_path_factory) -> bytes:
    """The complete output of importing :func:`big_table`."""
    out = tmp_path_factory.mktemp("reference") / "tidy.csv"
    assert main(["import", str(big_table), "-o", str(out)]) == 0
    return out.read_bytes()


def _wait_for(predicate, timeout: float = 120.0, step: float = 0.005) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return False


def _temporaries(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("signum", SIGNALS)
def test_interrupted_import_leaves_the_old_file_and_no_temporary(big_table, import_reference, tmp_path,
                                                                  signum):
    out = tmp_path / "tidy.csv"
    out.write_bytes(OLD)
    input_digest = _sha(big_table)
    process = subprocess.Popen(_cli("import", big_table, "-o", out, "--force"), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert _wait_for(lambda: _temporaries(tmp_path) or process.poll() is not None), "import never started"
        assert process.poll() is None, "import finished before the signal; make the input bigger"
        process.send_signal(signum)
        _, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == EXPECTED_CODE[signum], stderr
    assert stderr.strip().splitlines() == [
        "error: " + ("terminated (SIGTERM)" if signum == signal.SIGTERM else "interrupted")
        + "; no output was replaced"], stderr
    assert out.read_bytes() == OLD
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tidy.csv"], "a temporary file was left behind"
    assert _sha(big_table) == input_digest


@pytest.fixture(scope="module")
def report_setup(tmp_path_factory):
    """A candidate, the report's output base, its complete files and the duration of a full run."""
    root = tmp_path_factory.mktemp("report")
    candidate = root / "candidate.toml"
    candidate.write_text(C.candidate_toml(), encoding="utf-8")
    base = root / "out" / "design"
    base.parent.mkdir()
    start = time.monotonic()
    done = subprocess.run(_cli("report", candidate, "-o", base), capture_output=True, text=True, env=_env())
    duration = time.monotonic() - start
    assert done.returncode == 0, done.stderr
    new = {suffix: (base.parent / f"design{suffix}").read_bytes() for suffix in (".html", ".pdf")}
    return candidate, base, new, duration


@pytest.mark.parametrize("fraction", [0.5, 0.85])
@pytest.mark.parametrize("signum", SIGNALS)
def test_interrupted_report_leaves_old_or_new_files_never_partial(report_setup, signum, fraction):
    candidate, base, new, duration = report_setup
    files = {suffix: base.parent / f"design{suffix}" for suffix in new}
    for path in files.values():
        path.write_bytes(OLD)
    process = subprocess.Popen(_cli("report", candidate, "-o", base, "--force"), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=_env())
    time.sleep(duration * fraction)
    if process.poll() is None:
        process.send_signal(signum)
    _, stderr = process.communicate(timeout=120)
    # A signal that lands while the interpreter is still importing, before main() runs, ends it the
    # default way (SIGTERM: killed, -15; SIGINT: KeyboardInterrupt, exit 1) with no output begun; later
    # the run ends with the interruption code; a run that already finished exits 0.
    assert process.returncode in (0, EXPECTED_CODE[signum], -signum, 1), stderr
    for suffix, path in files.items():
        assert path.read_bytes() in (OLD, new[suffix]), f"{path.name} is neither the old nor the new file"
    assert _temporaries(base.parent) == []
    assert sorted(p.name for p in base.parent.iterdir()) == ["design.html", "design.pdf"]


def test_a_report_run_is_interrupted_at_the_chosen_moment(report_setup):
    """Guards the test above against vacuity: part-way through, the run is really interrupted.

    On a loaded machine one run may be much faster than the setup's and end on its own before the
    signal lands (a signal after the run has ended is ignored), so the signal is sent ever earlier (at
    60, 35, then 15 % of the setup's duration); one of the runs must end with the interruption code.
    """
    candidate, base, new, duration = report_setup
    interrupted = []
    for fraction in (0.6, 0.35, 0.15):
        process = subprocess.Popen(_cli("report", candidate, "-o", base, "--force"), stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, env=_env())
        if _wait_for(lambda: process.poll() is not None, timeout=duration * fraction, step=0.01):
            continue
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=120)
        interrupted.append((process.returncode, stderr))
        if process.returncode == 143:
            break
    assert interrupted and interrupted[-1][0] == 143, interrupted


def test_concurrent_runs_end_with_one_complete_file(big_table, import_reference, tmp_path):
    out = tmp_path / "tidy.csv"
    out.write_bytes(OLD)
    processes = [subprocess.Popen(_cli("import", big_table, "-o", out, "--force"), stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, env=_env()) for _ in range(2)]
    results = [p.communicate(timeout=300) for p in processes]
    assert [p.returncode for p in processes] == [0, 0], [r[1] for r in results]
    assert out.read_bytes() == import_reference
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tidy.csv"]


@pytest.fixture
def rig(tmp_path) -> Path:
    path = tmp_path / "rig.csv"
    path.write_text(C.rig_table(), encoding="utf-8")
    return path


OUTPUTS = {
    "import": (lambda rig, out: ["import", rig, "-o", out], "tidy.csv"),
    "fit": (lambda rig, out: ["fit", rig, "--law", "force-length", "-o", out], "fit.json"),
    "extract": (lambda rig, out: ["extract", rig, "-o", out], "points.csv"),
    "report": (lambda rig, out: ["report", rig, "-o", Path(out).with_suffix(""), "--format", "html"],
               "report.html"),
}


@pytest.mark.parametrize("command", sorted(OUTPUTS))
def test_an_existing_output_is_replaced_only_with_force(rig, tmp_path, command, capsys):
    argv, name = OUTPUTS[command]
    out = tmp_path / name
    out.write_bytes(OLD)
    rig_digest = _sha(rig)
    assert main([str(a) for a in argv(rig, out)]) == 5
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"error: {out}: output file exists; pass --force to replace it"]
    assert out.read_bytes() == OLD
    assert main([str(a) for a in argv(rig, out)] + ["--force"]) == 0
    assert out.read_bytes() != OLD and out.stat().st_size > 100
    assert _sha(rig) == rig_digest
    assert _temporaries(tmp_path) == []


@pytest.mark.parametrize("command", ["import", "fit", "extract"])
@pytest.mark.parametrize("alias", ["same-path", "symlink"])
def test_no_command_writes_over_its_input(rig, tmp_path, command, alias, capsys):
    argv, _ = OUTPUTS[command]
    out = rig
    if alias == "symlink":
        out = tmp_path / "link-to-rig.csv"
        out.symlink_to(rig)
    digest = _sha(rig)
    assert main([str(a) for a in argv(rig, out)] + ["--force"]) == 5
    err = capsys.readouterr().err
    assert "refusing to write over an input file" in err and len(err.strip().splitlines()) == 1, err
    assert _sha(rig) == digest
    assert out.is_symlink() == (alias == "symlink")
