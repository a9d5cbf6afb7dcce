"""Goodness of fit, parameter uncertainty and residual-structure checks shared by the fits.

* Covariance: the usual asymptotic ``sigma^2 (J^T W J)^{-1}`` with ``sigma^2`` estimated from the
  residuals (weights are relative, as in ``scipy.optimize.curve_fit(absolute_sigma=False)``),
  propagated to derived parameters with the delta method (complex-step derivatives, exact to
  rounding). Bounds that bind are ignored by this approximation; the fits say so in a note.
* 95 % intervals: ``estimate +- t_{0.975, dof} * sd``.
* Residual structure: a lack-of-fit F-test against a richer model (force-length: quartic versus
  quadratic, computed from the sufficient statistics) and the Wald-Wolfowitz runs test on the signs
  of residuals ordered by the independent variable (force-velocity). A warning is raised only when
  the pattern is both significant (p < 0.001) and material (it explains at least 5 % of the residual
  sum of squares, or the runs are fewer than half the expected number), so large n alone does not
  trigger it.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

SIGNIFICANCE = 1e-3
MATERIAL_FRACTION = 0.05
#: A fit whose residual sum of squares is below this fraction of the total is exact; no test applies.
EXACT_FIT_FRACTION = 1e-10


def complex_step_jacobian(func, x: np.ndarray) -> np.ndarray:
    """Jacobian of a real-analytic vector function by the complex-step method.

    Parameters
    ----------
    func : callable
        ``func(x) -> array`` built from arithmetic that accepts complex input.
    x : numpy.ndarray
        Point of evaluation, shape (p,).

    Returns
    -------
    numpy.ndarray
        Shape (m, p).
    """
    x = np.asarray(x, dtype=float)
    step = 1e-30
    columns = []
    for j in range(x.size):
        shifted = x.astype(complex)
        shifted[j] += 1j * step
        columns.append(np.imag(np.asarray(func(shifted))) / step)
    return np.stack(columns, axis=-1)


def propagate_covariance(func, x: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Delta-method covariance of ``func(x)`` given the covariance of ``x``."""
    J = complex_step_jacobian(func, x)
    return J @ cov @ J.T


#: From this many degrees of freedom on, the t quantile comes from its asymptotic series (below):
#: there it agrees with ``scipy.special.stdtrit`` to 6e-16 relative (1e-16 from 2000 on).
T_SERIES_MIN_DOF = 1_000


@lru_cache(maxsize=256)
def t_quantile_975(dof: int) -> float:
    """Student-t 0.975 quantile on ``dof`` degrees of freedom (cached: repeated fits share dof).

    Below :data:`T_SERIES_MIN_DOF` it is ``scipy.special.stdtrit`` (what ``scipy.stats.t.ppf``
    evaluates); from there on the Cornish-Fisher series in ``1/dof`` about the normal quantile
    ``x`` (Abramowitz & Stegun 26.7.5, four terms), equal to it to rounding there, so fits of
    a thousand samples or more need no scipy import (it costs a few hundred ms).
    """
    if dof >= T_SERIES_MIN_DOF:
        return _t_quantile_series(0.975, dof)
    from scipy import special

    return float(special.stdtrit(dof, 0.975))


def _t_quantile_series(p: float, dof: int) -> float:
    """Student-t quantile by Abramowitz & Stegun 26.7.5 (accurate for large ``dof``)."""
    from statistics import NormalDist

    x = NormalDist().inv_cdf(p)
    x2 = x * x
    g1 = (x2 + 1.0) * x / 4.0
    g2 = ((5.0 * x2 + 16.0) * x2 + 3.0) * x / 96.0
    g3 = (((3.0 * x2 + 19.0) * x2 + 17.0) * x2 - 15.0) * x / 384.0
    g4 = ((((79.0 * x2 + 776.0) * x2 + 1482.0) * x2 - 1920.0) * x2 - 945.0) * x / 92160.0
    inv = 1.0 / dof
    return float(x + inv * (g1 + inv * (g2 + inv * (g3 + inv * g4))))


def t_intervals(names, values, cov, dof: int) -> dict:
    """95 % Student-t intervals ``{name: (lo, hi)}``; empty when ``dof <= 0`` or ``cov`` is None."""
    if cov is None or dof <= 0:
        return {}
    half = t_quantile_975(int(dof)) * np.sqrt(np.maximum(np.diag(cov), 0.0))
    return {name: (float(v - h), float(v + h)) for name, v, h in zip(names, values, half)}


