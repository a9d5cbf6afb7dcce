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
    """Blocked sums for the moment matrix of ``(1, v, f, f v)`` (algebraic Hill fit); the 8 sums."""
    size = min(FLOOR_BLOCK_ROWS, velocity.size)
    p_buf = np.empty(size)
    sums = np.zeros(8)
    for start in range(0, velocity.size, FLOOR_BLOCK_ROWS):
        stop = min(start + FLOOR_BLOCK_ROWS, velocity.size)
        v, f, p = velocity[start:stop], force[start:stop], p_buf[:stop - start]
        np.multiply(v, f, out=p)
        sums += (v.sum(), v @ v, f.sum(), p.sum(), p @ v, f @ f, p @ f, p @ p)
    return sums


def force_velocity_binned_floor(velocity: np.ndarray, force: np.ndarray, n_bins: int = 4096) -> np.ndarray:
    """:func:`force_velocity_floor` plus the six per-bin sums of the binned Hill refinement.

    The bins are those of :mod:`actuator_design.work.fitting.sufficient_stats` (``rint`` of the
    velocity in bin widths, offset ``u`` in ``[-1/2, 1/2]``, ``sum u^j`` and ``sum f u^j`` per bin,
    ``j <= 2``; concentric samples, ``V >= 0``): six scatter-adds per sample that no reference can
    avoid if it keeps those bins.
    """
    per_scale = n_bins / float(np.abs(velocity).max())
    rows = np.zeros((6, n_bins + 1))
    size = min(FLOOR_BLOCK_ROWS, velocity.size)
    s_buf, u_buf, a_buf, i_buf = np.empty(size), np.empty(size), np.empty(size), np.empty(size, np.intp)
    for start in range(0, velocity.size, FLOOR_BLOCK_ROWS):
        stop = min(start + FLOOR_BLOCK_ROWS, velocity.size)
        m = stop - start
        s, u, a, index, f = s_buf[:m], u_buf[:m], a_buf[:m], i_buf[:m], force[start:stop]
        np.multiply(velocity[start:stop], per_scale, out=s)
        np.rint(s, out=u)
        np.copyto(index, u, casting="unsafe")
        np.subtract(s, u, out=u)
        rows[0] += np.bincount(index, minlength=n_bins + 1)
        rows[1] += np.bincount(index, u, minlength=n_bins + 1)
        rows[2] += np.bincount(index, np.multiply(u, u, out=a), minlength=n_bins + 1)
        rows[3] += np.bincount(index, f, minlength=n_bins + 1)
        rows[4] += np.bincount(index, np.multiply(f, u, out=a), minlength=n_bins + 1)
        rows[5] += np.bincount(index, np.multiply(a, u, out=a), minlength=n_bins + 1)
    return np.concatenate([force_velocity_floor(velocity, force), rows.ravel()])


def single_dot(x: np.ndarray, y: np.ndarray) -> float:
    """``np.dot(x, y)``: one pass over both columns."""
    return float(np.dot(x, y))
