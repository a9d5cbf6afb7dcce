"""McKibben statics and damper terms against hand computations from the papers' equations."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.models.damping import (
    coulomb_friction, linear_damper, orifice_damper, orifice_damper_coefficient,
)
from actuator_design.models.mckibben import (
    ZERO_FORCE_BRAID_ANGLE_RAD, chou_hannaford_force, chou_hannaford_force_angle, contraction_ratio,
    effective_pressure, tondu_lopez_force, tondu_lopez_max_contraction,
)

# A 200 mm muscle, 10 mm rest radius, 25° rest braid angle, 500 kPa.
L0, R0, ALPHA0, P = 0.200, 0.010, np.radians(25.0), 5.0e5
B = L0 / np.cos(ALPHA0)
N = B * np.sin(ALPHA0) / (2 * np.pi * R0)


def test_tondu_lopez_at_rest_length_by_hand():
    # eps = 0: F = pi r0^2 P (3/tan^2 a0 - 1/sin^2 a0) = pi 1e-4 5e5 (3/0.217443 - 1/0.178606)
    by_hand = np.pi * 1e-4 * 5e5 * (3 / np.tan(ALPHA0) ** 2 - 1 / np.sin(ALPHA0) ** 2)
    assert by_hand == pytest.approx(1287.7105, rel=1e-7)
    assert tondu_lopez_force(L0, P, L0, R0, ALPHA0) == pytest.approx(by_hand, rel=1e-12)


@pytest.mark.parametrize("length", [0.20, 0.19, 0.18, 0.16, 0.14])
def test_tondu_lopez_with_k1_equals_chou_hannaford(length):
    assert tondu_lopez_force(length, P, L0, R0, ALPHA0) == pytest.approx(
        chou_hannaford_force(length, P, B, N), rel=1e-12)


def test_contraction_ratio_divides_by_rest_length_not_current_length():
    # At L = 0.16 m: (0.2 - 0.16)/0.2 = 0.2; the slip (L0 - L)/L would give 0.25.
    assert contraction_ratio(0.16, 0.20) == pytest.approx(0.2)
    by_hand = np.pi * 1e-4 * 5e5 * (3 / np.tan(ALPHA0) ** 2 * (1 - 0.2) ** 2 - 1 / np.sin(ALPHA0) ** 2)
    slip = np.pi * 1e-4 * 5e5 * (3 / np.tan(ALPHA0) ** 2 * (1 - 0.25) ** 2 - 1 / np.sin(ALPHA0) ** 2)
    got = tondu_lopez_force(0.16, P, L0, R0, ALPHA0)
    assert got == pytest.approx(by_hand, rel=1e-12)
    assert abs(got - slip) > 100.0


def test_correction_factor_shortens_the_stroke():
    eps_ideal = tondu_lopez_max_contraction(ALPHA0)
    eps_k = tondu_lopez_max_contraction(ALPHA0, k=1.25)
    assert eps_k == pytest.approx(eps_ideal / 1.25)
    for eps, k in ((eps_ideal, 1.0), (eps_k, 1.25)):
        assert tondu_lopez_force(L0 * (1 - eps), P, L0, R0, ALPHA0, k) == pytest.approx(0.0, abs=1e-9)


def test_chou_hannaford_zero_force_at_54_7_degrees():
    assert np.degrees(ZERO_FORCE_BRAID_ANGLE_RAD) == pytest.approx(54.7356, abs=1e-4)
    assert chou_hannaford_force_angle(ZERO_FORCE_BRAID_ANGLE_RAD, P, 0.03) == pytest.approx(0.0, abs=1e-9)
    assert chou_hannaford_force_angle(np.radians(40), P, 0.03) > 0 > chou_hannaford_force_angle(np.radians(60), P, 0.03)


def test_chou_hannaford_forms_agree():
    theta = np.arccos(0.18 / B)
    d0 = B / (N * np.pi)
    assert chou_hannaford_force_angle(theta, P, d0) == pytest.approx(chou_hannaford_force(0.18, P, B, N), rel=1e-12)


def test_bladder_threshold_is_subtracted_and_floored():
    assert np.allclose(effective_pressure([5e4, 2e5], 1e5), [0.0, 1e5])


def test_damper_terms_oppose_motion_with_their_laws():
    v = np.array([-0.2, 0.0, 0.1, 0.2])
    assert np.allclose(linear_damper(v, 50.0), 50.0 * v)
    quad = orifice_damper(v, 1000.0)
    assert np.allclose(quad, 1000.0 * v * np.abs(v))
    assert quad[3] == pytest.approx(4 * quad[2])
    friction = coulomb_friction(v, 10.0, 1e-3)
    assert friction[0] == pytest.approx(-10.0) and friction[1] == 0.0 and friction[3] == pytest.approx(10.0)


def test_orifice_coefficient_from_the_orifice_equation():
    ap, ao, rho, cd = 5e-4, 1e-6, 870.0, 0.61
    cq = orifice_damper_coefficient(ap, ao, rho, cd)
    v = 0.1
    q = ap * v
    dp = rho / 2 * (q / (cd * ao)) ** 2
    assert orifice_damper(v, cq) == pytest.approx(dp * ap, rel=1e-12)
