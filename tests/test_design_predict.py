"""Design prediction: normalization, curves and fitted constants against closed forms and scipy, and
Klute et al.'s (2002) qualitative finding on McKibben muscles with and without a hydraulic damper."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, lsq_linear

from actuator_design.domain.design import design_from_mapping
from actuator_design.domain.envelope import get_envelope
from actuator_design.models.mckibben import chou_hannaford_force
from actuator_design.resources import data_file
from actuator_design.work.compare.vectorized import score_parameter_sets
from actuator_design.work.design.batch import (
    HILL_BOUNDS, VELOCITY_GRID, DesignBatch, hill_constants, parameter_sets, trapezoid_weights,
)
from actuator_design.work.design.predict import part_quality, predict_design, predict_design_file


def _design(damper=None, friction=0.05, angle=22.0, k=1.0, vmax=1500.0):
    data = {"muscle": {"rest_length_mm": 300.0, "diameter_mm": 14.0, "braid_angle_deg": angle,
                       "correction_factor": k, "threshold_pressure_kpa": 20.0},
            "drive": {"max_pressure_kpa": 500.0, "max_velocity_mm_s": vmax},
            "friction": {"coefficient": friction, "smoothing_velocity_mm_s": 5.0}}
    if damper:
        data["damper"] = damper
    return design_from_mapping(data, name="test")


ORIFICE = {"type": "orifice", "piston_area_mm2": 314.0, "orifice_area_mm2": 4.0}


@pytest.fixture(scope="module")
def examples():
    paths = {n: Path(str(data_file("designs", f"{n}_mckibben.toml"))) for n in ("bare", "damped")}
    return {n: predict_design_file(p) for n, p in paths.items()}


def test_force_at_rest_length_by_hand():
    """FLo = pi r0^2 (Pmax - p_th) (3/tan^2 a0 - 1/sin^2 a0): 7 mm radius, 480 kPa, 22 degrees."""
    p = predict_design(_design())
    a0 = math.radians(22.0)
    expected = math.pi * 0.007 ** 2 * 480e3 * (3 / math.tan(a0) ** 2 - 1 / math.sin(a0) ** 2)
    assert p.f_lo_n == pytest.approx(expected, rel=1e-12)
    assert p.lo_m == 0.3
    assert p.contraction == pytest.approx(1 - 1 / (math.sqrt(3) * math.cos(a0)), rel=1e-12)
    assert p.stroke_m == pytest.approx(0.3 * p.contraction, rel=1e-12)


def test_ideal_muscle_curve_equals_chou_hannaford():
    """With k = 1 the predicted force-length curve is Chou & Hannaford's F = P (3L^2 - B^2)/(4 pi N^2)
    with the design's derived thread length and turns (to 1e-9 FLo)."""
    design = _design(angle=20.0)
    p = predict_design(design)
    l = p.force_length.x
    B, N = design.muscle.thread_length_m, design.muscle.turn_count
    ch = chou_hannaford_force(l * 0.3, 480e3, B, N)
    np.testing.assert_allclose(p.force_length.f, np.maximum(ch, 0) / p.f_lo_n, atol=1e-9)


def test_force_length_constants_are_the_tondu_lopez_quadratic():
    """Where the braid does not go slack, f(l) = A (k l + 1 - k)^2 - B exactly, A = a/(a-b), B = b/(a-b):
    the eq (1) fit must return k1 = A k^2, k2 = 2 A k (1 - k), k3 = A (1 - k)^2 - B (to 1e-9)."""
    k, a0 = 1.2, math.radians(20.0)
    a, b = 3 / math.tan(a0) ** 2, 1 / math.sin(a0) ** 2
    A, Bq = a / (a - b), b / (a - b)
    p = predict_design(_design(angle=20.0, k=k))
    assert p.contraction > 0.3                      # no slack zone over 0.7-1
    expected = (A * k * k, 2 * A * k * (1 - k), A * (1 - k) ** 2 - Bq)
    got = (p.parameters["k1"], p.parameters["k2"], p.parameters["k3"])
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    vectorized, _ = parameter_sets(DesignBatch.from_designs([_design(angle=20.0, k=k)]))
    np.testing.assert_allclose(vectorized[0, :3], expected, rtol=1e-9, atol=1e-9)


