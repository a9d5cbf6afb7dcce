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
reference, which keeps merging exact. Force-length references are the means of an evenly strided
subsample of 4096 samples and its half spreads rounded to powers of two (so the fused pass needs no
earlier pass over the data); when the finished pass shows the subsample misrepresented the data (a
centre off by more than the half spread, or a scale off by more than a factor 2) the pass is redone
with the exact means.

Cost
----
Each law is reduced in one fused, blocked pass (the force-velocity reduction first takes the
extremes that fix its bin grid in a cheap blocked pass of its own): NaN/inf samples are found from
the extremes, never by a separate check, and BLAS runs on one thread (:mod:`..blas_threads`).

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

import math
from dataclasses import dataclass, replace
from typing import Iterable

import numpy as np

from actuator_design.errors import ValidationError
from actuator_design.work.blas_threads import single_blas_thread
from actuator_design.work.fitting.samples import as_samples, check_finite_samples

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


#: Rows per block of the fused force-length pass: the (D + 2)-row feature block stays in L2 cache.
#: Tuned by measurement on 1e6-1e7 samples (8k-64k rows were within 10 %; 16k was fastest).
POWER_BLOCK_ROWS = 1 << 14

#: Samples drawn (evenly strided) to choose the provisional reference of a force-length reduction.
REFERENCE_SAMPLES = 4096


