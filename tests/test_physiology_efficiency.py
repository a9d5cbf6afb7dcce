"""Efficiency: ∫P dV against closed forms; an efficiency above 1 is flagged, never reported."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.errors import ValidationError
from actuator_design.work.physiology import mechanical_efficiency, pneumatic_input_energy


def test_input_energy_matches_closed_forms():
    v = np.linspace(0.0, 2e-5, 501)  # 20 ml supplied
    assert pneumatic_input_energy(np.full(v.size, 4e5), volume_m3=v) == pytest.approx(4e5 * 2e-5, rel=1e-12)
    p = 1e5 + 2e10 * v  # pressure rising linearly with volume: ∫ = p0 V + k V²/2
    assert pneumatic_input_energy(p, volume_m3=v) == pytest.approx(1e5 * 2e-5 + 2e10 * (2e-5) ** 2 / 2, rel=1e-12)
    t = np.linspace(0.0, 2.0, 2001)
    flow = 1e-5 * np.sin(np.pi * t / 2.0)  # ∫ P Q dt at constant P = P · 2·(2/π)·1e-5
    expected = 3e5 * 1e-5 * 4 / np.pi
    assert pneumatic_input_energy(np.full(t.size, 3e5), flow_m3_s=flow, time_s=t) == pytest.approx(expected, rel=1e-6)
    with pytest.raises(ValidationError):
        pneumatic_input_energy(p, volume_m3=v, flow_m3_s=v)


def test_efficiency_and_specific_figures():
    result = mechanical_efficiency(2.0, 10.0, mass_kg=0.05, duration_s=4.0)
    assert result.efficiency == pytest.approx(0.2) and result.flag is None
    assert result.specific_work_j_kg == pytest.approx(40.0) and result.specific_power_w_kg == pytest.approx(10.0)
    assert "efficiency 20.0%" in result.report()


@pytest.mark.parametrize("work, energy", [(12.0, 10.0), (1.0, 0.0), (1.0, -3.0)])
def test_output_above_input_is_flagged_and_not_reported(work, energy):
    result = mechanical_efficiency(work, energy)
    assert result.efficiency is None and result.flag
    assert result.to_dict()["efficiency"] is None
    assert "FLAGGED" in repr(result) and "no efficiency" in result.report()
