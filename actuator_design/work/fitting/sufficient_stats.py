"""One-pass reduction of samples to the small moment matrices the fits need.

Both laws are fitted by linear least squares in a handful of unknowns, so the data enter only through
the weighted moment matrix ``M = sum_i w_i z_i z_i^T`` of a short feature vector ``z_i`` whose last
entry is the target (README, "Fitting" and "Performance"). The reduction is one O(n) pass; chunks reduce
separately and add (:meth:`SufficientStats.merge`), so files larger than memory stream through.

Conditioning
------------
Features are centred and scaled before the moments are formed: lengths as
``t = (L - x_ref) / x_scale``, forces as ``(F - y_ref) / y_scale`` (force-length), velocities and
forces as ``V / v_scale`` and ``F / f_scale`` (force-velocity). The reference and scale come from the
first chunk (the whole array when not chunked), so data given in metres or micrometres, newtons or
meganewtons give the same normalized parameters. Every later chunk uses the first chunk's
reference, which keeps merging exact.

Velocity bins
-------------
The force residual of Hill's law is not a function of fixed moments, so the force-velocity reduction
also keeps, in the same pass, per-bin moments of the samples binned by scaled velocity
``t = V / v_scale`` (:class:`VelocityBins`): bin ``k`` is centred at ``t_k = k h`` with
``h = 1 / VELOCITY_BINS`` (so ``V = 0`` and ``V = max|V|`` are bin centres and isometric samples sit
exactly on one) and stores ``sum w u^j`` and ``sum w f u^j`` for ``j = 0, 1, 2`` with
``u = (t - t_k) / h`` in ``[-1/2, 1/2]``. Bins are indexed on the first chunk's grid, so chunks merge
by adding (the grid extends when later chunks reach farther). The moment matrix of the algebraic fit
is assembled from the same bins (its ``f^2`` entries from three extra dot products), which makes the
binned reduction one pass. :mod:`.hill_residual` evaluates the force residual from the bins.

Duplicated samples count as separate samples (a duplicated row doubles its weight); reordering the
samples changes the sums only by floating-point rounding.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable

import numpy as np

from actuator_design.errors import ValidationError
from actuator_design.work.fitting.samples import as_samples

#: Rows per block in the reduction: large enough for BLAS, small enough to stay in cache.
BLOCK_ROWS = 1 << 16

#: Velocity bins per velocity scale ``max|V|`` (bin width ``max|V| / VELOCITY_BINS``).
VELOCITY_BINS = 4096

#: Highest power of the centred length kept: eq (1) needs 2; 3 and 4 feed the lack-of-fit test.
FORCE_LENGTH_DEGREE = 4


@dataclass(frozen=True)
class VelocityBins:
    """Per-bin moments of force-velocity samples binned by scaled velocity (module doc, "Velocity bins").

    Attributes
    ----------
    first : int
        Index ``k`` of the first bin (bin ``k`` is centred at ``t = k * width``).
    width : float
        Bin width ``h`` in scaled velocity ``t = V / v_scale`` [dimensionless].
    moments : numpy.ndarray
        Shape (6, n_bins): rows ``sum w``, ``sum w u``, ``sum w u^2``, ``sum w f``, ``sum w f u``,
        ``sum w f u^2`` with ``f = F / f_scale`` and ``u = (t - t_k) / h`` in ``[-1/2, 1/2]``.
        Empty bins are zero.
    """

    first: int
    width: float
    moments: np.ndarray

    @property
    def centres(self) -> np.ndarray:
        """Bin centres ``t_k`` [scaled velocity]."""
        return (self.first + np.arange(self.moments.shape[1])) * self.width

    def merge(self, other: "VelocityBins") -> "VelocityBins":
        """Add the bins of another chunk on the same grid, extending the grid as needed."""
        if other.width != self.width:
            raise ValidationError("cannot merge velocity bins of different widths")
        first = min(self.first, other.first)
        last = max(self.first + self.moments.shape[1], other.first + other.moments.shape[1])
        total = np.zeros((6, last - first))
        for part in (self, other):
            start = part.first - first
            total[:, start:start + part.moments.shape[1]] += part.moments
        return VelocityBins(first, self.width, total)


@dataclass(frozen=True)
class SufficientStats:
    """Moments of one data set for one law.

    Attributes
    ----------
    kind : str
        ``"force_length"`` (features ``1, t, t^2, t^3, t^4``, target ``y``) or ``"force_velocity"``
        (features ``1, v, f``, target ``f v``).
    moments : numpy.ndarray
        ``sum_i w_i z_i z_i^T`` of the scaled feature vector with the target last, shape (p+1, p+1).
    n : int
        Number of samples with positive weight (duplicates counted separately).
    sum_w : float
        Sum of the weights (``n`` when unweighted).
    x_ref, x_scale : float
        Force-length: length reference and scale [m]. Force-velocity: 0 and the velocity scale [m/s].
    y_ref, y_scale : float
        Force-length: force reference and scale [N]. Force-velocity: 0 and the force scale [N].
    x_min, x_max : float
        Smallest and largest length [m] (force-length) or velocity [m/s] (force-velocity).
    y_min, y_max : float
        Smallest and largest force [N].
    bins : VelocityBins or None
        Force-velocity only: velocity bins for the force-residual refinement; None when not kept.
    """

    kind: str
    moments: np.ndarray
    n: int
    sum_w: float
    x_ref: float
    x_scale: float
    y_ref: float
    y_scale: float
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    bins: VelocityBins | None = None

    def merge(self, other: "SufficientStats") -> "SufficientStats":
        """Add the moments of another chunk reduced with the same reference and scale."""
        same = (self.kind, self.x_ref, self.x_scale, self.y_ref, self.y_scale) == (
            other.kind, other.x_ref, other.x_scale, other.y_ref, other.y_scale)
        if not same:
            raise ValidationError("cannot merge statistics reduced with different references; pass the "
                                  "first chunk's stats as `reference` when reducing later chunks")
        bins = None if self.bins is None or other.bins is None else self.bins.merge(other.bins)
        return replace(self, moments=self.moments + other.moments, n=self.n + other.n, bins=bins,
                       sum_w=self.sum_w + other.sum_w,
                       x_min=min(self.x_min, other.x_min), x_max=max(self.x_max, other.x_max),
                       y_min=min(self.y_min, other.y_min), y_max=max(self.y_max, other.y_max))

    def weighted_mean_target(self) -> float:
        """Weighted mean of the scaled target."""
        return float(self.moments[0, -1] / self.moments[0, 0])

    def total_sum_of_squares(self) -> float:
        """Weighted sum of squared deviations of the scaled target from its mean."""
        m = self.moments
        return float(max(m[-1, -1] - m[0, -1] ** 2 / m[0, 0], 0.0))


def _moment_matrix(columns, weights) -> np.ndarray:
    """``sum w z z^T`` over blocks; ``columns`` is a callable giving the feature block for a slice."""
    total = None
    n = columns.size
    for start in range(0, n, BLOCK_ROWS):
        z = columns.block(slice(start, min(start + BLOCK_ROWS, n)))
        if weights is None:
            part = z.T @ z
        else:
            part = (z * weights[start:start + BLOCK_ROWS, None]).T @ z
        total = part if total is None else total + part
    return total


#: Rows per block of the force-length power sums (scratch of a few blocks stays in L1/L2 cache).
POWER_BLOCK_ROWS = 1 << 14


def _force_length_moments(length, force, weights, x_ref, x_scale, y_ref, y_scale) -> np.ndarray:
    """``sum w z z^T`` for ``z = (1, t, ..., t^D, y)`` from power sums, one blocked pass.

    The matrix is Hankel in its first ``D + 1`` rows and columns (entry ``(i, j)`` is ``sum w t^(i+j)``),
    so it needs only ``sum w t^k`` (``k <= 2D``), ``sum w y t^k`` (``k <= D``) and ``sum w y^2``:
    ``t = (L - x_ref) / x_scale`` and ``y = (F - y_ref) / y_scale`` are formed block by block in reused
    scratch, never as full-length temporaries.
    """
    degree = FORCE_LENGTH_DEGREE
    size = min(POWER_BLOCK_ROWS, length.size)
    powers_buf = np.empty((degree + 1, size))       # rows t^1 .. t^D (row 0 unused), then scratch
    y_buf, scratch_buf = np.empty(size), np.empty(size)
    t_sums = np.zeros(2 * degree + 1)               # sum w t^k, k = 0 .. 2D
    yt_sums = np.zeros(degree + 1)                  # sum w y t^k, k = 0 .. D
    yy = 0.0
    inv_x, inv_y = 1.0 / x_scale, 1.0 / y_scale
    for start in range(0, length.size, POWER_BLOCK_ROWS):
        stop = min(start + POWER_BLOCK_ROWS, length.size)
        m = stop - start
        powers, y, scratch = powers_buf[1:, :m], y_buf[:m], scratch_buf[:m]
        t = powers[0]
        np.subtract(length[start:stop], x_ref, out=t)
        np.multiply(t, inv_x, out=t)
        np.subtract(force[start:stop], y_ref, out=y)
        np.multiply(y, inv_y, out=y)
        for k in range(1, degree):
            np.multiply(powers[k - 1], t, out=powers[k])
        if weights is None:
            t_sums[0] += m
            t_sums[1:degree + 1] += powers.sum(axis=1)
            t_sums[degree + 1:] += powers @ powers[-1]
            yt_sums[0] += y.sum()
            yt_sums[1:] += powers @ y
            yy += float(y @ y)
        else:
            w = weights[start:stop]
            t_sums[0] += w.sum()
            t_sums[1:degree + 1] += powers @ w
            t_sums[degree + 1:] += powers @ np.multiply(w, powers[-1], out=scratch)
            wy = np.multiply(w, y, out=scratch)
            yt_sums[0] += wy.sum()
            yt_sums[1:] += powers @ wy
            yy += float(wy @ y)
    index = np.arange(degree + 1)
    moments = np.empty((degree + 2, degree + 2))
    moments[:degree + 1, :degree + 1] = t_sums[index[:, None] + index[None, :]]
    moments[:degree + 1, -1] = moments[-1, :degree + 1] = yt_sums
    moments[-1, -1] = yy
    return moments


class _ForceVelocityColumns:
    def __init__(self, v, f):
        self.v, self.f, self.size = v, f, v.size

    def block(self, rows):
        v, f = self.v[rows], self.f[rows]
        z = np.empty((v.size, 4))
        z[:, 0] = 1.0
        z[:, 1] = v
        z[:, 2] = f
        np.multiply(v, f, out=z[:, 3])
        return z


def _scale_of(low: float, high: float, center: float) -> float:
    """Half the spread ``high - low``, falling back to ``|center|`` then 1 for constant data."""
    spread = 0.5 * (high - low)
    if spread > 0:
        return spread
    return abs(center) if center != 0 else 1.0


def _active(arrays, weights):
    if weights is None:
        return arrays, None, arrays[0].size, float(arrays[0].size)
    keep = weights > 0
    return tuple(a[keep] for a in arrays), weights[keep], int(keep.sum()), float(weights[keep].sum())


def reduce_force_length(length, force, weights=None, *, reference: SufficientStats | None = None,
                        source=None) -> SufficientStats:
    """Reduce force-length samples to :class:`SufficientStats` in one pass.

    Parameters
    ----------
    length : array_like
        Muscle/actuator length [m] (any consistent unit works; results are normalized).
    force : array_like
        Isometric force [N].
    weights : array_like, optional
        Non-negative sample weights; None for equal weights.
    reference : SufficientStats, optional
        Statistics of an earlier chunk whose reference and scale this chunk must share (streaming).
    source : str, optional
        File named in validation errors.

    Returns
    -------
    SufficientStats
        ``kind="force_length"``.
    """
    length, force, weights = as_samples(("length", "force"), (length, force), weights, source=source)
    (length, force), weights, n, sum_w = _active((length, force), weights)
    if n == 0:
        raise ValidationError("no force-length samples to fit", source=source)
    x_min, x_max, y_min, y_max = float(length.min()), float(length.max()), float(force.min()), float(force.max())
    if reference is None:
        x_ref = float(np.mean(length))
        y_ref = float(np.mean(force))
        x_scale, y_scale = _scale_of(x_min, x_max, x_ref), _scale_of(y_min, y_max, y_ref)
    else:
        x_ref, x_scale, y_ref, y_scale = reference.x_ref, reference.x_scale, reference.y_ref, reference.y_scale
    moments = _force_length_moments(length, force, weights, x_ref, x_scale, y_ref, y_scale)
    return SufficientStats("force_length", moments, n, sum_w, x_ref, x_scale, y_ref, y_scale,
                           x_min, x_max, y_min, y_max)


def reduce_force_velocity(velocity, force, weights=None, *, reference: SufficientStats | None = None,
                          bins: bool = True, source=None) -> SufficientStats:
    """Reduce force-velocity samples to :class:`SufficientStats` for the algebraic Hill fit.

    The features are ``1, v, f`` and the target ``f v`` with ``v = V/v_scale`` and ``f = F/f_scale``:
    the moments of eq (2) rearranged as ``F V = c - b F - a V`` (README, "Fitting").
    With ``bins`` the same pass keeps the :class:`VelocityBins` the force-residual refinement of
    large data sets is evaluated on (module doc).

    Parameters
    ----------
    velocity : array_like
        Shortening velocity [m/s], positive for shortening.
    force : array_like
        Force [N].
    weights, reference, source
        As in :func:`reduce_force_length`.
    bins : bool
        Keep the velocity bins (default). False skips them (small data sets are refined on the
        samples themselves).

    Returns
    -------
    SufficientStats
        ``kind="force_velocity"``.
    """
    velocity, force, weights = as_samples(("velocity", "force"), (velocity, force), weights, source=source)
    return reduce_force_velocity_checked(velocity, force, weights, reference=reference, bins=bins, source=source)


def reduce_force_velocity_checked(velocity: np.ndarray, force: np.ndarray, weights: np.ndarray | None, *,
                                  reference: SufficientStats | None = None, bins: bool = True,
                                  source=None) -> SufficientStats:
    """:func:`reduce_force_velocity` on arrays already validated by :func:`as_samples`."""
    (velocity, force), weights, n, sum_w = _active((velocity, force), weights)
    if n == 0:
        raise ValidationError("no force-velocity samples to fit", source=source)
    x_min, x_max = float(velocity.min()), float(velocity.max())
    y_min, y_max = float(force.min()), float(force.max())
    if reference is None:
        v_scale = max(-x_min, x_max) or 1.0
        f_scale = max(-y_min, y_max) or 1.0
    else:
        v_scale, f_scale = reference.x_scale, reference.y_scale
    if bins:
        moments, velocity_bins = _binned_moments(velocity, force, weights, v_scale, f_scale, x_min, x_max)
    else:
        moments = _moment_matrix(_ForceVelocityColumns(velocity / v_scale, force / f_scale), weights)
        velocity_bins = None
    return SufficientStats("force_velocity", moments, n, sum_w, 0.0, v_scale, 0.0, f_scale,
                           x_min, x_max, y_min, y_max, velocity_bins)


def _binned_moments(velocity, force, weights, v_scale, f_scale, x_min, x_max):
    """Velocity bins and the moment matrix of ``(1, v, f, f v)`` assembled from them, one blocked pass.

    Works in bin units ``s = V / v_scale * VELOCITY_BINS`` and unscaled force (both rescaled once at
    the end); bin ``k`` holds the samples with ``rint(s) = k``, ``u = s - k`` in ``[-1/2, 1/2]``.
    """
    per_scale = VELOCITY_BINS / v_scale
    first = int(np.rint(x_min * per_scale))
    n_bins = int(np.rint(x_max * per_scale)) - first + 1
    rows = np.zeros((6, n_bins))
    ff_moments = np.zeros(3)                   # sum w F^2 s^j, j = 0, 1, 2
    size = min(BLOCK_ROWS, velocity.size)
    # scratch reused by every block: no allocation per block (README, "Fitting" and "Performance")
    s_buf, k_buf, u_buf, a_buf, b_buf = (np.empty(size) for _ in range(5))
    index_buf = np.empty(size, dtype=np.intp)
    for start in range(0, velocity.size, BLOCK_ROWS):
        stop = min(start + BLOCK_ROWS, velocity.size)
        m = stop - start
        s, k, u, a, b, index = s_buf[:m], k_buf[:m], u_buf[:m], a_buf[:m], b_buf[:m], index_buf[:m]
        np.multiply(velocity[start:stop], per_scale, out=s)
        if first:
            np.subtract(s, first, out=s)
        np.rint(s, out=k)
        np.subtract(s, k, out=u)
        np.copyto(index, k, casting="unsafe")
        F = force[start:stop]

        def add(row, values):
            rows[row] += np.bincount(index, weights=values, minlength=n_bins)

        if weights is None:
            rows[0] += np.bincount(index, minlength=n_bins)
            add(1, u)
            add(2, np.multiply(u, u, out=a))
            add(3, F)
            wf = F
        else:
            w = weights[start:stop]
            add(0, w)
            add(1, np.multiply(w, u, out=a))
            add(2, np.multiply(a, u, out=a))
            wf = np.multiply(w, F, out=b)
            add(3, wf)
        add(4, np.multiply(wf, u, out=a))
        add(5, np.multiply(a, u, out=a))
        wff = np.multiply(wf, F, out=a)
        ff_moments[0] += wff.sum()
        wffs = np.multiply(wff, s, out=a)
        ff_moments[1] += wffs.sum()
        ff_moments[2] += wffs @ s
    h = 1.0 / VELOCITY_BINS
    rows[3:] /= f_scale
    velocity_bins = VelocityBins(first, h, rows)
    c = velocity_bins.centres
    # sum w v^j and sum w f v^j (j = 0, 1, 2) from the bins: v = c + h u, exactly
    w_v = [rows[0].sum(), c @ rows[0] + h * rows[1].sum(),
           (c * c) @ rows[0] + 2 * h * (c @ rows[1]) + h * h * rows[2].sum()]
    wf_v = [rows[3].sum(), c @ rows[3] + h * rows[4].sum(),
            (c * c) @ rows[3] + 2 * h * (c @ rows[4]) + h * h * rows[5].sum()]
    # sum w f^2 v^j with v = (s + first) h
    ff = ff_moments / (f_scale * f_scale)
    ff0 = ff[0]
    ff1 = h * (ff[1] + first * ff[0])
    ff2 = h * h * (ff[2] + 2 * first * ff[1] + first * first * ff[0])
    # z = (1, v, f, f v)
    moments = np.array([
        [w_v[0], w_v[1], wf_v[0], wf_v[1]],
        [w_v[1], w_v[2], wf_v[1], wf_v[2]],
        [wf_v[0], wf_v[1], ff0, ff1],
        [wf_v[1], wf_v[2], ff1, ff2],
    ])
    return moments, velocity_bins


def reduce_chunks(chunks: Iterable, reducer) -> SufficientStats:
    """Reduce an iterable of ``(x, force[, weights])`` chunks with ``reducer``, merging as it goes.

    Parameters
    ----------
    chunks : iterable of tuple
        ``(length, force)`` or ``(length, force, weights)`` per chunk (velocity instead of length
        for :func:`reduce_force_velocity`). Empty chunks are skipped.
    reducer : callable
        :func:`reduce_force_length` or :func:`reduce_force_velocity`.

    Returns
    -------
    SufficientStats
        Statistics of all chunks, with the first non-empty chunk's reference and scale.
    """
    total = None
    for chunk in chunks:
        x, y, *rest = chunk
        if np.size(x) == 0:
            continue
        stats = reducer(x, y, rest[0] if rest else None, reference=total)
        total = stats if total is None else total.merge(stats)
    if total is None:
        raise ValidationError("no samples in any chunk; nothing to fit")
    return total
