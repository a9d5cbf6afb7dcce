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
