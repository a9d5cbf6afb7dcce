"""Run independent jobs in worker processes that stop with their parent.

``demo`` renders its two reports side by side. The workers only compute and return their results; the
parent writes every file, so a worker can never replace an output after the parent was interrupted.
Each worker ignores SIGINT (Ctrl-C reaches the whole process group; the parent answers it), takes the
default action on SIGTERM, and on Linux asks the kernel to send it SIGTERM when the parent dies, even
by SIGKILL. The parent holds SIGINT and SIGTERM back while it forks the workers, so an interrupt is
answered only once every worker is known; it then cancels the pending jobs and terminates the
workers before the interrupt goes on.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from typing import Callable, Sequence

_PR_SET_PDEATHSIG = 1
#: Signals held back while the workers are forked, so that every worker is known to the pool when the
#: parent answers them (a signal landing inside fork would leave an unregistered worker running).
_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _worker_setup(parent: int) -> None:
    """Signal handling of a worker process (see the module docstring)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)   # blocked by the parent while it forked us
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _stop(pool) -> None:
    """Cancel pending jobs and terminate the pool's worker processes now.

    The processes are taken before ``shutdown``, which forgets them (``_processes = None``); without
    them the interpreter's exit would wait for the workers to finish their jobs.
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(5)


def render_in_workers(call: Callable, jobs: Sequence, workers: int | None = None) -> list:
    """``[call(job) for job in jobs]``, computed in up to ``workers`` processes (default: one per core).

    ``call`` returns ``(result, warning notes)`` or ``(documents, summary, notes)``; the notes are raised
    again here as warnings (:func:`actuator_design.warnings_bridge.reissue`) and the rest returned.
    With one job or one core the jobs run in this process.

    Returns
    -------
    list
        Per job, ``call``'s return value without its notes, in order.
    """
    from concurrent.futures import ProcessPoolExecutor

    from actuator_design.warnings_bridge import reissue

    workers = min(len(jobs), workers or os.cpu_count() or 1)
    if workers <= 1:
        outcomes = [call(job) for job in jobs]
    else:
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_setup, initargs=(os.getpid(),))
        try:
            previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
            try:
                futures = [pool.submit(call, job) for job in jobs]     # forks every worker
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, previous)
            outcomes = [future.result() for future in futures]
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)
    results = []
    for *value, notes in outcomes:
        reissue(notes)
        results.append(tuple(value) if len(value) > 1 else value[0])
    return results


__all__ = ["render_in_workers"]
