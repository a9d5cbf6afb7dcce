"""Search a design space for the design that scores best against the envelope, within constraints.

1. **Sample** the variables' box with a scrambled Sobol sequence (or a Latin hypercube),
   ``budget`` points (:mod:`scipy.stats.qmc`).
2. **Evaluate** every point at once: the vectorized predictor (:func:`.batch.parameter_sets`) gives
   each design's fitted eq (1)/(2) constants, normalization, stroke and mass; the comparator's
   vectorized scorer (:func:`~actuator_design.work.compare.vectorized.score_parameter_sets`) scores
   them. The objective is the *unrounded* ranking score ``100 x mean(quality)``; a design is
   feasible when it meets every constraint.
3. **Refine** the best ``refine_starts`` distinct feasible samples with bounded Nelder–Mead
   (:func:`scipy.optimize.minimize`) in the unit box, on the score minus an exterior penalty of
   ``1000 x`` the summed relative constraint violations (the score is only piecewise smooth — band
   maxima, bound margins — so a derivative-free method is used). A refined point is kept only when it
   is feasible and beats the best sample.
4. **Report** the best design (written as a design file), its criteria and constraint margins, the
   sensitivity of the score to each variable (central differences, 1 % of each range, one-sided at
   a bound) and the Pareto fronts of score against force at Lo and against stroke over the feasible
   samples.

The objective is the score of the fitted constants (the ``parameter_score`` of
:func:`.predict.predict_design`); the result also carries the full prediction of the best design,
whose sampled-curve score judges the curves themselves.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from actuator_design.domain.design import Design
from actuator_design.domain.envelope import get_envelope
from actuator_design.errors import ValidationError
from actuator_design.work.compare.settings import CompareSettings
from actuator_design.work.compare.vectorized import VectorizedScorer
from actuator_design.work.design.batch import DesignBatch, parameter_sets
from actuator_design.work.design.predict import DesignPrediction, predict_design
from actuator_design.work.design.space import CONSTRAINTS, DesignSpace

#: Designs per evaluation chunk (one progress step).
EVAL_CHUNK = 16384
#: Weight of the relative constraint violation in the refinement objective [score points].
PENALTY = 1000.0
#: Unit-box step of the sensitivity differences and the refinement's initial simplex.
SENSITIVITY_STEP = 0.01
SIMPLEX_STEP = 0.05
#: Largest number of points listed per Pareto front.
PARETO_POINTS = 25

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True, eq=False)
class Evaluation:
    """N evaluated designs.

    Attributes
    ----------
    values : numpy.ndarray, shape (N, d)
        Variable values, in their keys' units.
    params : numpy.ndarray, shape (N, 6)
        Fitted ``k1, k2, k3, a_rel, b_rel, eccentric``.
    score : numpy.ndarray, shape (N,)
        Unrounded ranking score (NaN where the prediction is undefined).
    metrics : dict of numpy.ndarray
        ``f0_n, stroke_mm, contraction, mass_g, v0_mm_s``.
    margins : numpy.ndarray, shape (N, c)
        Relative constraint margins (>= 0 met), in the order of ``constraint_names``.
    constraint_names : tuple of str
    """

    values: np.ndarray
    params: np.ndarray
    score: np.ndarray
    metrics: dict
    margins: np.ndarray
    constraint_names: tuple[str, ...]

    @property
    def valid(self) -> np.ndarray:
        """Designs whose prediction is defined (positive FLo, finite constants)."""
        return np.isfinite(self.score)

    @property
    def feasible(self) -> np.ndarray:
        """Valid designs that meet every constraint."""
        ok = self.valid
        if self.margins.size:
            ok = ok & (self.margins >= 0).all(axis=1)
        return ok

    @property
    def violation(self) -> np.ndarray:
        """Summed relative constraint violation (0 when feasible)."""
        if not self.margins.size:
            return np.zeros(self.score.shape)
        return np.maximum(-self.margins, 0.0).sum(axis=1)


class Evaluator:
    """Vectorized predictor + scorer of the designs of one space.

    Parameters
    ----------
    space : DesignSpace
    envelope : Envelope
    settings : CompareSettings, optional
    """

    def __init__(self, space: DesignSpace, envelope, settings: CompareSettings | None = None):
        self.space = space
        self.envelope = envelope
        self.scorer = VectorizedScorer(envelope, settings)
        self.keys = tuple(v.key for v in space.variables)
        self.lower = np.array([v.lower for v in space.variables])
        self.upper = np.array([v.upper for v in space.variables])
        self.limits = space.constraints.active()
        self.evaluations = 0

    def values(self, unit: np.ndarray) -> np.ndarray:
        """Unit-box points -> variable values."""
        return self.lower + (self.upper - self.lower) * np.clip(unit, 0.0, 1.0)

    def __call__(self, values: np.ndarray) -> Evaluation:
        """Evaluate the designs at ``values`` (N x d, variable units)."""
        values = np.atleast_2d(np.asarray(values, dtype=float))
        self.evaluations += values.shape[0]
        columns = dict(self.space.base_values)
        columns.update({k: values[:, i] for i, k in enumerate(self.keys)})
        batch = DesignBatch.from_values(columns)
        with np.errstate(all="ignore"):
            params, norm = parameter_sets(batch, self.envelope.length_range)
        valid = np.isfinite(params).all(axis=1) & (norm.f_lo_n > 0) & np.isfinite(norm.v_lo_m_s)
        scored = self.scorer(np.where(valid[:, None], params, 0.0))
        score = np.where(valid, 100.0 * scored.quality.mean(axis=1), np.nan)
        metrics = {"f0_n": norm.f_lo_n, "stroke_mm": norm.stroke_m * 1e3, "contraction": norm.contraction,
                   "mass_g": batch.mass_kg * 1e3, "v0_mm_s": norm.v_lo_m_s * 1e3}
        names = tuple(self.limits)
        margins = np.empty((values.shape[0], len(names)))
        for j, name in enumerate(names):
            quantity, sense, _ = CONSTRAINTS[name]
            limit = self.limits[name]
            margins[:, j] = sense * (metrics[quantity] - limit) / limit
        return Evaluation(values, params, score, metrics, margins, names)


def _sampler(kind: str, d: int, seed: int):
    from scipy.stats import qmc

    cls = qmc.Sobol if kind == "sobol" else qmc.LatinHypercube
    generator = np.random.default_rng(seed)
    try:
        return cls(d, rng=generator)
    except TypeError:          # scipy < 1.15 names it seed
        return cls(d, seed=generator)


def sample_unit(kind: str, n: int, d: int, seed: int) -> np.ndarray:
    """``n`` points of the unit box ``[0, 1]^d``: scrambled Sobol (the first n of 2^ceil(log2 n)) or LHS."""
    sampler = _sampler(kind, d, seed)
    if kind == "sobol":
        return sampler.random_base2(max(int(math.ceil(math.log2(n))), 1))[:n]
    return sampler.random(n)


def _concat(parts: list[Evaluation]) -> Evaluation:
    if len(parts) == 1:
        return parts[0]
    return Evaluation(np.concatenate([p.values for p in parts]), np.concatenate([p.params for p in parts]),
                      np.concatenate([p.score for p in parts]),
                      {k: np.concatenate([p.metrics[k] for p in parts]) for k in parts[0].metrics},
                      np.concatenate([p.margins for p in parts]), parts[0].constraint_names)


def evaluate_samples(evaluator: Evaluator, unit: np.ndarray, progress: Progress | None = None) -> Evaluation:
    """Evaluate unit-box samples in chunks of :data:`EVAL_CHUNK`, reporting progress."""
    parts = []
    for start in range(0, unit.shape[0], EVAL_CHUNK):
        parts.append(evaluator(evaluator.values(unit[start:start + EVAL_CHUNK])))
        if progress:
            progress("evaluate", min(start + EVAL_CHUNK, unit.shape[0]), unit.shape[0])
    return _concat(parts)


def _objective(evaluator: Evaluator):
    def f(x):
        ev = evaluator(evaluator.values(np.asarray(x))[None, :])
        s = ev.score[0]
        if not math.isfinite(s):
            return PENALTY * 10
        return -s + PENALTY * float(ev.violation[0])
    return f


def _starts(ev: Evaluation, unit: np.ndarray, k: int) -> list[int]:
    order = np.flatnonzero(ev.feasible)
    order = order[np.argsort(-ev.score[order], kind="stable")]
    chosen: list[int] = []
    for i in order:
        if len(chosen) == k:
            break
        if all(np.max(np.abs(unit[i] - unit[j])) > 2 * SIMPLEX_STEP for j in chosen):
            chosen.append(int(i))
    return chosen


def _simplex(x0: np.ndarray) -> np.ndarray:
    d = x0.size
    pts = [x0]
    for i in range(d):
        p = x0.copy()
        p[i] = x0[i] + SIMPLEX_STEP if x0[i] + SIMPLEX_STEP <= 1 else x0[i] - SIMPLEX_STEP
        pts.append(p)
    return np.array(pts)


def refine(evaluator: Evaluator, x0: np.ndarray, max_evaluations: int | None = None):
    """Bounded Nelder–Mead from unit-box point ``x0`` on the penalized score.

    Returns
    -------
    (numpy.ndarray, int)
        The end point (unit box) and the evaluations used.
    """
    from scipy.optimize import minimize

    d = x0.size
    before = evaluator.evaluations
    res = minimize(_objective(evaluator), x0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * d,
                   options={"initial_simplex": _simplex(x0), "maxfev": max_evaluations or 150 + 60 * d,
                            "xatol": 1e-5, "fatol": 1e-7})
    return np.clip(res.x, 0.0, 1.0), evaluator.evaluations - before


def _finite(value) -> float | None:
    """A float, or None when NaN/inf (a neighbour whose prediction is undefined)."""
    value = float(value)
    return value if math.isfinite(value) else None


def sensitivity(evaluator: Evaluator, unit: np.ndarray) -> list[dict]:
    """Central differences of the score around ``unit`` (one-sided at a bound), per variable.

    Each entry: ``key``, ``value``, ``step``, ``score_minus``, ``score_plus``, ``derivative`` (score
    points per unit of the variable), ``per_tenth_of_range`` (score change for a 10 % move across the
    range), ``elasticity`` (relative change of score per relative change of the value) and whether
    the two neighbours are feasible.
    """
    d = unit.size
    pts = []
    for i in range(d):
        lo, hi = unit.copy(), unit.copy()
        lo[i] = max(unit[i] - SENSITIVITY_STEP, 0.0)
        hi[i] = min(unit[i] + SENSITIVITY_STEP, 1.0)
        pts += [lo, hi]
    ev = evaluator(evaluator.values(np.array(pts)))
    centre = evaluator(evaluator.values(unit[None, :]))
    s0 = float(centre.score[0])
    out = []
    for i, var in enumerate(evaluator.space.variables):
        v_lo, v_hi = ev.values[2 * i, i], ev.values[2 * i + 1, i]
        s_lo, s_hi = float(ev.score[2 * i]), float(ev.score[2 * i + 1])
        deriv = (s_hi - s_lo) / (v_hi - v_lo)
        value = float(centre.values[0, i])
        out.append({"key": var.key, "value": value, "step": float((v_hi - v_lo) / 2),
                    "score_minus": _finite(s_lo), "score_plus": _finite(s_hi), "derivative": _finite(deriv),
                    "per_tenth_of_range": _finite(deriv * 0.1 * (var.upper - var.lower)),
                    "elasticity": _finite(deriv * value / s0) if s0 else None,
                    "neighbours_feasible": bool(ev.feasible[2 * i] and ev.feasible[2 * i + 1])})
    return out


def pareto_front(score: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Indices of the points not dominated when maximizing both ``score`` and ``other``, by
    increasing ``other`` (hence decreasing score)."""
    order = np.lexsort((-score, -other))            # by other desc, then score desc
    best = -np.inf
    keep = []
    for i in order:
        if score[i] > best:
            keep.append(i)
            best = score[i]
    return np.array(keep[::-1], dtype=int)


