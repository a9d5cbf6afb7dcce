"""One BLAS thread inside the numeric kernels, so they never contend with reader threads or neighbours.

The reductions and solvers make many mid-sized BLAS calls (block moment matrices, Jacobian products).
A threaded BLAS (OpenBLAS spawns one thread per core) gains nothing on such calls and stalls on every
one of them when the cores are busy — with pyarrow's reader threads, the worker pool of a batch, or
another process. :func:`single_blas_thread` limits every loaded BLAS to one thread for the duration
of a kernel with threadpoolctl and restores the previous setting afterwards.
"""

from __future__ import annotations

import contextlib
import sys

#: Below this many samples the limit is not worth its cost (a few microseconds to ~1 ms): BLAS
#: runs calls that small on one thread anyway.
MIN_LIMITED_SAMPLES = 1 << 15

_controller = None
_modules_seen = 0


def _blas_controller():
    """A cached ThreadpoolController, rebuilt when new modules (hence maybe new BLAS) were imported."""
    global _controller, _modules_seen
    if _controller is None or len(sys.modules) != _modules_seen:
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
        _modules_seen = len(sys.modules)
    return _controller


@contextlib.contextmanager
def single_blas_thread(n_samples: int | None = None):
    """Run the body with every loaded BLAS limited to one thread.

    Parameters
    ----------
    n_samples : int, optional
        Size of the problem; below :data:`MIN_LIMITED_SAMPLES` nothing is changed. None always limits.
    """
    if n_samples is not None and n_samples < MIN_LIMITED_SAMPLES:
        yield
        return
    with _blas_controller().limit(limits=1, user_api="blas"):
        yield
