"""Closed forms that keep scipy out of a fit's imports agree with scipy's own evaluations."""

from __future__ import annotations

import pytest
from scipy import special, stats

from actuator_design.work.fitting.quality import T_SERIES_MIN_DOF, f_survival, t_quantile_975


@pytest.mark.parametrize("dof_den", [3, 47, 997, 123_456])
@pytest.mark.parametrize("f_stat", [0.0, 0.4, 3.1, 45.0])
def test_f_survival_with_two_numerator_dof_equals_scipy(dof_den, f_stat):
    assert f_survival(2, dof_den, f_stat) == pytest.approx(stats.f.sf(f_stat, 2, dof_den), rel=1e-13, abs=1e-300)


def test_f_survival_with_other_numerator_dof_equals_scipy():
    assert f_survival(3, 40, 2.5) == pytest.approx(stats.f.sf(2.5, 3, 40), rel=1e-13)


@pytest.mark.parametrize("dof", [T_SERIES_MIN_DOF, 1_500, 9_999, 10_000, 10**7])
def test_t_quantile_series_equals_stdtrit_from_its_threshold(dof):
    assert t_quantile_975(dof) == pytest.approx(special.stdtrit(dof, 0.975), rel=1e-15)
