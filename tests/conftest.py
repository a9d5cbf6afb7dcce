"""Shared fixtures: paths to the repository, the shared folder beside it, and CLI runners."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The ``shared/`` folder beside the repository; skips the test when it is absent."""
    if not SHARED.is_dir():
        pytest.skip("../shared is not present beside the repository")
    return SHARED


@pytest.fixture
def run_cli():
    """Run ``python -m actuator_design ARGS`` in a subprocess; returns the CompletedProcess."""

    def _run(*args: str, cwd: Path | None = None, env: dict | None = None, timeout: float = 300):
        return subprocess.run([sys.executable, "-m", "actuator_design", *map(str, args)],
                              capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout)

    return _run


def pytest_terminal_summary(terminalreporter):
    """Report the size of the bad-input corpus when its test ran (README, "Errors and exit codes")."""
    corpus = sys.modules.get("make_corpus")
    ran = [r for r in terminalreporter.stats.get("passed", []) if "test_corpus.py" in r.nodeid]
    if corpus is None or not ran:
        return
    cases = corpus.all_cases()
    checks = sum(len(case.expect) for case in cases)
    terminalreporter.write_line(f"bad-input corpus: {len(cases)} cases, {checks} case x command checks")


@pytest.fixture(scope="session")
def generator():
    """The campaign's generator module (``data/tools/generate_bench.py``); skips outside a checkout."""
    from release_fixtures import load_generator

    module = load_generator()
    if module is None:
        pytest.skip("data/tools/generate_bench.py is not present (not a repository checkout)")
    return module