def test_slack_braid_gives_zero_force():
    p = predict_design(_design(angle=40.0))
    l_free = 1 - p.contraction
    assert 0.7 < l_free < 1.0
    assert np.all(p.force_length.f[p.force_length.x < l_free - 1e-3] == 0.0)
    assert np.all(p.force_length.f[p.force_length.x > l_free + 1e-3] > 0.0)


@pytest.mark.parametrize("damper", [ORIFICE, {"type": "linear", "coefficient_n_s_per_m": 1500.0}])
def test_unloaded_velocity_against_brentq(damper):
    design = _design(damper)
    p = predict_design(design)
    c, cq = design.damper.linear_coefficient, design.damper.orifice_coefficient
    F0 = p.f_lo_n
    g = lambda V: F0 - 0.05 * F0 * math.tanh(V / 0.005) - c * V - cq * V * abs(V)  # noqa: E731
    v0 = brentq(g, 1e-9, 100.0, xtol=1e-14)
    assert p.unloaded_velocity_m_s == pytest.approx(v0, rel=1e-9)
    assert p.v_lo_m_s == pytest.approx(v0, rel=1e-9) and p.velocity_limit == "damper"
    assert p.force_velocity.interpolate(1.0) == pytest.approx(0.0, abs=1e-9)


def test_drive_limits_a_bare_muscle():
    p = predict_design(_design())
    assert math.isinf(p.unloaded_velocity_m_s)
    assert p.v_lo_m_s == pytest.approx(1.5) and p.velocity_limit == "drive"
    # flat apart from friction: 1 - 0.05 tanh(v VLo / 5 mm/s)
    v = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(p.force_velocity.interpolate(v), 1 - 0.05 * np.tanh(v * 1.5 / 0.005), atol=1e-12)
    assert p.eccentric_force == pytest.approx(1 + 0.05 * math.tanh(1.5 / 0.005), rel=1e-12)


def test_hill_constants_recover_an_exact_hill_curve():
    a, b = np.array([0.25, 0.12, 0.41]), np.array([0.25, 0.30, 0.39])
    f = b[:, None] * (1 + a[:, None]) / (VELOCITY_GRID + b[:, None]) - a[:, None]
    got_a, got_b = hill_constants(f)
    np.testing.assert_allclose(got_a, a, rtol=1e-9)
    np.testing.assert_allclose(got_b, b, rtol=1e-9)


def test_hill_constants_match_scipy_bounded_least_squares():
    """Non-hyperbolic curves (flat, concave, linear, noisy Hill): the closed-form box solution equals
    scipy's bounded linear least squares of the same algebraic residual (to 1e-6)."""
    rng = np.random.default_rng(3)
    v = VELOCITY_GRID
    curves = [1 - 0.05 * np.tanh(v / 0.003), (1 - v ** 2) * 0.95, 1 - v,
              0.3 * 1.3 / (v + 0.3) - 0.3 + 0.02 * rng.standard_normal(v.size), 1 - 0.6 * np.tanh(v / 0.1) - 0.4 * v]
    f = np.array(curves)
    got_a, got_b = hill_constants(f)
    sw = np.sqrt(trapezoid_weights(v))
    for i, fi in enumerate(f):
        A = np.column_stack([v * sw, -(1 - fi) * sw])
        res = lsq_linear(A, -fi * v * sw, bounds=HILL_BOUNDS, method="bvls", tol=1e-14)
        cost = lambda x: np.sum((A @ x + fi * v * sw) ** 2)  # noqa: E731
        assert cost(np.array([got_a[i], got_b[i]])) <= cost(res.x) + 1e-10
        np.testing.assert_allclose([got_a[i], got_b[i]], res.x, rtol=1e-6, atol=1e-6)


