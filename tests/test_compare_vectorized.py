"""The vectorized scorer agrees with the scalar scorer, criterion by criterion."""

import numpy as np
import pytest

from actuator_design.domain.candidate import Candidate, ForceLengthParameters, ForceVelocityParameters
from actuator_design.domain.envelope import envelope_from_selection, get_envelope
from actuator_design.domain.literature import load_literature
from actuator_design.errors import ValidationError
from actuator_design.work.compare.score import score_candidate
from actuator_design.work.compare.settings import CompareSettings
from actuator_design.work.compare.vectorized import score_parameter_sets

GRID_STEP = 0.5 / 500      # spacing of the scalar scorer's band grid [L/Lo and V/VLo]


def _random_sets(n, seed):
    """Half near literature rows (so that some pass), half anywhere around the eq 3 box."""
    rng = np.random.default_rng(seed)
    db = load_literature()
    fl = np.array([[r.parameters[p] for p in ("k1", "k2", "k3")] for r in db.table(1)])
    fv = np.array([[r.parameters[p] for p in ("a_rel", "b_rel")] for r in db.table(2)])
    near = np.hstack([fl[rng.integers(0, len(fl), n // 2)] + rng.normal(0, 0.05, (n // 2, 3)),
                      fv[rng.integers(0, len(fv), n // 2)] + rng.normal(0, 0.01, (n // 2, 2)),
                      rng.uniform(1.0, 2.0, (n // 2, 1))])
    wide = rng.uniform([-16, 7, -16, 0.05, 0.05, 1.0], [-2, 30, -2, 0.9, 0.9, 2.0], (n - n // 2, 6))
    return np.vstack([near, wide])


def _slope_bound(k1, k2, a_rel, b_rel):
    """Upper bound of |d excursion / dx| on the range: candidate slope plus the steepest band row."""
    fl = abs(2 * k1) * 1.2 + abs(k2) + 2 * 13.43 * 1.2 + 28.23
    fv = (1 + abs(a_rel)) / b_rel + 1.41 / 0.12
    return fl, fv


@pytest.mark.parametrize("precision", ["printed", "exact"])
def test_agrees_with_scalar_scorer(precision):
    env = get_envelope("klute2002")
    settings = CompareSettings(precision=precision)
    sets = _random_sets(240, seed=7)
    vec = score_parameter_sets(sets, env, settings)
    assert set(vec.verdict) >= {"pass", "fail"}
    for i, (k1, k2, k3, a, b, asym) in enumerate(sets):
        s = score_candidate(Candidate("c", ForceLengthParameters(k1, k2, k3), ForceVelocityParameters(a, b, asym)),
                            env, settings)
        assert tuple(c.name for c in s.criteria) == vec.names
        tol_fl, tol_fv = (GRID_STEP * L for L in _slope_bound(k1, k2, a, b))
        near_threshold = False
        for j, c in enumerate(s.criteria):
            tol = tol_fl if c.name == "force_length.band.excursion" else \
                tol_fv if c.name == "force_velocity.band.excursion" else 1e-6
            v = vec.value[i, j]
            if c.value is None:
                assert np.isnan(v), c.name
                continue
            # the grid can only miss the true maximum, never exceed it
            assert v == pytest.approx(c.value, abs=tol), c.name
            if c.name.endswith("band.excursion"):
                assert c.value <= v + 1e-9
            if c.margin is not None and abs(c.margin) <= tol:
                near_threshold = True
                continue
            assert vec.passed[i, j] == {True: 1, False: 0, None: -1}[c.passed], c.name
        if not near_threshold:
            assert vec.verdict[i] == s.verdict
            assert abs(vec.score[i] - s.score) <= 0.1 + 100 * max(tol_fl, tol_fv) / 0.1 / len(vec.names)


def test_five_columns_leave_eccentric_not_assessed():
    env = get_envelope("klute2002")
    vec = score_parameter_sets([[-6.25, 12.5, -5.25, 0.224, 0.224]], env)
    assert vec.passed[0, vec.column("eccentric.asymptote")] == -1
    assert vec.verdict[0] == "incomplete"
    full = score_parameter_sets([[-6.25, 12.5, -5.25, 0.224, 0.224, 1.3]], env)
    assert full.verdict[0] == "pass" and full.score[0] == 100.0


def test_undefined_hill_law_fails():
    vec = score_parameter_sets([[-6.25, 12.5, -5.25, 0.3, -0.2, 1.3]], get_envelope("klute2002"))
    for name in ("force_velocity.band.excursion", "force_velocity.sanity.non_negative",
                 "force_velocity.sanity.decreasing"):
        assert vec.passed[0, vec.column(name)] == 0


def test_force_length_only_envelope():
    env = envelope_from_selection(load_literature(), ids=["t1-rat1", "t1-human4"])
    vec = score_parameter_sets(np.array([[-6.25, 12.5, -5.25, 0.2, 0.2]]), env)
    assert all(n.startswith("force_length") for n in vec.names)
    s = score_candidate(Candidate("c", ForceLengthParameters(-6.25, 12.5, -5.25)), env)
    assert tuple(c.name for c in s.criteria) == vec.names
    assert vec.verdict[0] == s.verdict


@pytest.mark.parametrize("bad", [np.zeros((3, 4)), np.zeros((2, 7)), [[np.nan, 1, 1, 1, 1]]])
def test_bad_shapes_and_values_raise(bad):
    with pytest.raises(ValidationError):
        score_parameter_sets(bad, get_envelope("klute2002"))


def _scratch_bytes(scorer, sets):
    import tracemalloc

    tracemalloc.start()
    try:
        result = scorer(sets)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    kept = sum(a.nbytes for a in (result.passed, result.value, result.margin, result.quality, result.score))
    return peak - kept


def test_scratch_memory_does_not_grow_with_the_number_of_sets():
    from actuator_design.work.compare.vectorized import CHUNK, VectorizedScorer

    scorer = VectorizedScorer(get_envelope("klute2002"))
    small = _scratch_bytes(scorer, _random_sets(2 * CHUNK, 1))
    large = _scratch_bytes(scorer, _random_sets(6 * CHUNK, 2))
    assert large < 1.15 * small + (1 << 20), (small, large)
    assert large < 64 * 2**20


def test_non_finite_set_in_a_later_chunk_is_named():
    from actuator_design.work.compare.vectorized import CHUNK

    sets = _random_sets(CHUNK + 10, 3)
    sets[CHUNK + 4, 3] = np.nan
    with pytest.raises(ValidationError, match=f"parameter set {CHUNK + 4} has a NaN"):
        score_parameter_sets(sets, get_envelope("klute2002"))
