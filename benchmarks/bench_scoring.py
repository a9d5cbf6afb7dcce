"""Envelope scoring benchmark: many parameter sets in one vectorized call against a per-set loop.

The scalar comparator (:func:`actuator_design.work.compare.score.score_candidate`) is the obvious
alternative; it is timed on a small sample and its per-set cost extrapolated, in the same run.
"""

from __future__ import annotations

import numpy as np

from benchmarks.harness import Measurement, time_call

LOWER = [-13.5, 9.0, -14.0, 0.12, 0.12, 1.2]
UPPER = [-4.5, 28.2, -3.5, 0.41, 0.41, 1.8]


def scratch_memory_mb(scorer, sets) -> tuple[float, float]:
    """Peak traced allocation of one scorer call beyond its result arrays, and the result size [MB]."""
    import tracemalloc

    tracemalloc.start()
    try:
        result = scorer(sets)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    kept = sum(a.nbytes for a in (result.passed, result.value, result.margin, result.quality, result.score))
    return (peak - kept) / 2**20, kept / 2**20


def run(n_sets: int, *, repeats: int) -> list[Measurement]:
    """Score ``n_sets`` random parameter sets (k1, k2, k3, a_rel, b_rel, eccentric asymptote)."""
    from actuator_design.domain.candidate import Candidate, ForceLengthParameters, ForceVelocityParameters
    from actuator_design.domain.envelope import get_envelope
    from actuator_design.work.compare.score import score_candidate
    from actuator_design.work.compare.vectorized import VectorizedScorer

    envelope = get_envelope("klute2002")
    rng = np.random.default_rng(0)
    sets = rng.uniform(LOWER, UPPER, (n_sets, 6))
    scorer = VectorizedScorer(envelope)
    t, r = time_call(lambda: scorer(sets), repeats=repeats)
    out = [Measurement("envelope scoring", "vectorized scorer, one call", n_sets, t, r,
                       note=f"{n_sets / t:,.0f} sets/s (target >= 2e6/s)")]
    for n in (n_sets, 4 * n_sets):
        scratch, result = scratch_memory_mb(scorer, rng.uniform(LOWER, UPPER, (n, 6)))
        out.append(Measurement("envelope scoring", "scratch memory beyond the result arrays", n, 0.0, 1,
                               note=f"{scratch:.0f} MB of temporaries (result {result:.0f} MB); target <= 64 MB"))
    sample = sets[:50]

    def scalar_loop():
        for k1, k2, k3, a, b, asym in sample:
            score_candidate(Candidate("c", ForceLengthParameters(k1, k2, k3),
                                      ForceVelocityParameters(a, b, asym)), envelope)

    t_loop, r = time_call(scalar_loop, repeats=1)
    per_set = t_loop / len(sample)
    out.append(Measurement("envelope scoring", "scalar comparator in a loop (extrapolated)", n_sets,
                           per_set * n_sets, r, ratio_to="vectorized", ratio=per_set * n_sets / t,
                           note=f"{1 / per_set:,.0f} sets/s, timed on {len(sample)} sets"))
    return out
