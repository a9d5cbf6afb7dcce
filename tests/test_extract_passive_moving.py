"""Passive subtraction of the moving points: a ramp's total force holds the passive force of its length
as a release's does, so both are passive-subtracted against the run's unactivated holds."""

from __future__ import annotations

import pytest

from actuator_design.domain.points import BenchPoint
from actuator_design.work.extract.passive import subtract_passive_releases


def _point(protocol, role, length_m, force_n, velocity_m_s=0.0, total=None):
    return BenchPoint(protocol=protocol, role=role, source="rig.csv", trial=1, window_s=(0.0, 1.0),
                      length_m=length_m, force_n=force_n, velocity_m_s=velocity_m_s, total_force_n=total)


@pytest.fixture
def holds():
    """Unactivated holds at 190 and 200 mm: 6 N and 10 N (a bladder's passive force, linear between)."""
    return [_point("isometric", "passive", 0.190, 6.0, total=6.0), _point("isometric", "passive", 0.200, 10.0, total=10.0)]


@pytest.mark.parametrize("protocol", ["isotonic", "isovelocity"])
def test_a_moving_point_has_the_passive_force_at_its_length_subtracted(holds, protocol):
    moving = _point(protocol, "active", 0.195, 70.0, velocity_m_s=0.25)
    out = subtract_passive_releases(holds + [moving])[-1]
    assert out.total_force_n == 70.0 and out.passive_force_n == pytest.approx(8.0, abs=1e-12)
    assert out.force_n == pytest.approx(62.0, abs=1e-12)


def test_subtraction_is_not_repeated_and_can_be_switched_off(holds):
    moving = _point("isovelocity", "active", 0.200, 70.0, velocity_m_s=0.25)
    once = subtract_passive_releases(holds + [moving])
    assert subtract_passive_releases(once)[-1].force_n == pytest.approx(60.0)
    kept = subtract_passive_releases(holds + [moving], subtract=False)[-1]
    assert kept.force_n == 70.0 and kept.passive_force_n is None