def lack_of_fit_warning(rss_model: float, rss_rich: float, sst: float, n: int, p_model: int,
                        p_rich: int, *, law: str, richer: str) -> str | None:
    """Warning text when a richer nested model explains the residuals of the fitted law.

    Parameters
    ----------
    rss_model, rss_rich : float
        Residual sums of squares of the law and of the richer model (same scaling).
    sst : float
        Total sum of squares about the mean (same scaling).
    n : int
        Samples.
    p_model, p_rich : int
        Parameters of the two models.
    law, richer : str
        Names used in the message.

    Returns
    -------
    str or None
    """
    dof_rich = n - p_rich
    if dof_rich <= 0 or rss_model <= EXACT_FIT_FRACTION * sst:
        return None
    gain = max(rss_model - rss_rich, 0.0)
    if gain < MATERIAL_FRACTION * rss_model:
        return None
    rss_rich = max(rss_rich, EXACT_FIT_FRACTION * sst * 1e-6)
    f_stat = (gain / (p_rich - p_model)) / (rss_rich / dof_rich)
    p_value = f_survival(p_rich - p_model, dof_rich, f_stat)
    if p_value >= SIGNIFICANCE:
        return None
    return (f"residuals are systematic: a {richer} explains {100 * gain / rss_model:.0f}% of the residual "
            f"sum of squares (F = {f_stat:.3g}, p = {p_value:.2g}); {law} does not describe this curve's shape")


def f_survival(dof_num: int, dof_den: int, f_stat: float) -> float:
    """``P(F > f_stat)`` for Fisher's F on ``(dof_num, dof_den)`` degrees of freedom.

    Two numerator degrees of freedom (the force-length lack-of-fit test) have the closed form
    ``(1 + 2 f / d)^(-d / 2)`` (Abramowitz & Stegun 26.6.4 with ``nu_1 = 2``), which needs no scipy
    import; other cases use ``scipy.special.fdtrc`` (what ``scipy.stats.f.sf`` evaluates).
    """
    if dof_num == 2:
        return math.exp(-0.5 * dof_den * math.log1p(2.0 * f_stat / dof_den))
    from scipy import special  # only here: the closed form above needs no scipy import

    return float(special.fdtrc(dof_num, dof_den, f_stat))


def runs_test(residuals_in_order: np.ndarray) -> tuple[int, float, float]:
    """Wald-Wolfowitz runs test on residual signs (zeros dropped).

    Parameters
    ----------
    residuals_in_order : numpy.ndarray
        Residuals ordered by the independent variable.

    Returns
    -------
    runs : int
        Observed number of sign runs.
    expected : float
        Expected number under randomness.
    p_value : float
        One-sided p-value for too few runs (normal approximation); 1.0 when undefined.
    """
    signs = np.sign(residuals_in_order)
    signs = signs[signs != 0]
    n_pos = int((signs > 0).sum())
    n_neg = int((signs < 0).sum())
    n = n_pos + n_neg
    if n_pos == 0 or n_neg == 0:
        return (1 if n else 0), float(n > 0), (0.0 if n >= 10 else 1.0)
    runs = 1 + int(np.count_nonzero(signs[1:] != signs[:-1]))
    expected = 1.0 + 2.0 * n_pos * n_neg / n
    variance = (expected - 1.0) * (expected - 2.0) / (n - 1.0)
    if variance <= 0:
        return runs, expected, 1.0
    z = (runs - expected) / math.sqrt(variance)
    return runs, expected, 0.5 * math.erfc(-z / math.sqrt(2.0))      # standard normal CDF


def runs_warning(residuals_in_order: np.ndarray, sst: float, *, law: str, variable: str) -> str | None:
    """Warning text when the residual signs, ordered by ``variable``, form too few runs."""
    residuals_in_order = np.asarray(residuals_in_order, dtype=float)
    if residuals_in_order.size < 10 or float(residuals_in_order @ residuals_in_order) <= EXACT_FIT_FRACTION * sst:
        return None
    runs, expected, p_value = runs_test(residuals_in_order)
    if p_value >= SIGNIFICANCE or runs > 0.5 * expected:
        return None
    return (f"residuals are systematic: ordered by {variable} their signs form {runs} runs where "
            f"{expected:.0f} are expected (runs test p = {p_value:.2g}); {law} does not describe this curve's shape")
