"""Fit activation dynamics to the force rise after stimulation onset and the fall after it ends.

The force of one trial is modelled as ``F(t) = c + G · q(t − δ)`` with ``q`` from
:mod:`actuator_design.models.activation` driven by an input ``u`` in 0..1:

- ``stim train`` (a tetanus): ``u = 1`` from the first pulse to one pulse interval after the last;
- ``stim pulse`` (a twitch): ``u`` is the pulse itself;
- ``activation`` (a pressure step of a pneumatic muscle, a voltage step): the activation column (valve or
  pressure command) scaled to 0..1 between its first value and its maximum.

The time constants (log-parametrized) and the delay δ (electromechanical delay, 0..``max_delay_s``,
applied by linear interpolation) are fitted by ``scipy.optimize.least_squares`` from several starts; the
baseline ``c`` and gain ``G`` are solved by linear least squares at every step (variable projection).
Standard errors come from the Jacobian at the solution (residual variance × (JᵀJ)⁻¹).
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

from actuator_design.domain.physiology import ActivationFit, ActivationResult, muscle_criteria
from actuator_design.errors import FitError, ValidationError
from actuator_design.models import activation as act
from actuator_design.work.physiology.recording import Recording, recordings
from actuator_design.work.physiology.workloop import train_onsets

MODELS = ("two-stage", "first-order")
DRIVES = ("auto", "stim", "activation")
#: Starting time constants [s] tried for every parameter.
_STARTS_S = (0.003, 0.02, 0.1)


def drive_input(rec: Recording, drive: str = "auto") -> tuple[np.ndarray, str]:
    """The model input u (0..1) of a trial and what it was made from (see the module docstring)."""
    if drive == "activation" or (drive == "auto" and rec.stim is None and rec.activation is not None):
        if rec.activation is None:
            raise rec.fail("no activation column to drive the model; map one (mapping activation=CHANNEL)")
        a = rec.activation - rec.activation[0]
        if not np.max(a) > 0:
            raise rec.fail("the activation never rises above its first value: no step to fit")
        return np.clip(a / np.max(a), 0.0, 1.0), "activation"
    if rec.stim is None or not np.any(rec.stim > 0):
        raise rec.fail("no stimulus: activation dynamics need a stim channel or an activation column; "
                       "map one (mapping stim=CHANNEL)")
    high = (rec.stim >= 0.5 * np.max(rec.stim)).astype(float)
    onsets = train_onsets(rec.stim, 0)
    if onsets.size == 1:
        return high, "stim pulse"
    u = np.zeros(rec.stim.size)
    u[onsets[0]:min(onsets[-1] + int(np.median(np.diff(onsets))), u.size)] = 1.0
    return u, "stim train"


def _response(model: str, u: np.ndarray, dt: float, taus) -> np.ndarray:
    if model == "two-stage":
        return act.two_stage(u, dt, *taus)
    return act.asymmetric_first_order(u, dt, *taus)


def _projected(model, u, dt, time, force, params):
    """Residual [N], the linear coefficients (c, G) and the fitted force for log-τs and δ in ``params``."""
    q = _response(model, u, dt, np.exp(params[:-1]))
    q = np.interp(time - params[-1], time, q, left=0.0)
    design = np.column_stack([np.ones_like(q), q])
    coef, *_ = np.linalg.lstsq(design, force, rcond=None)
    fitted = design @ coef
    return force - fitted, coef, fitted


def _best_fit(model, u, dt, time, force, max_delay_s):
    best = None
    pairs = [(a, b) for a in _STARTS_S for b in _STARTS_S if model != "two-stage" or a <= b]  # ψ(τ1, τ2) = ψ(τ2, τ1)
    for start in pairs:
        x0 = np.concatenate([np.log(start), [0.5 * max_delay_s]])
        lower = np.concatenate([np.log([1e-4, 1e-4]), [0.0]])
        upper = np.concatenate([np.log([10.0, 10.0]), [max(max_delay_s, 1e-12)]])
        sol = optimize.least_squares(lambda p: _projected(model, u, dt, time, force, p)[0], x0,
                                     bounds=(lower, upper), x_scale=np.array([1.0, 1.0, 1e-3]))
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None or not best.success:
        raise FitError("the activation-dynamics fit did not converge; check the drive and the trial window")
    return best


def step_times(model: str, taus, dt: float) -> tuple[float, float]:
    """10–90 % rise and 90–10 % fall [s] of the model's response to a step held until it settles."""
    hold = int(np.ceil(12 * max(taus) / dt)) + 2
    u = np.concatenate([np.ones(hold), np.zeros(hold)])
    q = _response(model, u, dt, taus)
    top = q[hold]
    rise = (np.argmax(q >= 0.9 * top) - np.argmax(q >= 0.1 * top)) * dt
    tail = q[hold:]
    fall = (np.argmax(tail <= 0.1 * top) - np.argmax(tail <= 0.9 * top)) * dt
    return float(rise), float(fall)