def _front(ev: Evaluation, quantity: str, keys) -> dict:
    idx = np.flatnonzero(ev.feasible)
    front = idx[pareto_front(ev.score[idx], ev.metrics[quantity][idx])]
    if front.size > PARETO_POINTS:
        front = front[np.unique(np.linspace(0, front.size - 1, PARETO_POINTS).round().astype(int))]
    points = [{"score": float(ev.score[i]), quantity: float(ev.metrics[quantity][i]),
               "values": {k: float(ev.values[i, j]) for j, k in enumerate(keys)}} for i in front]
    return {"goal": quantity, "competing": len(points) > 1, "points": points,
            "note": (f"score and {quantity} compete: no design maximizes both" if len(points) > 1 else
                     f"score and {quantity} do not compete here: one design maximizes both")}


@dataclass(frozen=True, eq=False)
class SearchResult:
    """Outcome of :func:`search_designs`.

    Attributes
    ----------
    space : DesignSpace
    envelope : str
    sampler, budget, seed
        As run.
    evaluated, feasible : int
        Sampled designs and how many met the constraints.
    best : Design
        The best design (a valid design file via :func:`~actuator_design.domain.design.design_to_toml`).
    best_values : dict
        Its variable values.
    best_score : float
        Its unrounded search score.
    best_sample_score : float
        The best score among the samples.
    improved : bool
        True when the refinement beat every sample.
    margins : dict
        Per constraint: limit, value, unit and relative margin.
    sensitivity : list of dict
        See :func:`sensitivity`.
    pareto : dict
        Fronts ``f0_n`` and ``stroke_mm``.
    refinement : list of dict
        Per start: start and end scores, evaluations.
    prediction : DesignPrediction
        Full prediction and both comparator scores of the best design.
    timings : dict
        Seconds per stage.
    """

    space: DesignSpace
    envelope: str
    sampler: str
    budget: int
    seed: int
    evaluated: int
    feasible: int
    best: Design
    best_values: dict
    best_score: float
    best_sample_score: float
    improved: bool
    margins: dict
    sensitivity: list
    pareto: dict
    refinement: list
    prediction: DesignPrediction
    timings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"space": self.space.to_dict(), "envelope": self.envelope,
                "search": {"sampler": self.sampler, "budget": self.budget, "seed": self.seed,
                           "evaluated": self.evaluated, "feasible": self.feasible,
                           "best_sample_score": self.best_sample_score, "refined_score": self.best_score,
                           "improved": self.improved, "refinement": self.refinement, "timings_s": self.timings},
                "best": {"design": self.best.to_dict(), "values": self.best_values, "score": self.best_score,
                         "margins": self.margins, "parameters": self.prediction.parameters,
                         "prediction": self.prediction.to_dict(samples=False)},
                "sensitivity": self.sensitivity, "pareto": self.pareto}


