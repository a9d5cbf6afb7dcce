"""Hill's weighted force residual, eq (2), and its Gauss-Newton terms: on the samples or on velocity bins.

Variables and model
-------------------
In the scaled units of the force-velocity reduction (``t = V / v_scale``, ``f = F / f_scale``) the
parameters are ``x = (F0, alpha, b)`` (``F0`` scaled by ``f_scale``, ``alpha = a_rel``, ``b`` scaled by
``v_scale``) and Hill's law (Klute et al. 2002, eq 2) reads

.. math:: g(t) = F_0 \\left((1 + \\alpha)\\, b\\, p_1(t) - \\alpha\\right)
          = F_0 \\frac{b - \\alpha t}{t + b}, \\qquad p_m(t) = (t + b)^{-m}.

On the samples the second form is evaluated: the first cancels catastrophically when ``alpha`` and
``b`` run off together towards the linear limit (``alpha ~ 1e13`` loses every digit of the residual).
The binned sums keep the first form (their basis is ``p_m``); a fit that runs off to the linear limit
is reported as such (:data:`actuator_design.domain.fit_result.LINEAR_LIMIT_REL`), not by its constants.

The refinement minimizes ``cost = 1/2 sum_i w_i (f_i - g(t_i))^2``. Both evaluators return the cost,
its gradient and the Gauss-Newton matrix ``J^T W J`` in all three variables.

Samples (:class:`SampleResidual`)
---------------------------------
Exact: the residual and Jacobian are evaluated on every sample, O(n) per evaluation.

Velocity bins (:class:`BinnedResidual`)
---------------------------------------
``g`` and its derivatives are combinations of ``p_0, p_1, p_2``
(``dg/db = F0 (1 + alpha) (p_1 - b p_2)``). Writing ``g = c^T p`` and ``dg/dx_j = A_j^T p``,

.. math:: 2\\,\\mathrm{cost} = S - 2 c^T Q + c^T H c, \\quad \\nabla \\mathrm{cost} = -A^T (Q - H c), \\quad
          J^T W J = A^T H A,

with ``S = sum w f^2``, ``Q_m = sum w f p_m`` (m <= 2) and ``H_ij = P_{i+j}``, ``P_m = sum w p_m``
(m <= 4). These sums are taken bin by bin (:class:`~.sufficient_stats.VelocityBins`, centre ``t_k``,
width ``h``, offset ``u = (t - t_k)/h``) by the second-order Taylor expansion

.. math:: p_m(t_k + h u) = s^{-m} \\left(1 - m\\varepsilon + \\tfrac{m(m+1)}{2} \\varepsilon^2\\right) + R,
          \\qquad s = t_k + b, \\; \\varepsilon = h u / s,

using the bins' ``sum w u^j`` and ``sum w f u^j`` (j <= 2). Cost O(number of bins) per evaluation.

**Approximation error.** With ``|u| <= 1/2``, ``|epsilon| <= e_k = h / (2 s)`` and the remainder is at
most ``C(m+2, 3) e_k^3 / (1 - e_k)^(m+3)`` of the bin's term. The minimizer depends only on the
gradient, which uses ``m <= 3``: a relative error of at most
``TAYLOR_BOUND = 10 e^3 / (1 - e)^6`` with ``e = h / (2 (b + t_min))`` the largest ``e_k``
(:meth:`BinnedResidual.taylor_bound`). With ``h = 1/4096`` of ``max|V|`` and ``b >= 0.1 max|V|`` (the
Klute et al. envelope has ``b_rel >= 0.12``) that is below 2e-8, and in the gradient the truncated
terms of ``Q`` and ``H c`` cancel up to the residual ``f - g``, so the parameters move much less.
Measured at 2e5 samples against the exact refinement: <= 1e-9 relative for ``b`` from 0.05 to 0.84
of ``max|V|`` and 0-5 % noise (bounds up to 1.3e-7), ~1e-11 at ``b = 0.3 max|V|``, 1 % noise. The
covariance uses ``P_4`` (``C(6, 3) = 20`` instead of 10): negligible as well. The fit checks the bound
at its solution (:data:`~.force_velocity_fit.BINNED_TAYLOR_TOLERANCE`).
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.work.fitting.sufficient_stats import SufficientStats

#: Coefficients of 1, epsilon, epsilon^2 in (1 + epsilon)^-m to second order, rows m = 0..4.
_TAYLOR = np.array([[1.0, -m, m * (m + 1) / 2.0] for m in range(5)])


def _coefficients(F0, alpha, b):
    """``c`` (model) and ``A`` (gradient, columns F0, alpha, b) over the basis ``p_0, p_1, p_2``."""
    c = np.array([-F0 * alpha, F0 * (1 + alpha) * b, 0.0])
    A = np.array([[-alpha, -F0, 0.0],
                  [(1 + alpha) * b, F0 * b, F0 * (1 + alpha)],
                  [0.0, 0.0, -F0 * (1 + alpha) * b]])
    return c, A


class SampleResidual:
    """Exact residual on the samples (scaled units).

    Parameters
    ----------
    t, f : numpy.ndarray
        Scaled velocities (``>= 0``) and forces.
    w : numpy.ndarray or None
        Weights; None for equal weights.
    """

    exact = True

    def __init__(self, t: np.ndarray, f: np.ndarray, w: np.ndarray | None):
        self.t, self.f, self.w = t, f, w
        self.t_min = float(t.min())
        self.n = int(t.size) if w is None else int(np.count_nonzero(w > 0))
        self.sum_w = float(t.size) if w is None else float(w.sum())
        mean = float(f.mean() if w is None else (w @ f) / self.sum_w)
        dev = f - mean
        self.sst = float(dev @ dev if w is None else w @ (dev * dev))

    def residual(self, F0, alpha, b) -> np.ndarray:
        """``f - g(t)`` per sample."""
        return self.f - F0 * (b - alpha * self.t) / (self.t + b)

    def ssr(self, F0, alpha, b) -> float:
        """Weighted residual sum of squares; NaN when the model is not finite on the samples."""
        r = self.residual(F0, alpha, b)
        value = float(r @ r if self.w is None else self.w @ (r * r))
        return value if math.isfinite(value) else math.nan

    def evaluate(self, F0, alpha, b):
        """``(cost, gradient, J^T W J)`` in ``(F0, alpha, b)``; cost NaN where the model has a pole."""
        d = self.t + b
        if not b > -self.t_min or not (d > 0).all():
            return math.nan, None, None
        p1 = 1.0 / d
        shape = (b - alpha * self.t) * p1
        r = self.f - F0 * shape
        J = np.empty((self.t.size, 3))
        J[:, 0] = shape
        J[:, 1] = -F0 * self.t * p1
        J[:, 2] = F0 * (1 + alpha) * self.t * p1 * p1
        wr = r if self.w is None else self.w * r
        WJ = J if self.w is None else J * self.w[:, None]
        return 0.5 * float(wr @ r), -(J.T @ wr), J.T @ WJ

    def ordered_residuals(self, F0, alpha, b) -> np.ndarray:
        """Residuals ordered by velocity, for the runs test."""
        return self.residual(F0, alpha, b)[np.argsort(self.t, kind="stable")]


class BinnedResidual:
    """Residual from velocity bins by the Taylor expansion of the module doc (scaled units).

    Parameters
    ----------
    stats : SufficientStats
        Force-velocity statistics with ``bins`` over concentric samples.
    """

    exact = False

    def __init__(self, stats: SufficientStats):
        bins = stats.bins
        keep = bins.moments[0] > 0
        self.rows = bins.moments[:, keep]
        self.centres = bins.centres[keep]
        self.h = bins.width
        self.t_min = float(self.centres[0]) - 0.5 * self.h
        self.n = stats.n
        self.sum_w = stats.sum_w
        self.S = float(stats.moments[2, 2])
        self.sst = max(self.S - float(stats.moments[0, 2]) ** 2 / float(stats.moments[0, 0]), 0.0)

    def taylor_bound(self, b: float) -> float:
        """Bound on the relative truncation error of the gradient's sums at ``b`` (module doc)."""
        s_min = b + float(self.centres[0])
        if s_min <= 0:
            return math.inf
        e = self.h / (2.0 * s_min)
        return math.inf if e >= 1 else 10.0 * e ** 3 / (1.0 - e) ** 6

    def _per_bin(self, b, orders: int):
        """Per-bin ``sum w p_m`` (m < orders) and ``sum w f p_m`` (m <= 2), shapes (orders, k), (3, k)."""
        inv = 1.0 / (self.centres + b)
        e = self.h * inv
        e2 = e * e
        W0, W1, W2, F0, F1, F2 = self.rows
        powers = np.empty((orders, inv.size))
        powers[0] = 1.0
        for m in range(1, orders):
            np.multiply(powers[m - 1], inv, out=powers[m])
        weight = _TAYLOR[:orders] @ np.stack([W0, e * W1, e2 * W2])
        force = _TAYLOR[:3] @ np.stack([F0, e * F1, e2 * F2])
        return weight * powers, force * powers[:3]

    def _valid(self, b) -> bool:
        return b + float(self.centres[0]) > self.h

    def ssr(self, F0, alpha, b) -> float:
        """Weighted residual sum of squares (floored at 0); NaN where the expansion does not hold."""
        if not self._valid(b):
            return math.nan
        weight, force = self._per_bin(b, 3)
        c, _ = _coefficients(F0, alpha, b)
        P, Q = weight.sum(axis=1), force.sum(axis=1)
        H = np.array([[P[0], P[1]], [P[1], P[2]]])
        return max(self.S - 2.0 * float(c[:2] @ Q[:2]) + float(c[:2] @ H @ c[:2]), 0.0)

    def evaluate(self, F0, alpha, b):
        """``(cost, gradient, J^T W J)`` in ``(F0, alpha, b)``; cost NaN where the expansion does not hold."""
        if not self._valid(b):
            return math.nan, None, None
        weight, force = self._per_bin(b, 5)
        P, Q = weight.sum(axis=1), force.sum(axis=1)
        H = np.array([[P[0], P[1], P[2]], [P[1], P[2], P[3]], [P[2], P[3], P[4]]])
        c, A = _coefficients(F0, alpha, b)
        Hc = H @ c
        cost = 0.5 * max(self.S - 2.0 * float(c @ Q) + float(c @ Hc), 0.0)
        return cost, -(A.T @ (Q - Hc)), A.T @ H @ A

    def ordered_residuals(self, F0, alpha, b) -> np.ndarray:
        """Per-bin mean residual times sqrt(bin weight), in velocity order (bins are ordered)."""
        weight, force = self._per_bin(b, 3)
        c, _ = _coefficients(F0, alpha, b)
        model = c[0] * weight[0] + c[1] * weight[1]
        W0 = self.rows[0]
        return (force[0] - model) / np.sqrt(W0)