def _names(model: str) -> tuple[str, str]:
    return ("tau1_s", "tau2_s") if model == "two-stage" else ("tau_act_s", "tau_deact_s")


def fit_trial(rec: Recording, model: str = "two-stage", drive: str = "auto", max_delay_s: float = 0.005,
              references=None) -> ActivationFit:
    """Fit one trial (see :func:`fit_activation`)."""
    u, made_from = drive_input(rec, drive)
    if model == "first-order" and made_from == "stim pulse":
        raise rec.fail("a single stimulus pulse is too short to resolve an activation time constant with the "
                       "first-order model; fit the two-stage model or record a tetanus")
    dt = 1.0 / rec.rate_hz
    sol = _best_fit(model, u, dt, rec.time - rec.time[0], rec.force, max_delay_s)
    resid, (c, gain), fitted = _projected(model, u, dt, rec.time - rec.time[0], rec.force, sol.x)
    taus = np.exp(sol.x[:-1])
    dof = max(rec.force.size - 4, 1)
    cov = np.linalg.pinv(sol.jac.T @ sol.jac) * float(resid @ resid) / dof
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    order = np.argsort(taus) if model == "two-stage" else np.arange(2)
    names = _names(model)
    rise, fall = step_times(model, taus, dt)
    total = float(np.sum((rec.force - rec.force.mean()) ** 2))
    return ActivationFit(
        source=rec.source, trial=rec.trial, model=model, drive=made_from,
        parameters_s={names[i]: float(taus[k]) for i, k in enumerate(order)},
        stderr_s={names[i]: float(taus[k] * se[k]) for i, k in enumerate(order)},
        delay_s=float(sol.x[-1]), baseline_n=float(c), gain_n=float(gain),
        rms_n=float(np.sqrt(np.mean(resid ** 2))), r_squared=1.0 - float(resid @ resid) / total if total else 0.0,
        samples=int(rec.force.size), rise_time_s=rise, fall_time_s=fall,
        criteria=muscle_criteria(rise, fall, references), trace=(rec.time, rec.force, fitted))


def fit_activation(table_or_path, *, model: str = "two-stage", drive: str = "auto", max_delay_s: float = 0.005,
                   format=None, mapping=None, profile=None) -> ActivationResult:
    """Fit activation time constants to every trial's force and compare them with skeletal muscle.

    Parameters
    ----------
    table_or_path : path-like, pandas.DataFrame, or a list of them
        Twitch or tetanus recordings (with ``stim``), or pressure/voltage steps (with ``activation``).
    model : {"two-stage", "first-order"}
        ``τ1 dNa/dt + Na = u, τ2 dψ/dt + ψ = Na`` (fits τ1 ≤ τ2), or first order with separate activation
        and deactivation time constants.
    drive : {"auto", "stim", "activation"}
        The input: the stim channel, or the activation column (auto: stim when there is one).
    max_delay_s : float
        Largest electromechanical delay fitted [s].
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench`.

    Returns
    -------
    ActivationResult
        One :class:`ActivationFit` per trial, each with its criteria against the cited muscle values.
    """
    if model not in MODELS:
        raise ValidationError(f"unknown activation model {model!r}; use one of {', '.join(MODELS)}")
    if drive not in DRIVES:
        raise ValidationError(f"unknown drive {drive!r}; use one of {', '.join(DRIVES)}")
    items = table_or_path if isinstance(table_or_path, (list, tuple)) else [table_or_path]
    fits = [fit_trial(rec, model, drive, max_delay_s)
            for item in items for rec in recordings(item, format=format, mapping=mapping, profile=profile)]
    return ActivationResult(fits=tuple(fits))
