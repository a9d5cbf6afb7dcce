"""Timing and memory helpers: warm-up, repeats, medians, ratios taken in the same run."""

from __future__ import annotations

import contextlib
import gc
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class Measurement:
    """One timed quantity.

    Attributes
    ----------
    case : str
        Benchmark case ("force-length fit").
    label : str
        What was timed ("sufficient-statistics fit", "naive cvxpy").
    n : int or None
        Problem size (samples, parameter sets, …).
    seconds : float
        Median wall time over the repeats [s].
    repeats : int
        Number of timed repeats.
    peak_rss_mb : float or None
        Peak resident memory of a child process [MB], where measured.
    ratio_to : str or None
        Label of the reference measured in the same run (the limit).
    ratio : float or None
        ``seconds / reference seconds``.
    note : str
        Free text (targets, status).
    """

    case: str
    label: str
    n: int | None
    seconds: float
    repeats: int
    peak_rss_mb: float | None = None
    ratio_to: str | None = None
    ratio: float | None = None
    note: str = ""
    extra: dict = field(default_factory=dict)


def time_call(func: Callable[[], object], *, repeats: int = 5, warmup: int = 1,
              max_seconds: float = 30.0) -> tuple[float, int]:
    """Median wall time of ``func()`` [s] after ``warmup`` calls; stops early past ``max_seconds``.

    Returns
    -------
    (float, int)
        Median seconds and the number of timed repeats actually run.
    """
    for _ in range(warmup):
        func()
    times = []
    start = time.perf_counter()
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
        if time.perf_counter() - start > max_seconds:
            break
    return statistics.median(times), len(times)


# A child forked from this (large) process would inherit this process's resident set in its
# ru_maxrss; a tiny launcher (python -S) forks the command instead and reports the child's own peak.
_LAUNCHER = (
    "import os, sys\n"
    "pid = os.fork()\n"
    "if pid == 0:\n"
    "    fd = os.open(os.devnull, os.O_WRONLY); os.dup2(fd, 1)\n"
    "    os.execvp(sys.argv[1], sys.argv[1:])\n"
    "_, status, usage = os.wait4(pid, 0)\n"
    "print(usage.ru_maxrss, os.waitstatus_to_exitcode(status))\n"
)


def run_child(argv: list[str], *, repeats: int = 3, env: dict | None = None) -> tuple[float, int, float, int]:
    """Run a command ``repeats`` times; median wall time, repeats, peak RSS [MB], last exit code.

    The wall time includes the launcher's own start (a bare ``python -S``, a few ms). Peak RSS is
    the largest ``ru_maxrss`` of the command itself over the repeats.
    """
    times, peak, code = [], 0.0, 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-S", "-c", _LAUNCHER, *argv], capture_output=True,
                              text=True, env=env)
        times.append(time.perf_counter() - t0)
        fields = proc.stdout.split()
        if proc.returncode != 0 or len(fields) != 2 or fields[1] != "0":
            raise RuntimeError(f"{' '.join(argv)} failed: {proc.stderr.strip()[-400:]}")
        code = int(fields[1])
        peak = max(peak, int(fields[0]) / 1024.0)      # Linux reports KiB
    return statistics.median(times), len(times), peak, code


_SPIN = "import time\nend = time.monotonic() + float({seconds})\nwhile time.monotonic() < end:\n    pass\n"


@contextlib.contextmanager
def busy_neighbour(max_seconds: float):
    """Run the body while a second process spins on one core (it stops by itself after ``max_seconds``).

    The neighbour is a bare ``python -S`` busy loop, the way another developer's test run or a batch
    job occupies a core of a shared machine; it is terminated when the body ends.
    """
    proc = subprocess.Popen([sys.executable, "-S", "-c", _SPIN.format(seconds=max_seconds)])
    try:
        time.sleep(0.05)                      # let it start spinning
        yield proc
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def self_peak_rss_mb() -> float:
    """Peak RSS of this process so far [MB]."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine_description() -> str:
    """One line naming the machine the numbers come from."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        mem_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError):
        mem_gb = float("nan")
    import numpy

    return (f"{cpu}, {os.cpu_count()} cores, {mem_gb:.0f} GiB, Python {platform.python_version()}, "
            f"numpy {numpy.__version__}, {platform.system()} {platform.release()}")


def python_cmd(*args: str) -> list[str]:
    """``[sys.executable, *args]``."""
    return [sys.executable, *args]