@dataclass(frozen=True)
class Extremes:
    """Smallest and largest values of two sample arrays seen by one pass."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def finite(self) -> bool:
        """True when no NaN/inf was seen (either would make an extreme non-finite)."""
        return bool(np.isfinite((self.x_min, self.x_max, self.y_min, self.y_max)).all())


def sample_extremes(x: np.ndarray, y: np.ndarray) -> Extremes:
    """Smallest and largest values of two equally long sample arrays, one blocked pass over both."""
    lo_x, hi_x, lo_y, hi_y = np.inf, -np.inf, np.inf, -np.inf
    for start in range(0, x.size, BLOCK_ROWS):
        X, Y = x[start:start + BLOCK_ROWS], y[start:start + BLOCK_ROWS]
        lo_x, hi_x = np.minimum(lo_x, X.min()), np.maximum(hi_x, X.max())   # NaN propagates
        lo_y, hi_y = np.minimum(lo_y, Y.min()), np.maximum(hi_y, Y.max())
    return Extremes(float(lo_x), float(hi_x), float(lo_y), float(hi_y))


def _force_length_pass(length, force, weights, x_ref, x_scale, y_ref, y_scale):
    """``sum w z z^T`` for ``z = (1, t, ..., t^D, y)`` and the extremes, in one fused blocked pass.

    The matrix is Hankel in its first ``D + 1`` rows and columns (entry ``(i, j)`` is
    ``sum w t^(i+j)``), so it needs only ``sum w t^k`` (``k <= 2D``), ``sum w y t^k`` (``k <= D``)
    and ``sum w y^2``. Block by block, in reused scratch (no full-length temporary), the pass forms
    the centred ``d = L - x_ref``, ``e = F - y_ref`` and the powers ``P = (1, d, ..., d^D)``, then
    makes three matrix-vector products ``P w``, ``P (w d^D)``, ``P (w e)`` and one dot (a skinny
    ``Z W Z^T`` product is several times slower in OpenBLAS). The scales are powers of two, so
    scaling the finished sums by ``x_scale^-k`` gives the sums of ``t = d / x_scale`` exactly. The
    extremes of the raw samples are taken on the same blocks while they are in cache.
    """
    degree = FORCE_LENGTH_DEGREE
    size = min(POWER_BLOCK_ROWS, length.size)
    powers_buf, e_buf = np.empty((degree + 1, size)), np.empty(size)
    powers_buf[0] = 1.0
    wtop_buf, we_buf = (np.empty(size), np.empty(size)) if weights is not None else (None, None)
    d_sums, ed_sums, ee = np.zeros(2 * degree + 1), np.zeros(degree + 1), 0.0
    lo_x, hi_x, lo_y, hi_y = np.inf, -np.inf, np.inf, -np.inf
    for start in range(0, length.size, POWER_BLOCK_ROWS):
        stop = min(start + POWER_BLOCK_ROWS, length.size)
        m = stop - start
        L, F, powers, e = length[start:stop], force[start:stop], powers_buf[:, :m], e_buf[:m]
        lo_x, hi_x = np.minimum(lo_x, L.min()), np.maximum(hi_x, L.max())   # NaN propagates
        lo_y, hi_y = np.minimum(lo_y, F.min()), np.maximum(hi_y, F.max())
        np.subtract(L, x_ref, out=powers[1])
        for k in range(2, degree + 1):
            np.multiply(powers[k - 1], powers[1], out=powers[k])
        np.subtract(F, y_ref, out=e)
        if weights is None:
            w, wtop, we = powers[0], powers[-1], e
        else:
            w = weights[start:stop]
            wtop = np.multiply(w, powers[-1], out=wtop_buf[:m])
            we = np.multiply(w, e, out=we_buf[:m])
        d_sums[:degree + 1] += powers @ w
        d_sums[degree + 1:] += powers[1:] @ wtop
        ed_sums += powers @ we
        ee += float(we @ e)
    scale_t = (1.0 / x_scale) ** np.arange(2 * degree + 1)          # exact: x_scale is a power of two
    index = np.arange(degree + 1)
    moments = np.empty((degree + 2, degree + 2))
    moments[:degree + 1, :degree + 1] = (d_sums * scale_t)[index[:, None] + index[None, :]]
    moments[:degree + 1, -1] = moments[-1, :degree + 1] = ed_sums * scale_t[:degree + 1] / y_scale
    moments[-1, -1] = ee / (y_scale * y_scale)
    return moments, Extremes(float(lo_x), float(hi_x), float(lo_y), float(hi_y))


def _provisional_reference(length, force) -> tuple[float, float, float, float]:
    """Reference and scale ``(x_ref, x_scale, y_ref, y_scale)`` from an evenly strided subsample.

    The scales are the powers of two nearest the half spreads (:func:`_power_of_two`).
    """
    step = max(1, length.size // REFERENCE_SAMPLES)
    L, F = length[::step], force[::step]
    x_ref, y_ref = float(L.mean()), float(F.mean())
    return (x_ref, _power_of_two(_scale_of(float(L.min()), float(L.max()), x_ref)),
            y_ref, _power_of_two(_scale_of(float(F.min()), float(F.max()), y_ref)))


def _power_of_two(scale: float) -> float:
    """The power of two nearest ``scale`` (within a factor sqrt 2); non-finite values pass through."""
    if not math.isfinite(scale) or scale <= 0:
        return scale
    return math.ldexp(1.0, round(math.log2(scale)))


def _well_conditioned(ref: float, scale: float, low: float, high: float) -> bool:
    """True when ``ref, scale`` map ``[low, high]`` into about ``[-3, 3]`` with a spread near 2."""
    half = 0.5 * (high - low)
    if half <= 0:
        return True
    return 0.5 * half <= scale <= 2.0 * half and abs(0.5 * (low + high) - ref) <= half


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
    length, force, weights = as_samples(("length", "force"), (length, force), weights, source=source,
                                        check_finite=False)
    (length, force), weights, n, sum_w = _active((length, force), weights)
    if n == 0:
        raise ValidationError("no force-length samples to fit", source=source)
    with single_blas_thread(n), np.errstate(invalid="ignore", over="ignore"):
        if reference is not None:
            ref = (reference.x_ref, reference.x_scale, reference.y_ref, reference.y_scale)
            moments, ext = _force_length_pass(length, force, weights, *ref)
        else:
            ref = _provisional_reference(length, force)
            moments, ext = _force_length_pass(length, force, weights, *ref)
            if ext.finite() and not (_well_conditioned(ref[0], ref[1], ext.x_min, ext.x_max)
                                     and _well_conditioned(ref[2], ref[3], ext.y_min, ext.y_max)):
                ref = _exact_reference(length, force, ext)     # a subsample that misrepresents the data
                moments, ext = _force_length_pass(length, force, weights, *ref)
    if not ext.finite():
        for name, values in (("length", length), ("force", force)):
            check_finite_samples(name, values, source=source)
    return SufficientStats("force_length", moments, n, sum_w, *ref, ext.x_min, ext.x_max, ext.y_min, ext.y_max)


def _exact_reference(length, force, ext: Extremes) -> tuple[float, float, float, float]:
    """Reference at the means and scale at the half spreads of all samples."""
    x_ref, y_ref = float(np.mean(length)), float(np.mean(force))
    return (x_ref, _power_of_two(_scale_of(ext.x_min, ext.x_max, x_ref)),
            y_ref, _power_of_two(_scale_of(ext.y_min, ext.y_max, y_ref)))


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
    velocity, force, weights = as_samples(("velocity", "force"), (velocity, force), weights, source=source,
                                          check_finite=False)
    return reduce_force_velocity_checked(velocity, force, weights, reference=reference, bins=bins, source=source)


def reduce_force_velocity_checked(velocity: np.ndarray, force: np.ndarray, weights: np.ndarray | None, *,
                                  reference: SufficientStats | None = None, bins: bool = True,
                                  extremes: Extremes | None = None, source=None) -> SufficientStats:
    """:func:`reduce_force_velocity` on float arrays of one length from :func:`as_samples`.

    NaN/inf samples are found here (they make the extremes non-finite). ``extremes`` are those of
    ``velocity`` and ``force`` when the caller already has them (unweighted samples only).
    """
    (velocity, force), weights, n, sum_w = _active((velocity, force), weights)
    if n == 0:
        raise ValidationError("no force-velocity samples to fit", source=source)
    with single_blas_thread(n):
        ext = extremes if extremes is not None and weights is None else sample_extremes(velocity, force)
        if not ext.finite():
            for name, values in (("velocity", velocity), ("force", force)):
                check_finite_samples(name, values, source=source)
        if reference is None:
            v_scale = max(-ext.x_min, ext.x_max) or 1.0
            f_scale = max(-ext.y_min, ext.y_max) or 1.0
        else:
            v_scale, f_scale = reference.x_scale, reference.y_scale
        if bins:
            moments, velocity_bins = _binned_moments(velocity, force, weights, v_scale, f_scale,
                                                     ext.x_min, ext.x_max)
        else:
            moments = _moment_matrix(_ForceVelocityColumns(velocity / v_scale, force / f_scale), weights)
            velocity_bins = None
    return SufficientStats("force_velocity", moments, n, sum_w, 0.0, v_scale, 0.0, f_scale,
                           ext.x_min, ext.x_max, ext.y_min, ext.y_max, velocity_bins)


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
            add(4, np.multiply(F, u, out=a))
            add(5, np.multiply(a, u, out=a))
            q = np.multiply(F, s, out=a)
            ff_moments += (F @ F, q @ F, q @ q)
        else:
            w = weights[start:stop]
            add(0, w)
            add(1, np.multiply(w, u, out=a))
            add(2, np.multiply(a, u, out=a))
            wf = np.multiply(w, F, out=b)
            add(3, wf)
            add(4, np.multiply(wf, u, out=a))
            add(5, np.multiply(a, u, out=a))
            q = np.multiply(wf, s, out=a)
            ff_moments += (wf @ F, q @ F, q @ np.multiply(F, s, out=b))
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
