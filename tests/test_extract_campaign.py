"""The bundled campaign (data/bench): extraction recovers the generator's true steady-state points, and
files -> points -> fit recovers its force-length and force-velocity behaviour."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from actuator_design.resources import data_file
from actuator_design.work.extract import points_from_rigs
from actuator_design.work.fitting import fit_force_length, fit_force_velocity

from campaign_truth import true_fl, true_passive

VARIANTS = ("bare", "damped")
#: Stated tolerances. Isometric: noise 0.25 N over ~1000 samples, the load-cell offset cancels in the
#: passive subtraction. Passive holds keep the +1.5 N offset. Isotonic: the truth is the noise-free
#: velocity along the simulated path at the point's length; the bare muscle's velocity keeps falling over
#: the window (its force-length: up to 1.7 % off at the heaviest load), the damped muscle's within 1 %.
#: The force equals load + offset within LOAD_TOL_N (the lever's m*a while the velocity changes). A bare
#: release first recoils (the compressed air gives up the force the load does not take) and is measured
#: after it, up to 55 mm below the release length; the damper holds the recoil to under 10 mm.
ISOMETRIC_FORCE_TOL_N = 0.3
LENGTH_TOL_M = 1e-4
VELOCITY_REL_TOL = {"bare": 0.05, "damped": 0.01}
LOAD_TOL_N = {"bare": 4.5, "damped": 2.0}
RELEASE_SHORTENING_M = {"bare": 0.06, "damped": 0.01}
FV_CURVE_TOL = {"bare": 0.015, "damped": 0.01}


@pytest.fixture(scope="module")
def truth():
    return json.loads(data_file("bench", "truth.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def campaign(truth):
    out = {}
    for variant in VARIANTS:
        files = truth["variants"][variant]["files"]
        paths = [str(data_file("bench", files["isometric"])), str(data_file("bench", files["quick_release"]))]
        out[variant] = points_from_rigs(paths)
    return out


def test_campaign_files_say_they_are_synthetic(truth):
    from actuator_design.work.rigs import inspect_rig

    assert truth["synthetic"] is True
    for variant in VARIANTS:
        for name in truth["variants"][variant]["files"].values():
            header = inspect_rig(str(data_file("bench", name)))["header"]
            text = json.dumps(header)
            assert "Synthetic" in text or "synthetic" in text.lower()
            assert "rest_braid_angle_deg" in text and "friction_per_pa" in text


@pytest.mark.parametrize("variant", VARIANTS)
def test_truth_holds_the_construction_that_made_the_campaign(truth, variant):
    """truth.json's construction rebuilds the simulated rig: its hold force at the release length and
    its quasi-steady isotonic velocity at each load are the ones recorded in the truth."""
    from actuator_design.domain.pneumatic import PneumaticRig

    rig = PneumaticRig.from_dict(truth["construction"][variant])
    c = truth["campaign"]
    hold = float(rig.tension(c["release_length_m"], 0.0, c["release_pressure_pa"]))
    assert hold == pytest.approx(truth["variants"][variant]["quick_release_isometric_force_n"], rel=1e-12)
    assert rig.to_dict() == truth["construction"][variant]
    row = truth["variants"][variant]["quick_release"][3]
    v = row["velocity_at_release_length_m_s"]
    assert float(rig.isotonic_tension(c["release_length_m"], v)) == pytest.approx(row["load_n"], rel=1e-9)


@pytest.mark.parametrize("variant", VARIANTS)
def test_isometric_points_recover_the_true_forces(campaign, truth, variant):
    rows = {r["trial"]: r for r in truth["variants"][variant]["isometric"]}
    offset = truth["recording"]["force_offset_n"]
    iso = [p for p in campaign[variant] if p.protocol == "isometric"]
    assert len(iso) == len(rows)
    for p in iso:
        row = rows[p.trial]
        assert (p.role == "passive") == row["passive"]
        assert p.length_m == pytest.approx(row["length_m"], abs=LENGTH_TOL_M)
        if p.role == "active":
            assert p.force_n == pytest.approx(row["active_force_n"], abs=ISOMETRIC_FORCE_TOL_N)
            assert p.diagnostics["passive_subtraction"].startswith("passive trial")
            assert p.activation == pytest.approx(row["pressure_pa"] + truth["recording"]["pressure_offset_pa"],
                                                 rel=0.01)
        else:
            assert p.force_n == pytest.approx(row["passive_force_n"] + offset, abs=ISOMETRIC_FORCE_TOL_N)
        assert abs(p.diagnostics["force_drift_n"]) < p.diagnostics["tolerance_n"]
        assert p.diagnostics["window_duration_s"] >= 0.2


@pytest.mark.parametrize("variant", VARIANTS)
def test_isotonic_points_recover_the_true_velocities(campaign, truth, variant):
    rows = {r["trial"]: r for r in truth["variants"][variant]["quick_release"]}
    offset = truth["recording"]["force_offset_n"]
    iso = [p for p in campaign[variant] if p.protocol == "isotonic"]
    assert len(iso) == len(rows)
    for p in iso:
        row = rows[p.trial]
        table = row["steady_velocity_table"]
        v_true = float(np.interp(p.length_m, table["length_m"], table["velocity_m_s"]))
        assert p.velocity_m_s == pytest.approx(v_true, rel=VELOCITY_REL_TOL[variant])
        assert p.force_n == pytest.approx(row["load_n"] + offset, abs=LOAD_TOL_N[variant])
        assert row["release_length_m"] - RELEASE_SHORTENING_M[variant] < p.length_m < row["release_length_m"]
        assert p.window_s[0] > p.diagnostics["release_s"]


def _tondu_lopez_eq1(muscle, lo):
    """Eq (1) constants of Tondu–Lopez normalized at Lo, in closed form (the law is quadratic in L)."""
    alpha = math.radians(muscle["rest_braid_angle_deg"])
    a, b, k = 3 / math.tan(alpha) ** 2, 1 / math.sin(alpha) ** 2, muscle["correction_k"]
    s = k * lo / muscle["rest_length_m"]          # (1 - k eps) = (1 - k) + s l
    c = 1 - k
    f_lo = a * (c + s) ** 2 - b
    return a * s * s / f_lo, 2 * a * s * c / f_lo, (a * c * c - b) / f_lo


@pytest.mark.parametrize("variant", VARIANTS)
def test_chain_recovers_the_force_length_law(campaign, truth, variant):
    norm = truth["variants"][variant]["normalization"]
    top = [p for p in campaign[variant] if p.protocol == "isometric" and p.role == "active"
           and p.activation > 0.9 * norm["pressure_pa"]]
    length = np.array([p.length_m for p in top])
    force = np.array([p.force_n for p in top])
    lo, f_lo = float(length[np.argmax(force)]), float(force.max())
    assert lo == pytest.approx(norm["lo_m"], abs=LENGTH_TOL_M)
    assert f_lo == pytest.approx(norm["f_lo_n"], abs=ISOMETRIC_FORCE_TOL_N)
    fit = fit_force_length(length, force, lo=lo, f0=f_lo)
    k_true = _tondu_lopez_eq1(truth["muscle"], norm["lo_m"])
    assert (fit.k1, fit.k2, fit.k3) == pytest.approx(k_true, abs=0.03)
    l = np.linspace(0.8, 1.0, 11)
    f_fit = fit.k1 * l ** 2 + fit.k2 * l + fit.k3
    f_true = k_true[0] * l ** 2 + k_true[1] * l + k_true[2]
    assert np.max(np.abs(f_fit - f_true)) < 0.003
    assert fit.k1 > 0  # convex: a McKibben's force rises with length, unlike muscle (k1 < 0)


def _hill(h, v):
    """Eq (2) as (F0 b - a V)/(V + b): equal to (F0 + a) b/(V + b) - a, without its cancellation when a
    and b run off towards the linear limit."""
    v = np.asarray(v)
    return (h.f0_n * h.b_m_s - h.a_n * v) / (v + h.b_m_s)


@pytest.mark.parametrize("variant", VARIANTS)
def test_chain_recovers_the_force_velocity_behaviour(campaign, truth, variant):
    """Hill's law fitted to the extracted points equals the fit to the generator's true points (the true
    quasi-steady velocity at each point's length, the load plus the load-cell offset) within 1 % F0 over
    the tested velocities (1.5 % for the bare muscle, whose lightest-load velocity carries the inertia
    error of VELOCITY_REL_TOL). Neither variant is hyperbolic, so the law itself fits both only roughly."""
    release = [p for p in campaign[variant] if p.protocol == "isotonic"]
    rows = truth["variants"][variant]["quick_release"]
    offset = truth["recording"]["force_offset_n"]
    f0 = float(np.mean([p.diagnostics["isometric_force_n"] for p in release]))
    assert f0 == pytest.approx(truth["variants"][variant]["quick_release_isometric_force_n"] + offset, abs=0.3)
    v_true = [float(np.interp(p.length_m, r["steady_velocity_table"]["length_m"],
                              r["steady_velocity_table"]["velocity_m_s"])) for p, r in zip(release, rows)]
    measured = fit_force_velocity([p.velocity_m_s for p in release], [p.force_n for p in release], f0=f0).refined
    true = fit_force_velocity(v_true, [r["load_n"] + offset for r in rows], f0=f0).refined
    grid = np.linspace(min(v_true), max(v_true), 25)
    assert np.max(np.abs(_hill(measured, grid) - _hill(true, grid))) < FV_CURVE_TOL[variant] * f0


def test_damper_holds_back_the_recoil(campaign, truth):
    """A bare release recoils: the compressed air expands until the tension falls to the load, so the
    lighter the load the further the muscle shortens before the valve-limited phase is measured (the
    lightest more than 40 mm); the damper limits the recoil's speed, so its points stay within 10 mm of the
    release length and, at the lightest load, shorten faster than the bare muscle does at its shorter length."""
    release = {v: sorted((p for p in campaign[v] if p.protocol == "isotonic"), key=lambda p: p.trial)
               for v in VARIANTS}
    length = truth["campaign"]["release_length_m"]
    bare, damped = release["bare"], release["damped"]
    assert length - bare[0].length_m > 0.04 > 0.01 > max(length - p.length_m for p in damped)
    assert np.all(np.diff([p.length_m for p in bare]) > 0)          # lighter load, further recoil
    assert damped[0].velocity_m_s > bare[0].velocity_m_s


@pytest.fixture(scope="module")
def assessed():
    from actuator_design.work.demo import demo_campaigns
    from actuator_design.work.options import FitOptions
    from actuator_design.work.pipeline import PipelineOptions, assess

    out = {}
    for c in demo_campaigns():
        variant = c.name.rsplit("-", 1)[-1]
        out[variant] = assess(c.paths, PipelineOptions(fit=FitOptions(lo_m=c.lo_m), name=c.label, display_names=c.display_names))
    return out


def _excursion(assessment):
    return next(c for c in assessment.score.criteria if c.name == "force_velocity.band.excursion")


def _true_samples(truth, variant, campaign, v_lo):
    """The generator's true quasi-steady points at the measured lengths, normalized as the chain does:
    f = (load - passive(L)) / FL(L) at each release's length, v = V / ``v_lo``."""
    release = sorted((p for p in campaign[variant] if p.protocol == "isotonic"), key=lambda p: p.trial)
    rows = sorted(truth["variants"][variant]["quick_release"], key=lambda r: r["trial"])
    length = np.array([p.length_m for p in release])
    v = np.array([np.interp(p.length_m, r["steady_velocity_table"]["length_m"],
                            r["steady_velocity_table"]["velocity_m_s"]) for p, r in zip(release, rows)])
    f = (np.array([r["load_n"] for r in rows]) - true_passive(truth, length)) / true_fl(truth, variant, length)
    order = np.argsort(v)
    return np.r_[0.0, v[order] / v_lo], np.r_[1.0, f[order]]


@pytest.mark.parametrize("variant", VARIANTS)
def test_chain_scores_the_measured_force_velocity_curve(assessed, campaign, truth, variant):
    """Both variants are judged on their measured samples, which match the generator's true points
    normalized the same way (by the true FL at each release's length, the true passive force
    subtracted) within the load tolerance over FL (the lever's m*a) and the velocity tolerance, at the
    chain's VLo (the fitted Hill V0)."""
    a = assessed[variant]
    samples = a.candidate.force_velocity_samples
    assert samples is not None and samples.x[0] == 0.0 and samples.f[0] == 1.0
    assert samples.x.size == 1 + len(truth["campaign"]["loads_n"])
    v_lo = samples.scales["v0_mm_s"] * 1e-3
    assert v_lo == pytest.approx(a.fit.force_velocity.refined.v0_m_s, rel=1e-12)
    x_true, f_true = _true_samples(truth, variant, campaign, v_lo)
    assert np.all(np.abs(samples.x - x_true) <= VELOCITY_REL_TOL[variant] * x_true + 1e-12)
    fl_min = true_fl(truth, variant, min(p.length_m for p in campaign[variant] if p.protocol == "isotonic"))
    assert np.max(np.abs(samples.f - f_true)) < LOAD_TOL_N[variant] / fl_min
    assert _excursion(a).passed is not None          # assessed for both, whatever the fit did
    fv_points = a.points_of("force_velocity")
    assert fv_points and fv_points[0].x == tuple(samples.x)


def test_damper_does_not_bring_the_force_velocity_curve_into_the_band(assessed):
    """What the physics of the campaign gives (not Klute's qualitative claim): with VLo each variant's
    own unloaded velocity, both curves are concave (Hill's law runs off to its linear limit) and fail the
    band, the damped one (its c_q v|v| force) further above it than the bare one."""
    exc = {k: _excursion(a) for k, a in assessed.items()}
    assert exc["bare"].passed is False and exc["damped"].passed is False
    assert exc["damped"].value > exc["bare"].value + 0.02
    for a in assessed.values():
        hill = a.candidate.force_velocity
        assert hill is None or hill.linear_limit


def _quasi_steady_excursion(generator, damper_coefficient):
    """Largest excursion [FLo] above the force-velocity band of the campaign rig's quasi-steady isotonic
    points at the release length (no recoil: the tension of the pneumatic model shortening steadily
    under each load, the valve feeding the volume's growth and the pressure's rise), with a parallel
    orifice damper of ``damper_coefficient`` [N s²/m²] (0: bare), normalized as the chain does (F/FL at
    the release length, where FL = F0; VLo the V0 of Hill's law fitted to the points)."""
    import dataclasses

    from scipy.optimize import brentq

    from actuator_design.domain.envelope import get_envelope
    from actuator_design.domain.pneumatic import Damper

    c = generator.CAMPAIGN
    length = c["release_length_m"]
    rig = dataclasses.replace(generator.rig("bare"),
                              damper=Damper("orifice", damper_coefficient) if damper_coefficient else Damper())

    def tension(v):
        return float(rig.isotonic_tension(length, v))

    f0 = tension(0.0)
    loads = np.array(c["load_fractions"]) * f0
    velocity = np.array([brentq(lambda v, w=w: tension(v) - w, 1e-9, 20.0, xtol=1e-12) for w in loads])
    v_lo = fit_force_velocity(np.r_[0.0, velocity], np.r_[f0, loads], f0=f0).refined.v0_m_s
    x = np.r_[0.0, velocity / v_lo][::-1]
    f = np.r_[1.0, loads / f0][::-1]
    order = np.argsort(x)
    band = get_envelope().force_velocity_band
    grid = np.linspace(0.0, x.max(), 801)
    return float(np.max(np.interp(grid, x[order], f[order]) - np.interp(grid, band.x, band.upper)))


def test_no_orifice_damper_size_brings_the_campaign_muscle_closer_to_the_band(generator):
    """The campaign's finding does not hang on the damper's size: with VLo each variant's own unloaded
    velocity, every fixed-orifice damper from 1/16 to 4 times the campaign's moves the quasi-steady curve
    (bare: 0.17 FLo above the band) further above the Hill band than the bare muscle's, and more so the
    larger it is (the combined curve tends to the concave 1 - (v/VLo)^2 of the damper alone)."""
    c_q = generator.damper_coefficient()
    bare = _quasi_steady_excursion(generator, 0.0)
    damped = [_quasi_steady_excursion(generator, c_q * s) for s in (1 / 16, 1 / 4, 1, 4)]
    assert 0.15 < bare < 0.3
    assert bare + 0.05 < damped[0]
    assert np.all(np.diff(damped) > 0)
    assert damped[-1] < 0.5


def test_demo_reports_the_damper_finding_under_both_normalizations(tmp_path, capsys):
    """`demo --json` judges the variants against their own VLo (the fitted V0 of each report) and against
    the stated target VLo: the damper raises the largest excursion in the first, leaves it unchanged in
    the second, and both muscles, too slow for the target, leave the rest of 0-1 VLo not assessed."""
    from actuator_design.cli.main import main
    from actuator_design.work.demo import TARGET_V_LO_M_S

    assert main(["demo", "-o", str(tmp_path), "--format", "html", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    finding = doc["damper_finding"]
    assert finding["target_v_lo_mm_s"] == TARGET_V_LO_M_S * 1e3
    own = {row["variant"].rsplit(", ", 1)[-1]: row for row in finding["own_v_lo"]}
    target = {row["variant"].rsplit(", ", 1)[-1]: row for row in finding["target_v_lo"]}
    for report in doc["reports"]:
        variant = report["candidate"].rsplit(", ", 1)[-1]
        fit = report["assessment"]["fit"]
        assert own[variant]["v_lo_mm_s"] == pytest.approx(fit["force_velocity"]["v0_mm_s"], rel=1e-12)
        criteria = {c["name"]: c for c in report["assessment"]["score"]["criteria"]}
        assert own[variant]["excursion"] == criteria["force_velocity.band.excursion"]["value"]
    assert own["damped"]["excursion"] > own["bare"]["excursion"] + 0.02
    assert target["damped"]["excursion"] == pytest.approx(target["bare"]["excursion"], abs=0.01)
    assert target["damped"]["coverage"] < 0.5 and target["bare"]["coverage"] < 0.5


@pytest.mark.parametrize("target", [0.3, 0.8, 1.0])
def test_against_no_common_target_does_the_damper_lower_the_excursion(target):
    """Not a property of the stated target: at 300-1000 mm/s the damped curve lies no closer to the band
    (equal within 0.005 FLo at 300 mm/s, further above it at 800 and 1000 mm/s): both muscles are slowed
    by the same valve, and the damper only adds its share."""
    from actuator_design.work.demo import campaign_options, demo_campaigns
    from actuator_design.work.pipeline import assess

    exc = {c.name.rsplit("-", 1)[-1]: _excursion(assess(c.paths, campaign_options(c, target))).value
           for c in demo_campaigns()}
    assert exc["damped"] > exc["bare"] - 0.005
