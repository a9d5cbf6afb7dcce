"""Identities of the curve models (eq 1, eq 2 and the eccentric branch) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from actuator_design.models import (
    eccentric_force, eccentric_shape_constant, force_length, force_length_vertex, force_velocity,
    hill_force, hill_force_normalized, hill_velocity, power_normalized, unloaded_velocity,
)

rel = st.floats(0.05, 1.0)


def test_force_length_matches_table1_rat_row_by_hand():
    # Bahler (1968) eq (16): -4.50 l^2 + 8.95 l - 3.45 at l = 0.8 is -2.88 + 7.16 - 3.45 = 0.83.
    assert force_length(0.8, -4.50, 8.95, -3.45) == pytest.approx(0.83, abs=1e-12)


def test_force_length_broadcasts_parameter_sets_against_lengths():
    k = np.array([[-4.5, 8.95, -3.45], [-6.25, 12.5, -5.25]])
    out = force_length(np.array([0.9, 1.0, 1.1]), k[:, :1], k[:, 1:2], k[:, 2:])
    assert out.shape == (2, 3)
    assert out[1, 1] == pytest.approx(1.0)


def test_vertex_of_the_model_row_is_at_resting_length():
    l_peak, f_peak = force_length_vertex(-6.25, 12.50, -5.25)
    assert l_peak == pytest.approx(1.0) and f_peak == pytest.approx(1.0)


@settings(max_examples=60, deadline=None)
@given(f0=st.floats(0.1, 5000), a_rel=rel, b=st.floats(1.0, 1000))
def test_hill_force_is_f0_at_rest_and_zero_at_v0(f0, a_rel, b):
    a = a_rel * f0
    v0 = unloaded_velocity(f0, a, b)
    assert hill_force(0.0, f0, a, b) == pytest.approx(f0, rel=1e-12)
    assert abs(hill_force(v0, f0, a, b)) <= 1e-9 * f0
    assert v0 == pytest.approx(b * f0 / a)


@settings(max_examples=60, deadline=None)
@given(f0=st.floats(0.1, 5000), a_rel=rel, b=st.floats(1.0, 1000), frac=st.floats(0.0, 1.0))
def test_hill_velocity_inverts_hill_force(f0, a_rel, b, frac):
    a = a_rel * f0
    force = frac * f0
    assert hill_force(hill_velocity(force, f0, a, b), f0, a, b) == pytest.approx(force, abs=1e-9 * f0)


@settings(max_examples=60, deadline=None)
@given(a_rel=rel, b_rel=rel)
def test_normalized_hill_is_decreasing_and_convex(a_rel, b_rel):
    v = np.linspace(0.0, 1.0, 201)
    f = hill_force_normalized(v, a_rel, b_rel)
    assert f[0] == pytest.approx(1.0)
    assert np.all(np.diff(f) < 0)
    assert np.all(np.diff(f, 2) > -1e-12)   # second differences keep one sign (convex)


def test_normalized_hill_equals_physical_hill_divided_by_flo_and_vlo():
    f0, v_lo, a, b = 200.0, 1115.0, 162.0, 903.15
    v = np.linspace(0, 1, 11)
    assert np.allclose(hill_force_normalized(v, a / f0, b / v_lo), hill_force(v * v_lo, f0, a, b) / f0)


@settings(max_examples=60, deadline=None)
@given(a_rel=rel, b_rel=rel, asym=st.floats(1.05, 2.0), ratio=st.floats(0.5, 6.0))
def test_eccentric_branch_is_continuous_monotone_and_reaches_its_asymptote(a_rel, b_rel, asym, ratio):
    assert eccentric_force(0.0, a_rel, b_rel, asym, ratio) == pytest.approx(1.0)
    v = -np.logspace(-4, 2, 200)[::-1]          # from -100 up to -1e-4
    f = eccentric_force(v, a_rel, b_rel, asym, ratio)
    assert np.all(np.diff(f) <= 1e-15)           # force falls as lengthening slows
    assert np.all((f > 1.0) & (f < asym))
    assert eccentric_force(-1e12, a_rel, b_rel, asym, ratio) == pytest.approx(asym, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(a_rel=rel, b_rel=rel, asym=st.floats(1.05, 2.0), ratio=st.floats(0.5, 6.0))
def test_slope_ratio_at_isometric_is_the_chosen_one(a_rel, b_rel, asym, ratio):
    b_e = eccentric_shape_constant(a_rel, b_rel, asym, ratio)
    h = 1e-7 * min(b_e, b_rel)            # one-sided differences, step far below both curvatures
    slope_ecc = (eccentric_force(0.0, a_rel, b_rel, asym, ratio) - eccentric_force(-h, a_rel, b_rel, asym, ratio)) / h
    slope_con = (hill_force_normalized(h, a_rel, b_rel) - hill_force_normalized(0.0, a_rel, b_rel)) / h
    assert slope_ecc / slope_con == pytest.approx(ratio, rel=1e-5)
    assert b_e == pytest.approx((asym - 1) * b_rel / (ratio * (1 + a_rel)))


def test_full_force_velocity_joins_both_branches():
    v = np.array([-5.0, -0.1, 0.0, 0.5])
    f = force_velocity(v, 0.25, 0.25, asymptote=1.3)
    assert f[2] == 1.0 and f[0] > f[1] > 1.0 and f[3] == pytest.approx(hill_force_normalized(0.5, 0.25, 0.25))


def test_peak_power_of_hill_matches_the_closed_form():
    # dP/dv = 0 at v* = sqrt(b'(1+a')b'/a') - b' for a' = b'; here a' = b' = 0.25.
    a = b = 0.25
    v = np.linspace(0, 1, 200001)
    p = power_normalized(v, a, b)
    v_star = np.sqrt(b * (1 + a) * b / a) - b
    assert v[np.argmax(p)] == pytest.approx(v_star, abs=1e-4)