def test_batch_equals_single_predictions(examples):
    designs = [examples["bare"].design, examples["damped"].design]
    params, norm = parameter_sets(DesignBatch.from_designs(designs))
    for i, name in enumerate(("bare", "damped")):
        p = examples[name]
        expected = [p.parameters[k] for k in ("k1", "k2", "k3", "a_rel", "b_rel", "eccentric_asymptote")]
        np.testing.assert_allclose(params[i], expected, rtol=1e-9, atol=1e-12)
        assert norm.f_lo_n[i] == pytest.approx(p.f_lo_n, rel=1e-12)


def test_parameter_score_is_what_the_vectorized_scorer_gives(examples):
    env = get_envelope()
    for p in examples.values():
        row = [p.parameters[k] for k in ("k1", "k2", "k3", "a_rel", "b_rel", "eccentric_asymptote")]
        vec = score_parameter_sets(np.array([row]), env)
        assert vec.names == tuple(c.name for c in p.parameter_score.criteria)
        np.testing.assert_array_equal(vec.passed[0], [{True: 1, False: 0, None: -1}[c.passed]
                                                      for c in p.parameter_score.criteria])
        assert float(vec.score[0]) == pytest.approx(p.parameter_score.score, abs=0.5)


def _band(score, part):
    return next(c for c in score.criteria if c.name == f"{part}.band.excursion")


def test_bare_mckibben_force_length_is_muscle_like_but_force_velocity_is_not(examples):
    """Klute et al. (2002): a McKibben's force-length is muscle-like, its force-velocity is not.

    Stated on the predicted curves of the shipped bare design: over the ascending limb it can reach
    (0.7-1 L/Lo) at least 70 % of the force-length curve lies inside the literature band and its RMS
    excursion is at most 0.06 FLo (it fails the strict 0.02 FLo tolerance only in a narrow notch near
    0.82 L/Lo, where the frog row forms the lower edge); the force-velocity curve is almost flat — at
    most 5 % of it inside the band, RMS excursion above 0.5 FLo, ten times the force-length's."""
    p = examples["bare"]
    fl, fv = _band(p.score, "force_length"), _band(p.score, "force_velocity")
    assert fl.details["fraction_inside"] >= 0.70
    assert fl.details["rms_excursion"] <= 0.06
    assert fl.details["assessed_range"] == pytest.approx([0.7, 1.0])
    assert fv.details["fraction_inside"] <= 0.05
    assert fv.details["rms_excursion"] > 0.5
    assert fv.details["rms_excursion"] > 10 * fl.details["rms_excursion"]
    assert fv.passed is False
    assert p.score.group_status("force_length.sanity") != "fail"


def test_hydraulic_damper_improves_the_force_velocity_score(examples):
    """Adding Klute's fixed-orifice damper to the same muscle improves force-velocity: the band
    excursion shrinks by more than 40 % (largest and RMS) and the force-velocity part score rises,
    for the predicted curves and for the fitted Hill constants alike. Force-length is unchanged."""
    bare, damped = examples["bare"], examples["damped"]
    b, d = _band(bare.score, "force_velocity"), _band(damped.score, "force_velocity")
    assert d.value < 0.6 * b.value
    assert d.details["rms_excursion"] < 0.6 * b.details["rms_excursion"]
    for attr in ("score", "parameter_score"):
        with_damper, without = part_quality(getattr(damped, attr)), part_quality(getattr(bare, attr))
        assert with_damper["force_velocity"] > without["force_velocity"]
        assert with_damper["force_length"] == without["force_length"]
    assert _band(damped.parameter_score, "force_velocity").value < _band(bare.parameter_score, "force_velocity").value


def test_prediction_to_dict_is_json_ready(examples):
    import json

    d = examples["damped"].to_dict()
    text = json.dumps(d, allow_nan=False)
    assert d["normalization"]["velocity_limit"] == "damper"
    assert set(d["parameters"]) == {"k1", "k2", "k3", "a_rel", "b_rel", "eccentric_asymptote"}
    assert d["score"]["verdict"] in ("pass", "fail", "incomplete")
    assert "samples" in d["curves"]["force_length"] and len(text) > 1000
    assert "samples" not in examples["damped"].to_dict(samples=False)["curves"]["force_velocity"]