def _infeasible_message(ev: Evaluation, limits: dict) -> str:
    if not ev.valid.any():
        return "no sampled design has a defined prediction (is the threshold pressure above the maximum?)"
    met = {name: float((ev.margins[ev.valid, j] >= 0).mean()) for j, name in enumerate(ev.constraint_names)}
    worst = min(met, key=met.get)
    quantity, sense, unit = CONSTRAINTS[worst]
    values = ev.metrics[quantity][ev.valid]
    reach = values.max() if sense > 0 else values.min()
    return (f"no sampled design meets every constraint; {worst} = {limits[worst]:g} {unit} is met by "
            f"{100 * met[worst]:.1f}% of the designs (best reached {reach:.4g} {unit}); relax it or widen "
            "the variable ranges")


def search_designs(space: DesignSpace, envelope=None, settings: CompareSettings | None = None, *,
                   budget: int | None = None, seed: int | None = None,
                   progress: Progress | None = None) -> SearchResult:
    """Run the search described in the module docstring.

    Parameters
    ----------
    space : DesignSpace
    envelope : Envelope, optional
        Default ``get_envelope("klute2002")``.
    settings : CompareSettings, optional
    budget, seed : int, optional
        Override the space's ``[search]`` settings.
    progress : callable, optional
        ``progress(stage, done, total)`` with stages ``evaluate`` and ``refine``.

    Returns
    -------
    SearchResult

    Raises
    ------
    ValidationError
        No sampled design meets the constraints (the message names the tightest one).
    """
    envelope = envelope or get_envelope("klute2002")
    cfg = space.settings
    budget = cfg.budget if budget is None else int(budget)
    seed = cfg.seed if seed is None else int(seed)
    if budget < 16:
        raise ValidationError(f"budget {budget} is too small; sample at least 16 designs")
    evaluator = Evaluator(space, envelope, settings)
    keys = evaluator.keys
    timings = {}

    t0 = time.perf_counter()
    unit = sample_unit(cfg.sampler, budget, len(keys), seed)
    ev = evaluate_samples(evaluator, unit, progress)
    timings["evaluate"] = time.perf_counter() - t0
    if not ev.feasible.any():
        raise ValidationError(_infeasible_message(ev, evaluator.limits), source=space.source)
    feasible_scores = np.where(ev.feasible, ev.score, -np.inf)
    i_best = int(np.argmax(feasible_scores))
    best_unit, best_score = unit[i_best].copy(), float(ev.score[i_best])
    best_sample_score = best_score

    t0 = time.perf_counter()
    refinement = []
    starts = _starts(ev, unit, cfg.refine_starts)
    for n, i in enumerate(starts):
        x, used = refine(evaluator, unit[i])
        end = evaluator(evaluator.values(x)[None, :])
        ok = bool(end.feasible[0])
        s = float(end.score[0])
        refinement.append({"start_score": float(ev.score[i]), "end_score": s, "feasible": ok, "evaluations": used})
        if ok and s > best_score:
            best_unit, best_score = x, s
        if progress:
            progress("refine", n + 1, len(starts))
    timings["refine"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    best_eval = evaluator(evaluator.values(best_unit)[None, :])
    best_values = {k: float(best_eval.values[0, j]) for j, k in enumerate(keys)}
    best_design = space.design_at(best_values, name=f"{space.name}-best")
    margins = {}
    for j, name in enumerate(best_eval.constraint_names):
        quantity, _, unit_name = CONSTRAINTS[name]
        margins[name] = {"limit": evaluator.limits[name], "value": float(best_eval.metrics[quantity][0]),
                         "unit": unit_name, "margin": float(best_eval.margins[0, j])}
    sens = sensitivity(evaluator, best_unit)
    everything = _concat([ev, best_eval])
    pareto = {q: _front(everything, q, keys) for q in ("f0_n", "stroke_mm")}
    prediction = predict_design(best_design, envelope, settings)
    timings["report"] = time.perf_counter() - t0
    return SearchResult(space=space, envelope=envelope.name, sampler=cfg.sampler, budget=budget, seed=seed,
                        evaluated=int(unit.shape[0]), feasible=int(ev.feasible.sum()), best=best_design,
                        best_values=best_values, best_score=best_score, best_sample_score=best_sample_score,
                        improved=best_score > best_sample_score, margins=margins, sensitivity=sens,
                        pareto=pareto, refinement=refinement, prediction=prediction,
                        timings={k: round(v, 4) for k, v in timings.items()})


__all__ = ["search_designs", "SearchResult", "Evaluator", "Evaluation", "evaluate_samples", "sample_unit",
           "refine", "sensitivity", "pareto_front"]
