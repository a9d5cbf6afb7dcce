"""The fast (quasi-steady) path of design mode against the pneumatic rig it stands for: exactly the rig's
quasi-steady tension at Lo, and, against the full solve_ivp simulation of quick releases extracted as
measured data, within the tolerance the README states."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.domain.design import design_from_mapping, load_design
from actuator_design.domain.envelope import get_envelope
from actuator_design.resources import data_file
from actuator_design.work.compare.settings import CompareSettings
from actuator_design.work.design.batch import DesignBatch, force_at, force_velocity_normalized, normalization
from actuator_design.work.design.rig import design_rig
from actuator_design.work.design.simulated import RELEASE_ADVICE, analyse_bench, design_reason, simulate_bench

DAMPERS = [{"type": "none"}, {"type": "linear", "coefficient_n_s_per_m": 700.0},
           {"type": "orifice", "piston_area_mm2": 314.0, "orifice_area_mm2": 4.0},
           {"type": "degressive", "piston_area_mm2": 314.0, "orifice_area_mm2": 4.0, "cracking_force_n": 200.0,
            "relief_slope_n_s_per_m": 30.0}]


def _design(damper, viscous=0.0):
    return design_from_mapping({
        "muscle": {"rest_length_mm": 300.0, "diameter_mm": 14.0, "braid_angle_deg": 22.0, "correction_factor": 1.2,
                   "threshold_pressure_kpa": 20.0},
        "drive": {"max_pressure_kpa": 500.0, "sonic_conductance_dm3_s_bar": 0.8, "critical_pressure_ratio": 0.25},
        "friction": {"coefficient": 0.05, "smoothing_velocity_mm_s": 5.0, "viscous_n_s_per_m": viscous},
        "damper": damper}, name="fast")


@pytest.mark.parametrize("damper", DAMPERS, ids=[d["type"] for d in DAMPERS])
def test_fast_path_is_the_rigs_quasi_steady_tension_at_lo(damper):
    """batch.force_at(V) = PneumaticRig.quasi_steady_tension(L0, V) (the shared model's closed form,
    friction mu_p = mu G0 per pascal), shortening and lengthening, to 1e-9 of FLo."""
    design = _design(damper, viscous=15.0)
    batch = DesignBatch.from_designs([design])
    rig = design_rig(design)
    V = np.array([0.0, 0.01, 0.1, 0.3, 0.6, 1.0, -0.05, -0.2])
    fast = force_at(batch, V[None, :])[0]
    f_lo = float(normalization(batch).f_lo_n[0])
    slow = np.array([float(rig.quasi_steady_tension(design.rest_length_m, v)) for v in V])
    finite = np.isfinite(slow)          # lengthening faster than the valve can vent has no steady pressure
    np.testing.assert_allclose(fast[finite], slow[finite], atol=1e-9 * f_lo)


@pytest.fixture(scope="module")
def damped():
    design = load_design(data_file("designs", "damped_mckibben.toml"))
    batch = DesignBatch.from_designs([design])
    norm = normalization(batch)
    analysis = analyse_bench(design, simulate_bench(design), get_envelope(), CompareSettings(),
                             v_lo_m_s=float(norm.v_lo_m_s[0]))
    return batch, norm, analysis


def test_simulated_releases_of_the_damped_design_agree_with_the_fast_path(damped):
    """Release samples (f = F/FL(L), v = V/VLo with the fast path's VLo = V0) from the simulated
    campaign, extracted as measured data: within 0.05 FLo of the quasi-steady curve up to 0.45 VLo;
    faster shortening gives up to 0.25 FLo more force than the quasi-steady law (the chamber has not
    emptied to its quasi-steady pressure within a release), never less."""
    batch, norm, analysis = damped
    assert not analysis.refused and len(analysis.bench.releases) == 6
    samples = analysis.fit.force_velocity_samples
    v, f = np.asarray(samples.x), np.asarray(samples.f)
    fast = force_velocity_normalized(batch, norm, v)[0]
    slow = v <= 0.45
    assert slow.sum() >= 3
    assert np.max(np.abs(f[slow] - fast[slow])) <= 0.05
    assert np.all(f - fast >= -0.01) and np.max(f - fast) <= 0.25


def test_bare_releases_bounce_and_are_refused_with_the_extractors_reason():
    """The bare muscle's release has no constant-force phase: the extractor refuses every one, and the
    analysis keeps the force-length fit of the holds and says why for each load."""
    design = load_design(data_file("designs", "bare_mckibben.toml"))
    analysis = analyse_bench(design, simulate_bench(design), get_envelope(), CompareSettings())
    assert len(analysis.refused) == 6
    assert all("never reaches a constant" in why or "work-loop" in why for _, why in analysis.refused)
    assert all(why.endswith(RELEASE_ADVICE) and "--window" not in why for _, why in analysis.refused)
    assert analysis.fit.force_length is not None and analysis.fit.force_velocity is None


def test_step_response_times_against_muscle(damped):
    """The valve step's 10-90 % rise is the fill's: between 0.5 and 1 fill time constant V/(C p0) for
    this chamber; the rise is slower than the cited muscles' (criteria fail)."""
    from actuator_design.domain.physiology import muscle_criteria
    from actuator_design.work.design.simulated import fill_time_constant

    _, _, analysis = damped
    design = load_design(data_file("designs", "damped_mckibben.toml"))
    tau = fill_time_constant(design_rig(design), design.rest_length_m)
    assert 0.5 * tau < analysis.rise_s < 1.0 * tau
    rise = [c for c in muscle_criteria(analysis.rise_s, analysis.fall_s) if c.criterion.startswith("rise")]
    assert rise and not any(c.passed for c in rise)


@pytest.mark.parametrize("message, kept", [
    ("trial 2 never reaches a constant force while shortening: the force stays within ±6.6 N of 330 N for "
     "less than 0.008 s; check the load or give --window T0:T1",
     "trial 2 never reaches a constant force while shortening: the force stays within ±6.6 N of 330 N for "
     "less than 0.008 s"),
    ("trial 5 is a work-loop trial (signals: 3 strokes); a work loop gives no steady-state point: analyse it "
     "with `actuator-design workloop`", "trial 5 is a work-loop trial (signals: 3 strokes)"),
    ("trial 1 has no data", "trial 1 has no data"),
])
def test_a_refused_release_gets_design_advice_not_the_measured_data_fix(message, kept):
    assert design_reason(message) == f"{kept}; {RELEASE_ADVICE}"
