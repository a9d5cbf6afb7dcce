"""Every command over the bad-input corpus (tests/corpus/make_corpus.py): the exit code, one line on
stderr naming the file and the problem, no traceback unless --debug, and inputs left byte-identical.

Most runs are in-process (``main([...])``, fast); a sample per family runs as a real process to check
what a user sees: no traceback by default, one with ``--debug``. The 1e7-row garbage file is generated
on the fly and must be refused at its first bad line with bounded memory.
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import sys
import threading
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "corpus"))
import make_corpus as C  # noqa: E402

from actuator_design.cli.main import main  # noqa: E402

CASES = C.all_cases()
#: What must never reach the terminal raw: C0 and C1 controls other than line feed and tab, DEL and
#: bidirectional overrides (:mod:`actuator_design.terminal` shows them escaped).
RAW_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069]")
PAIRS = [(case, command) for case in CASES for command in case.expect]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """The corpus written once per module: ``{"cases": {name: Case}, "rig": ..., "candidate": ...}``."""
    root = tmp_path_factory.mktemp("corpus")
    cases = C.write_corpus(root / "cases")
    files = C.write_baselines(root)
    yield {"cases": {c.name: c for c in cases}, "enforced": C.permissions_enforced(root), **files}
    for path in (root / "cases").rglob("*"):  # let tmp_path cleanup remove mode-000 files and dirs
        if not path.is_symlink():
            path.chmod(0o755 if path.is_dir() else 0o644)


def _digest(path: Path) -> str:
    """SHA-256 of a file, the listing of a directory, or ``"absent"`` for a missing path."""
    if path.is_dir():
        return "dir:" + ",".join(sorted(p.name for p in path.iterdir()))
    if not path.exists():
        return "absent"
    if not path.is_file():  # a FIFO: reading it would block
        return "special"
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _snapshot(paths) -> dict[str, tuple[str, int]]:
    """Content hash and mode of each path (reading a mode-000 file as root only)."""
    result = {}
    for path in map(Path, paths):
        mode = path.stat().st_mode if path.exists() else 0
        if path.is_file() and not os.access(path, os.R_OK):
            result[str(path)] = ("unreadable", mode)
        else:
            result[str(path)] = (_digest(path), mode)
    return result


def _argv(corpus, case, command: str, out: Path) -> list[str]:
    fields = {"input": case.path, "out": str(out), "rig": str(corpus["rig"]),
              "candidate": str(corpus["candidate"])}
    return [a.format(**fields) for a in C.COMMANDS[case.family][command]]


def _skip_if_permissions_ignored(corpus, case) -> None:
    if case.kind in ("unreadable", "readonly-dir") and not corpus["enforced"]:
        pytest.skip("running as root: file modes do not stop reading or writing, so this case cannot occur")


def _named(case, command: str, rig: Path) -> str:
    """The file the message must name (see make_corpus.Expect.names)."""
    return {"input": case.path, "rig": str(rig)}[case.expect[command].names]


def _assert_one_line_error(stderr: str, case, command: str, rig: Path) -> None:
    expect = case.expect[command]
    lines = stderr.strip("\n").split("\n")
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    line = lines[0]
    named = _named(case, command, rig)
    assert named in line, f"the message does not name the file {named}: {line}"
    for word in expect.words:
        assert word.lower() in line.lower(), f"{word!r} missing from: {line}"


@pytest.mark.parametrize(("case", "command"), PAIRS, ids=[f"{c.name}:{cmd}" for c, cmd in PAIRS])
def test_command_on_case(corpus, case, command, tmp_path, capsys):
    case = corpus["cases"][case.name]
    _skip_if_permissions_ignored(corpus, case)
    inputs = [case.path, corpus["rig"], corpus["candidate"]]
    before = _snapshot(inputs)
    rc = main(_argv(corpus, case, command, tmp_path))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    raw = RAW_CONTROL.search(captured.err + captured.out)
    assert raw is None, f"a control character reached the terminal: {raw.group()!r} in {captured.err + captured.out!r}"
    expect = case.expect[command]
    assert rc == expect.code, f"exit {rc}, expected {expect.code}; stderr: {captured.err}"
    if expect.code not in (C.OK, C.CHECK_FAILED):
        _assert_one_line_error(captured.err, case, command, corpus["rig"])
        assert sorted(p.name for p in tmp_path.iterdir()) == [], "a failed run left files behind"
    assert _snapshot(inputs) == before, "an input was modified"


# One case per family and kind of failure, run as a real process, without and with --debug.
SUBPROCESS_SAMPLE = ["table-binary:import", "table-nan-cell:inspect", "table-negative-forces:fit",
                     "candidate-unknown-key:report",
                     "candidate-truncated-toml:check", "design-negative-length:design predict",
                     "literature-text-in-number:envelope derive", "profile-unknown-unit:inspect",
                     "table-missing:extract", "output-missing-dir:import"]


def _run(argv: list[str], timeout: float = 120) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "ACTUATOR_DESIGN_DEBUG"}
    return subprocess.run([sys.executable, "-m", "actuator_design", *argv], capture_output=True, text=True,
                          timeout=timeout, env=env)


@pytest.mark.parametrize("pair", SUBPROCESS_SAMPLE)
def test_process_shows_one_line_and_traceback_only_with_debug(corpus, pair, tmp_path):
    name, command = pair.split(":")
    case = corpus["cases"][name]
    argv = _argv(corpus, case, command, tmp_path)
    plain = _run(argv)
    assert plain.returncode == case.expect[command].code, plain.stderr
    assert "Traceback" not in plain.stderr
    _assert_one_line_error(plain.stderr, case, command, corpus["rig"])
    debug = _run(argv + ["--debug"])
    assert "Traceback" in debug.stderr, debug.stderr
    assert _named(case, command, corpus["rig"]) in debug.stderr


def test_sample_covers_every_family():
    families = {name.split("-")[0] for name in (p.split(":")[0] for p in SUBPROCESS_SAMPLE)}
    assert families == set(C.COMMANDS)


def _peak_rss(process, stop: threading.Event, peak: list[int]) -> None:
    import psutil

    try:
        proc = psutil.Process(process.pid)
        while not stop.wait(0.02):
            peak[0] = max(peak[0], proc.memory_info().rss)
    except psutil.Error:
        pass


@pytest.mark.parametrize("command", ["import", "fit"])
def test_ten_million_rows_of_garbage_fail_at_the_first_line_with_bounded_memory(tmp_path, command):
    garbage = C.write_garbage(tmp_path / "garbage.csv")
    size = garbage.stat().st_size
    before = hashlib.sha256(garbage.read_bytes()).hexdigest()
    argv = {"import": ["import", str(garbage), "-o", str(tmp_path / "out.csv")],
            "fit": ["fit", str(garbage)]}[command]
    process = subprocess.Popen([sys.executable, "-m", "actuator_design", *argv], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    stop, peak = threading.Event(), [0]
    watcher = threading.Thread(target=_peak_rss, args=(process, stop, peak), daemon=True)
    watcher.start()
    try:
        _, stderr = process.communicate(timeout=300)
    finally:
        stop.set()
        watcher.join()
        process.kill() if process.poll() is None else None
    assert process.returncode == C.BAD_INPUT, stderr
    lines = stderr.strip().split("\n")
    assert len(lines) == 1 and str(garbage) in lines[0] and "line 2" in lines[0], stderr
    assert "do not end in rows of numbers" in lines[0] and "garbage" in lines[0], stderr
    # Reading the whole file into memory would take several times its size; the run stays below it.
    assert peak[0] < size, f"peak RSS {peak[0] / 2**20:.0f} MiB for a {size / 2**20:.0f} MiB file"
    assert hashlib.sha256(garbage.read_bytes()).hexdigest() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["garbage.csv"]
