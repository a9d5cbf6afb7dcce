"""The physical floor of the fit reductions: the cheapest numpy code computing the sums a fit needs.

Two references, measured in the same run as the fits (ratios printed by :mod:`bench_fitting`):

- **blocked floor**: the moments the law's least-squares fit itself needs, in 32k-row blocks with
  reused scratch (no full-length temporaries) and no validation, quality statistic or bin.
  Force-length (eq 1): ``sum t^k`` (k <= 4), ``sum y t^k`` (k <= 2), ``sum y^2`` of the centred,
  scaled length ``t`` and force ``y``. Hill (eq 2, algebraic form ``F V = c - b F - a V``): the
  moment matrix of ``(1, v, f, f v)``.
- **single dot**: one ``np.dot(x, y)`` over the two columns, the bandwidth bound of any one pass.
"""

from __future__ import annotations

import numpy as np

FLOOR_BLOCK_ROWS = 1 << 15


def force_length_floor(length: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Blocked sums for the eq (1) normal equations; returns the 8 sums (see module doc)."""
    x_ref, y_ref = 0.5 * (length[0] + length[-1]), 0.5 * (force[0] + force[-1])
    size = min(FLOOR_BLOCK_ROWS, length.size)
    t_buf, t2_buf, y_buf = np.empty(size), np.empty(size), np.empty(size)
    sums = np.zeros(8)
    for start in range(0, length.size, FLOOR_BLOCK_ROWS):
        stop = min(start + FLOOR_BLOCK_ROWS, length.size)
        m = stop - start
        t, t2, y = t_buf[:m], t2_buf[:m], y_buf[:m]
        np.subtract(length[start:stop], x_ref, out=t)
        np.subtract(force[start:stop], y_ref, out=y)
        np.multiply(t, t, out=t2)
        sums += (t.sum(), t2.sum(), t2 @ t, t2 @ t2, y.sum(), y @ t, y @ t2, y @ y)
    return sums


def force_velocity_floor(velocity: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Blocked moment matrix of ``(1, v, f, f v)`` for the algebraic Hill fit, shape (4, 4)."""
    size = min(FLOOR_BLOCK_ROWS, velocity.size)
    z_buf = np.empty((4, size))
    total = np.zeros((4, 4))
    for start in range(0, velocity.size, FLOOR_BLOCK_ROWS):
        stop = min(start + FLOOR_BLOCK_ROWS, velocity.size)
        z = z_buf[:, :stop - start]
        z[0] = 1.0
        z[1] = velocity[start:stop]
        z[2] = force[start:stop]
        np.multiply(z[1], z[2], out=z[3])
        total += z @ z.T
    return total


def single_dot(x: np.ndarray, y: np.ndarray) -> float:
    """``np.dot(x, y)``: one pass over both columns."""
    return float(np.dot(x, y))
