"""Activation dynamics: how the active state q(t) of ``F = F0 · q(t) · f(l) · g(v)`` follows its input.

Three forms, all for an input ``u(t)`` in 0..1 sampled every ``dt_s`` and held over each sample (zero-order
hold), starting at rest (``q = 0`` before the first sample unless ``initial`` says otherwise):

- one first-order stage, ``τ dq/dt + q = u``;
- the two first-order stages of neural activation and calcium dynamics used in Hill-type models after
  Winters & Stark (1985): ``τ1 dNa/dt + Na = u`` and ``τ2 dψ/dt + ψ = Na``, ``q = ψ``. The cascade is
  linear, so ψ is unchanged when τ1 and τ2 are swapped: a force record identifies the pair, not which
  stage is which;
- a first-order stage whose time constant depends on the direction of change, ``dq/dt = (u − q)/τ`` with
  ``τ = τ_act`` while ``u > q`` and ``τ = τ_deact`` otherwise (the activation/deactivation form of
  Winters 1995 and Thelen 2003, without their dependence of τ on q).

All are computed exactly for the held input (matrix exponential of the linear system).

References
----------
Winters JM, Stark L (1985). Analysis of fundamental human movement patterns through the use of in-depth
antagonistic muscle models. IEEE Trans Biomed Eng 32(10), 826–839.
Thelen DG (2003). Adjustment of muscle mechanics model parameters to simulate dynamic contractions in
older adults. J Biomech Eng 125(1), 70–77.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg, signal


def first_order(u: np.ndarray, dt_s: float, tau_s: float, initial: float = 0.0) -> np.ndarray:
    """``τ dq/dt + q = u`` for ``u`` held over each sample: ``q[k+1] = α q[k] + (1 − α) u[k]``, ``α = e^(−dt/τ)``.

    Parameters
    ----------
    u : numpy.ndarray
        Input (dimensionless, 0..1) at each sample.
    dt_s : float
        Sample interval [s].
    tau_s : float
        Time constant [s], > 0.
    initial : float
        ``q`` at the first sample.

    Returns
    -------
    numpy.ndarray
        ``q`` at each sample (dimensionless).
    """
    alpha = np.exp(-dt_s / tau_s)
    q, _ = signal.lfilter([0.0, 1.0 - alpha], [1.0, -alpha], np.asarray(u, dtype=float), zi=[initial])
    return q


def two_stage(u: np.ndarray, dt_s: float, tau1_s: float, tau2_s: float) -> np.ndarray:
    """ψ of ``τ1 dNa/dt + Na = u``, ``τ2 dψ/dt + ψ = Na`` from rest, exact for ``u`` held over each sample.

    Parameters
    ----------
    u : numpy.ndarray
        Input (0..1) at each sample.
    dt_s : float
        Sample interval [s].
    tau1_s, tau2_s : float
        Time constants of the two stages [s], > 0 (equal values are allowed).

    Returns
    -------
    numpy.ndarray
        ψ at each sample (dimensionless).
    """
    a = np.array([[-1.0 / tau1_s, 0.0, 1.0 / tau1_s], [1.0 / tau2_s, -1.0 / tau2_s, 0.0], [0.0, 0.0, 0.0]])
    step = linalg.expm(a * dt_s)  # [[Ad, Bd], [0, 1]] of the held input
    ad, bd = step[:2, :2], step[:2, 2]
    # state x = (Na, ψ); ψ[k] = c (zI − Ad)^-1 Bd u as a transfer function in z^-1
    num, den = signal.ss2tf(ad, bd[:, None], np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    return signal.lfilter(num[0], den, np.asarray(u, dtype=float))


def asymmetric_first_order(u: np.ndarray, dt_s: float, tau_act_s: float, tau_deact_s: float) -> np.ndarray:
    """``dq/dt = (u − q)/τ``, ``τ = τ_act`` while ``u > q`` else ``τ_deact``, from rest.

    With ``u`` held over each sample, ``q`` moves monotonically towards ``u`` inside every run of constant
    input, so τ is constant over the run and each run is solved in closed form.

    Parameters
    ----------
    u : numpy.ndarray
        Input (0..1) at each sample.
    dt_s : float
        Sample interval [s].
    tau_act_s, tau_deact_s : float
        Activation and deactivation time constants [s], > 0.

    Returns
    -------
    numpy.ndarray
        ``q`` at each sample (dimensionless).
    """
    u = np.asarray(u, dtype=float)
    q = np.empty(u.size)
    edges = np.concatenate([[0], np.flatnonzero(np.diff(u)) + 1, [u.size]])
    start_value = 0.0
    for first, stop in zip(edges[:-1], edges[1:]):
        level = u[first]
        tau = tau_act_s if level > start_value else tau_deact_s
        steps = np.arange(stop - first + 1)
        run = level + (start_value - level) * np.exp(-steps * dt_s / tau)
        q[first:stop] = run[:-1]
        start_value = run[-1]
    return q
