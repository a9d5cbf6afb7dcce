"""Search a design space for the design that scores best against the envelope, within constraints.

1. **Sample** the variables' box with a scrambled Sobol sequence (or Latin hypercubes), ``budget``
   points drawn as a deterministic stream of chunks (:mod:`.sampling`).
2. **Evaluate** each chunk of :data:`EVAL_CHUNK` designs at once: the vectorized predictor
   (:func:`.batch.parameter_sets`) gives each design's fitted eq (1)/(2) constants, normalization,
   stroke and mass; the comparator's vectorized scorer
   (:func:`~actuator_design.work.compare.vectorized.score_parameter_sets`) scores them. The objective
   is the *unrounded* ranking score ``100 x mean(quality)``; a design is feasible when it meets every
   constraint. Each chunk is reduced at once to a :class:`~.stream.Summary` (counts, the
   :data:`TOP_K` best feasible samples, the Pareto fronts) merged into the running one, so memory
   is that of one chunk whatever the budget. With ``workers`` or ``scheduler`` the chunks are
   evaluated on Dask (:mod:`.distributed`), with the same result bit for bit.
3. **Refine** the best ``refine_starts`` distinct feasible samples (taken greedily by score from the
   top-k, each more than ``2 x`` :data:`SIMPLEX_STEP` from those taken) with bounded Nelder–Mead in
   the unit box, all starts together (:func:`.refine.nelder_mead_batch`), on the score minus an
   exterior penalty of ``1000 x`` the summed relative constraint violations (the score is only
   piecewise smooth — band maxima, bound margins — so a derivative-free method is used). A refined
   point is kept only when it is feasible and beats the best sample.
4. **Report** the best design (written as a design file), its criteria and constraint margins, the
   sensitivity of the score to each variable (central differences around the best design, 1 % of
   each range, one-sided at a bound: ``2 d`` evaluations, nothing kept from the samples) and the
   Pareto fronts of score against force at Lo and against stroke over the feasible samples and the
   best design.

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
from actuator_design.domain.presentation import Reporting
from actuator_design.errors import ValidationError
from actuator_design.work.compare.settings import CompareSettings
from actuator_design.work.compare.vectorized import VectorizedScorer
from actuator_design.work.design.batch import DesignBatch, parameter_sets
from actuator_design.work.design.predict import DesignPrediction, predict_design
from actuator_design.work.design.refine import nelder_mead_batch
from actuator_design.work.design.sampling import sample_unit, unit_chunks
from actuator_design.work.design.space import CONSTRAINTS, MAX_BUDGET, DesignSpace
from actuator_design.work.design.stream import FRONT_GOALS, Points, Summary, merge, summarize

#: Designs per evaluation chunk (one progress step). Measured here: 2.5e5 designs/s at 2048-4096,
#: 0.7e5/s at 8192 and more, where the predictor's (chunk x 81) velocity-grid temporaries leave the
#: cache.
EVAL_CHUNK = 4096
#: Feasible samples kept by score: the pool the refinement's distinct starts are taken from.
TOP_K = 4096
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


def _concat(parts: list[Evaluation]) -> Evaluation:
    if len(parts) == 1:
        return parts[0]
    return Evaluation(np.concatenate([p.values for p in parts]), np.concatenate([p.params for p in parts]),
                      np.concatenate([p.score for p in parts]),
                      {k: np.concatenate([p.metrics[k] for p in parts]) for k in parts[0].metrics},
                      np.concatenate([p.margins for p in parts]), parts[0].constraint_names)


def evaluate_samples(evaluator: Evaluator, unit: np.ndarray, progress: Progress | None = None) -> Evaluation:
    """Evaluate given unit-box samples in chunks of :data:`EVAL_CHUNK`, keeping every evaluation
    (memory grows with ``unit``; the search itself keeps only :func:`summarize_range`)."""
    parts = []
    for start in range(0, unit.shape[0], EVAL_CHUNK):
        parts.append(evaluator(evaluator.values(unit[start:start + EVAL_CHUNK])))
        if progress:
            progress("evaluate", min(start + EVAL_CHUNK, unit.shape[0]), unit.shape[0])
    return _concat(parts)


def summarize_range(evaluator: Evaluator, kind: str, seed: int, start: int, stop: int, k: int = TOP_K,
                    progress: Progress | None = None) -> Summary:
    """Draw samples ``start:stop`` of the stream, evaluate them chunk by chunk and reduce them.

    ``start`` is a multiple of :data:`EVAL_CHUNK`, so the chunks are those of any other split of the
    budget (the Dask tasks run this). ``progress("evaluate", done, stop - start)`` after each chunk.
    """
    summary = None
    for first, unit in unit_chunks(kind, len(evaluator.keys), seed, start, stop, EVAL_CHUNK):
        part = summarize(evaluator(evaluator.values(unit)), first, unit, k)
        summary = part if summary is None else merge(summary, part)
        if progress:
            progress("evaluate", first + unit.shape[0] - start, stop - start)
    return summary


def penalized(evaluator: Evaluator) -> Callable[[np.ndarray], np.ndarray]:
    """The refinement objective of unit-box points (n, d): ``-score + PENALTY x violation``, and
    ``10 x PENALTY`` where the prediction is undefined."""
    def objective(unit: np.ndarray) -> np.ndarray:
        ev = evaluator(evaluator.values(unit))
        return np.where(np.isfinite(ev.score), -ev.score + PENALTY * ev.violation, PENALTY * 10)
    return objective


def distinct_starts(top: Points, k: int) -> list[int]:
    """Positions in ``top`` (best first) of up to ``k`` starts, each more than ``2 x SIMPLEX_STEP``
    (max norm, unit box) from every better start taken."""
    chosen: list[int] = []
    for i in range(len(top)):
        if len(chosen) == k:
            break
        if all(np.max(np.abs(top.unit[i] - top.unit[j])) > 2 * SIMPLEX_STEP for j in chosen):
            chosen.append(i)
    return chosen


def refine_starts(evaluator: Evaluator, top: Points, k: int) -> tuple[np.ndarray, list[dict]]:
    """Batched Nelder–Mead from the distinct starts of ``top``; ``150 + 60 d`` steps per start.

    Returns
    -------
    (numpy.ndarray, list of dict)
        The end points (unit box, one row per start) and per start its start and end scores,
        feasibility, evaluations and steps.
    """
    chosen = distinct_starts(top, k)
    d = top.unit.shape[1]
    if not chosen:
        return np.empty((0, d)), []
    run = nelder_mead_batch(penalized(evaluator), top.unit[chosen], step=SIMPLEX_STEP, max_iterations=150 + 60 * d)
    end = evaluator(evaluator.values(run.x))
    rows = [{"start_score": float(top.score[i]), "end_score": float(end.score[n]), "feasible": bool(end.feasible[n]),
             "evaluations": int(run.evaluations[n]), "steps": int(run.iterations[n])} for n, i in enumerate(chosen)]
    return run.x, rows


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



def _front(points: Points, evaluator: Evaluator, quantity: str) -> dict:
    """A Pareto front for the report: at most :data:`PARETO_POINTS` points spread along it."""
    pick = np.arange(len(points))
    if pick.size > PARETO_POINTS:
        pick = np.unique(np.linspace(0, pick.size - 1, PARETO_POINTS).round().astype(int))
    values = evaluator.values(points.unit[pick])
    rows = [{"score": float(points.score[i]), quantity: float(points.other[i]),
             "values": {k: float(values[n, j]) for j, k in enumerate(evaluator.keys)}} for n, i in enumerate(pick)]
    competing = len({round(row["score"], 6) for row in rows}) > 1    # a trade, not ties of one score
    return {"goal": quantity, "competing": competing, "points": rows, "size": len(points),
            "note": (f"score and {quantity} compete: no design maximizes both" if competing else
                     f"score and {quantity} do not compete here: one design maximizes both" if len(rows) == 1 else
                     f"score and {quantity} do not compete here: the front's {len(rows)} designs tie on score")}



@dataclass(frozen=True, eq=False)
class SearchResult(Reporting):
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
        Its unrounded search score (evaluated alone: a design evaluated in a batch can differ in the
        last bits, from the BLAS kernel).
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
        Per start: start and end scores, feasibility, evaluations and simplex steps.
    prediction : DesignPrediction
        Full prediction and both comparator scores of the best design.
    valid : int
        Sampled designs whose prediction is defined.
    infeasible : dict
        Per constraint, the valid sampled designs that miss it.
    timings : dict
        Seconds per stage (``evaluate`` includes ``cluster``, the start of a Dask cluster, whose
        ``tasks`` are counted).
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
    valid: int = 0
    infeasible: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        return (f"SearchResult({self.space.name!r}: {self.evaluated} sampled, {self.feasible} feasible, "
                f"best score {self.best_score:.3f}, envelope {self.envelope!r})")

    def presentation(self) -> tuple:
        """The tables ``design search`` prints (:mod:`.search_presentation`)."""
        from actuator_design.work.design.search_presentation import search_items

        return search_items(self)

    def to_frame(self):
        """The sensitivity of the best design as a tidy DataFrame: one row per variable (value, range,
        derivative, score per 10 % of the range, elasticity)."""
        import pandas as pd

        return pd.DataFrame(self.sensitivity)

    def plot(self, ax=None, *, goal: str = "f0_n"):
        """The Pareto front of score against ``goal`` (``f0_n`` or ``stroke_mm``); returns the Axes."""
        from actuator_design.domain.plotting import axes
        from actuator_design.work.design.search_presentation import GOALS

        ax = axes(ax)
        points = self.pareto[goal]["points"]
        ax.plot([p[goal] for p in points], [p["score"] for p in points], "o-", ms=3, label="Pareto front")
        ax.plot([self.prediction.f_lo_n if goal == "f0_n" else self.prediction.stroke_m * 1e3], [self.best_score],
                "r*", ms=10, label="best design")
        ax.set(xlabel=GOALS[goal], ylabel="score (0-100)", title=f"{self.space.name}: score v. {GOALS[goal]}")
        ax.legend(fontsize="small")
        return ax

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"space": self.space.to_dict(), "envelope": self.envelope,
                "search": {"sampler": self.sampler, "budget": self.budget, "seed": self.seed,
                           "evaluated": self.evaluated, "valid": self.valid, "feasible": self.feasible,
                           "infeasible_by_constraint": self.infeasible,
                           "best_sample_score": self.best_sample_score, "refined_score": self.best_score,
                           "improved": self.improved, "refinement": self.refinement, "timings_s": self.timings},
                "best": {"design": self.best.to_dict(), "values": self.best_values, "score": self.best_score,
                         "margins": self.margins, "parameters": self.prediction.parameters,
                         "prediction": self.prediction.to_dict(samples=False)},
                "sensitivity": self.sensitivity, "pareto": self.pareto}




def _infeasible_message(summary: Summary, limits: dict) -> str:
    if not summary.valid:
        return "no sampled design has a defined prediction (is the threshold pressure above the maximum?)"
    met = {name: 1.0 - summary.violated[j] / summary.valid for j, name in enumerate(summary.constraint_names)}
    worst = min(met, key=met.get)
    unit = CONSTRAINTS[worst][2]
    return (f"no sampled design meets every constraint; {worst} = {limits[worst]:g} {unit} is met by "
            f"{100 * met[worst]:.1f}% of the designs (best reached {summary.best_value(worst):.4g} {unit}); "
            "relax it or widen the variable ranges")


def _summary(evaluator, cfg, budget, seed, workers, scheduler, progress, timings) -> Summary:
    if workers is None and scheduler is None:
        return summarize_range(evaluator, cfg.sampler, seed, 0, budget, TOP_K, progress)
    from actuator_design.work.design.distributed import summarize_on_dask

    return summarize_on_dask(evaluator, cfg.sampler, seed, budget, TOP_K, workers=workers, scheduler=scheduler,
                             progress=progress, timings=timings)


def _margins(evaluator: Evaluator, best_eval: Evaluation) -> dict:
    out = {}
    for j, name in enumerate(best_eval.constraint_names):
        quantity, _, unit_name = CONSTRAINTS[name]
        out[name] = {"limit": evaluator.limits[name], "value": float(best_eval.metrics[quantity][0]),
                     "unit": unit_name, "margin": float(best_eval.margins[0, j])}
    return out


def search_designs(space: DesignSpace, envelope=None, settings: CompareSettings | None = None, *,
                   budget: int | None = None, seed: int | None = None, progress: Progress | None = None,
                   workers: int | None = None, scheduler: str | None = None) -> SearchResult:
    """Run the search described in the module docstring.

    Parameters
    ----------
    space : DesignSpace
    envelope : Envelope, optional
        Default ``get_envelope("klute2002")``.
    settings : CompareSettings, optional
    budget, seed : int, optional
        Override the space's ``[search]`` settings (budget 16 to 2^30).
    progress : callable, optional
        ``progress(stage, done, total)`` with stages ``evaluate`` and ``refine``.
    workers, scheduler : optional
        Evaluate on a Dask ``LocalCluster`` of ``workers`` processes, or on the cluster at
        ``scheduler`` (or ``DASK_SCHEDULER_ADDRESS``); extra ``[dask]``. Same result as in-process.

    Returns
    -------
    SearchResult

    Raises
    ------
    ValidationError
        No sampled design meets the constraints (the message names the tightest one), or the budget
        is out of range.
    UsageError
        ``workers``/``scheduler`` without dask.distributed installed.
    """
    envelope = envelope or get_envelope("klute2002")
    cfg = space.settings
    budget = cfg.budget if budget is None else int(budget)
    seed = cfg.seed if seed is None else int(seed)
    if not 16 <= budget <= MAX_BUDGET:
        raise ValidationError(f"budget {budget} is out of range; sample 16 to 2^30 = {MAX_BUDGET} designs")
    evaluator = Evaluator(space, envelope, settings)
    timings = {}

    t0 = time.perf_counter()
    summary = _summary(evaluator, cfg, budget, seed, workers, scheduler, progress, timings)
    timings["evaluate"] = time.perf_counter() - t0
    if not summary.feasible:
        raise ValidationError(_infeasible_message(summary, evaluator.limits), source=space.source)
    best_unit, best_sample_score = summary.top.unit[0].copy(), float(summary.top.score[0])

    t0 = time.perf_counter()
    ends, refinement = refine_starts(evaluator, summary.top, cfg.refine_starts)
    better = [n for n, row in enumerate(refinement) if row["feasible"] and row["end_score"] > best_sample_score]
    if better:
        best_unit = ends[max(better, key=lambda n: refinement[n]["end_score"])]
    if progress and refinement:
        progress("refine", len(refinement), len(refinement))
    timings["refine"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    best_eval = evaluator(evaluator.values(best_unit)[None, :])
    best_score = float(best_eval.score[0])
    best_values = {k: float(best_eval.values[0, j]) for j, k in enumerate(evaluator.keys)}
    best_design = space.design_at(best_values, name=f"{space.name}-best")
    fronts = merge(summary, summarize(best_eval, budget, best_unit[None, :], summary.k)).fronts
    prediction = predict_design(best_design, envelope, settings)
    timings["report"] = time.perf_counter() - t0
    infeasible = {name: int(summary.violated[j]) for j, name in enumerate(summary.constraint_names)}
    return SearchResult(space=space, envelope=envelope.name, sampler=cfg.sampler, budget=budget, seed=seed,
                        evaluated=summary.evaluated, feasible=summary.feasible, best=best_design,
                        best_values=best_values, best_score=best_score, best_sample_score=best_sample_score,
                        improved=bool(better), margins=_margins(evaluator, best_eval),
                        sensitivity=sensitivity(evaluator, best_unit),
                        pareto={q: _front(fronts[q], evaluator, q) for q in FRONT_GOALS},
                        refinement=refinement, prediction=prediction, valid=summary.valid, infeasible=infeasible,
                        timings={k: round(v, 4) for k, v in timings.items()})


__all__ = ["search_designs", "summarize_range", "SearchResult", "Evaluator", "Evaluation", "evaluate_samples",
           "sample_unit", "sensitivity", "penalized", "refine_starts", "EVAL_CHUNK", "TOP_K"]
