"""Generate the bundled example bench campaign in ``data/bench/`` (synthetic data, see data/README.md).

No public McKibben bench data can be shipped, so this script simulates a realistic campaign on one
lab-scale McKibben muscle, tested bare and with a parallel fixed-orifice hydraulic damper (the proposal
of Klute, Czerniecki & Hannaford 2002), and writes it in real rig formats:

- ``mckibben_<variant>_isometric.csv``: Instron Bluehill-style CSV. Isometric holds at five lengths,
  at 200, 400 and 600 kPa (pressure ramp, then plateau), plus one unpressurized (passive) hold per
  length. One ``Trial`` number per hold.
- ``mckibben_<variant>_quick_release.tdms``: NI TDMS (LabVIEW). Quick releases at 600 kPa: the
  muscle is held isometric at Lo, then released against a constant load (a hanging mass); the mass
  dynamics are integrated with :func:`scipy.integrate.solve_ivp`.
- ``truth.json``: the generator's *true* steady-state points (isometric active and passive force per
  length and pressure; quasi-steady shortening velocity per load as a function of length), the model
  parameters, and the normalization, for tests to check recovery.

The model (all SI; shortening velocity ``v`` positive):

``F = F_TL(L, P_eff) + F_bladder(L) - F_coulomb(v) - F_damper(v)``

- ``F_TL``: Tondu & Lopez (2000) statics with their correction factor k
  (:func:`actuator_design.models.mckibben.tondu_lopez_force`);
- ``P_eff = effective_pressure(P_muscle, p_threshold)``: bladder threshold;
- ``P_muscle = P_supply - R_supply * Q`` with ``Q = G(L) v`` the volume flow into the shortening
  muscle and ``G = F_TL / P`` (the area ``-dV/dL`` of the energy balance): a quasi-static,
  linear supply-line flow resistance, the same rig for both variants (without it a bare muscle under a
  constant pressure would have no steady shortening velocity at all). Its value is that of a small
  valve and line; it sets the bare muscle's speed scale but not the shape of its force-velocity
  curve (a Coulomb step, then a straight line ``F0 - G^2 R v``), so it does not make the bare muscle
  look hyperbolic;
- ``F_bladder = k_bladder * max(L - L_slack, 0)``: the stretched rubber bladder (passive force);
- ``F_coulomb = coulomb_friction(v, friction_per_pa * P_eff, v_s)``: braid friction, proportional to
  pressure (:func:`actuator_design.models.damping.coulomb_friction`);
- ``F_damper = orifice_damper(v, c_q)`` with ``c_q = orifice_damper_coefficient(A_p, A_o)``, damped
  variant only.

Recording: 1 kHz, Gaussian sensor noise and constant sensor offsets (load cell, length transducer,
pressure transducer); each file's header says the data are synthetic and lists these parameters.

Run from the repository root: ``python data/tools/generate_bench.py`` (deterministic: fixed seeds). It is
kept in the repository but not shipped in the wheel.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from actuator_design.models.damping import coulomb_friction, orifice_damper, orifice_damper_coefficient
from actuator_design.models.mckibben import effective_pressure, tondu_lopez_force

OUT = Path(__file__).resolve().parents[1] / "bench"
GENERATOR = "data/tools/generate_bench.py"
GENERATOR_VERSION = "2"

#: Muscle, rig and recording parameters (SI). Typical of a lab McKibben (10 mm bore, 300 mm long).
MUSCLE = {
    "rest_length_m": 0.300,           # L0 of Tondu & Lopez (braid angle alpha0 there)
    "rest_radius_m": 0.005,           # r0
    "rest_braid_angle_deg": 25.0,     # alpha0
    "correction_k": 1.25,             # Tondu & Lopez correction factor
    "p_threshold_pa": 30e3,           # bladder threshold pressure
    "bladder_stiffness_n_per_m": 270.0,
    "bladder_slack_length_m": 0.2475,
    "friction_per_pa": 6.0e-5,        # Coulomb friction [N] per Pa of effective pressure
    "friction_smoothing_m_s": 0.005,  # v_s of the tanh
}
RIG = {
    "supply_resistance_pa_s_per_m3": 6.0e8,  # R_supply, linear, quasi-static
    "load_mass_kg": 0.1,       # moving mass of the force-clamped lever
}
DAMPER = {
    "piston_diameter_m": 0.020,
    "orifice_diameter_m": 0.0021,
    "fluid_density_kg_m3": 870.0,
    "discharge_coefficient": 0.61,
}
RECORDING = {
    "sample_rate_hz": 1000.0,
    "force_noise_n": 0.25, "force_offset_n": 1.5,
    "length_noise_m": 1.0e-5, "length_offset_m": 2.0e-5,
    "pressure_noise_pa": 1.0e3, "pressure_offset_pa": 2.0e3,
}
CAMPAIGN = {
    "lengths_m": [0.240, 0.255, 0.270, 0.285, 0.300],
    "pressures_pa": [200e3, 400e3, 600e3],
    "isometric_baseline_s": 0.2, "isometric_ramp_s": 0.3, "pressure_lag_s": 0.05,
    "isometric_duration_s": 1.6, "passive_duration_s": 1.2,
    "release_pressure_pa": 600e3, "release_length_m": 0.300,
    "release_hold_s": 0.5, "release_after_s": 0.25,
    # Quick-release loads as fractions of the isometric force held at the release length: eight loads
    # from 10 % to 85 %, so the measured points span most of 0 <= V/VLo <= 1 (the fastest, at 10 %,
    # lies close to the unloaded velocity VLo extrapolated from it). Lighter loads give the bare
    # muscle no constant-force phase: it accelerates as it shortens (its flow demand G(L) v falls with
    # G), and the lever's inertia (m dv/dt ~ 4 N) swamps a 5 % load. The loads in newtons are these
    # fractions of the bare muscle's hold force, rounded to 1 N (the same for both variants: the
    # damper carries no force at rest).
    "load_fractions": [0.10, 0.21, 0.32, 0.42, 0.53, 0.64, 0.74, 0.85],
}
VARIANTS = ("bare", "damped")
SEEDS = {"bare": 20020401, "damped": 20020402}


def damper_coefficient() -> float:
    """c_q of the damper [N s^2/m^2] from its piston and orifice diameters."""
    area = lambda d: math.pi * d * d / 4.0  # noqa: E731
    return float(orifice_damper_coefficient(area(DAMPER["piston_diameter_m"]), area(DAMPER["orifice_diameter_m"]),
                                            DAMPER["fluid_density_kg_m3"], DAMPER["discharge_coefficient"]))


def area_per_pressure(length) -> np.ndarray:
    """G(L) = F_TL / P [m^2] (Tondu & Lopez at unit pressure), floored at 0."""
    return np.maximum(tondu_lopez_force(length, 1.0, MUSCLE["rest_length_m"], MUSCLE["rest_radius_m"],
                                        math.radians(MUSCLE["rest_braid_angle_deg"]), MUSCLE["correction_k"]),
                      0.0)


def bladder_force(length) -> np.ndarray:
    """Passive force of the stretched bladder [N]."""
    return MUSCLE["bladder_stiffness_n_per_m"] * np.maximum(np.asarray(length) - MUSCLE["bladder_slack_length_m"], 0)


def muscle_force(length, velocity, supply_pressure, variant: str) -> np.ndarray:
    """Tension of the muscle [N] at length [m], shortening velocity [m/s] and supply pressure [Pa]."""
    g = area_per_pressure(length)
    p_muscle = supply_pressure - RIG["supply_resistance_pa_s_per_m3"] * g * velocity
    p_eff = effective_pressure(p_muscle, MUSCLE["p_threshold_pa"])
    force = g * p_eff + bladder_force(length)
    force = force - coulomb_friction(velocity, MUSCLE["friction_per_pa"] * p_eff, MUSCLE["friction_smoothing_m_s"])
    if variant == "damped":
        force = force - orifice_damper(velocity, damper_coefficient())
    return force


def active_isometric_force(length, pressure) -> float:
    """True active (pressure-generated) isometric force [N]."""
    return float(area_per_pressure(length) * effective_pressure(pressure, MUSCLE["p_threshold_pa"]))


def steady_velocity(length, load, pressure, variant: str) -> float:
    """Quasi-steady shortening velocity [m/s] at which the muscle tension equals ``load``."""
    if muscle_force(length, 0.0, pressure, variant) <= load:
        return 0.0
    return float(brentq(lambda v: muscle_force(length, v, pressure, variant) - load, 1e-9, 20.0, xtol=1e-12))


def release_loads() -> list[float]:
    """Quick-release loads [N]: ``load_fractions`` of the bare hold force at the release length, to 1 N."""
    hold = float(muscle_force(CAMPAIGN["release_length_m"], 0.0, CAMPAIGN["release_pressure_pa"], "bare"))
    return [float(round(fraction * hold)) for fraction in CAMPAIGN["load_fractions"]]


def pressure_profile(t, target) -> np.ndarray:
    """Supply pressure of an isometric trial: baseline 0, linear ramp, first-order valve lag [Pa]."""
    c = CAMPAIGN
    ramp = np.clip((t - c["isometric_baseline_s"]) / c["isometric_ramp_s"], 0.0, 1.0) * target
    dt = t[1] - t[0]
    out = np.empty_like(ramp)
    state = 0.0
    k = dt / c["pressure_lag_s"]
    for i, value in enumerate(ramp):
        state += k * (value - state)
        out[i] = state
    return out


def isometric_campaign(rng) -> tuple[list[dict], list[dict]]:
    """Trials (recorded arrays) and truth rows of the isometric series."""
    fs = RECORDING["sample_rate_hz"]
    trials, truth = [], []
    number = 0
    for length in CAMPAIGN["lengths_m"]:
        for pressure in [0.0] + CAMPAIGN["pressures_pa"]:
            number += 1
            duration = CAMPAIGN["passive_duration_s"] if pressure == 0 else CAMPAIGN["isometric_duration_s"]
            t = np.arange(int(round(duration * fs))) / fs
            p = pressure_profile(t, pressure) if pressure else np.zeros_like(t)
            force = muscle_force(np.full_like(t, length), 0.0, p, "bare")
            trials.append({"trial": number, "t": t, "length": np.full_like(t, length), "force": force,
                           "pressure": p})
            truth.append({"trial": number, "length_m": length, "pressure_pa": pressure,
                          "passive": pressure == 0,
                          "active_force_n": active_isometric_force(length, pressure),
                          "passive_force_n": float(bladder_force(length)),
                          "total_force_n": float(muscle_force(length, 0.0, pressure, "bare"))})
    return trials, truth


def release_trial(load, variant: str) -> dict:
    """Simulate one quick release: isometric hold at Lo, then the load mass is let go."""
    fs = RECORDING["sample_rate_hz"]
    c = CAMPAIGN
    pressure, l_hold, m = c["release_pressure_pa"], c["release_length_m"], RIG["load_mass_kg"]
    n_hold = int(round(c["release_hold_s"] * fs))
    n_after = int(round(c["release_after_s"] * fs))
    t_after = np.arange(1, n_after + 1) / fs

    def rhs(_, y):
        length, v = y
        return [-v, (float(muscle_force(length, v, pressure, variant)) - load) / m]

    sol = solve_ivp(rhs, (0.0, t_after[-1]), [l_hold, 0.0], t_eval=t_after, method="LSODA", rtol=1e-9,
                    atol=[1e-10, 1e-9], max_step=2e-4)
    if not sol.success:
        raise RuntimeError(f"release simulation failed: {sol.message}")
    length_after, v_after = sol.y
    force_after = muscle_force(length_after, v_after, pressure, variant)
    t = np.concatenate((np.arange(n_hold) / fs, c["release_hold_s"] + t_after - 1.0 / fs))
    length = np.concatenate((np.full(n_hold, l_hold), length_after))
    force = np.concatenate((np.full(n_hold, float(muscle_force(l_hold, 0.0, pressure, variant))), force_after))
    trigger = (t >= c["release_hold_s"]).astype(float)
    # True quasi-steady velocity over the lengths the muscle passes through while shortening.
    grid = np.linspace(float(length_after.min()), l_hold, 41)
    v_true = [steady_velocity(x, load, pressure, variant) for x in grid]
    return {"t": t, "length": length, "force": force, "pressure": np.full_like(t, pressure), "trigger": trigger,
            "truth": {"load_n": load, "pressure_pa": pressure, "release_length_m": l_hold,
                      "velocity_at_release_length_m_s": steady_velocity(l_hold, load, pressure, variant),
                      "steady_velocity_table": {"length_m": grid.tolist(), "velocity_m_s": v_true}}}


def noisy(rng, values, noise, offset):
    return values + offset + rng.normal(0.0, noise, size=np.shape(values))


def parameter_lines(variant: str) -> list[tuple[str, str, str]]:
    """(name, value, unit) lines of a file header: synthetic-data notice and generator parameters."""
    lines = [("Synthetic data", "yes", ""),
             ("Generator", f"{GENERATOR} v{GENERATOR_VERSION} (actuator_design)", ""),
             ("Notice", "simulated McKibben muscle; not a measurement", ""),
             ("Variant", variant, ""),
             ("Model", "Tondu-Lopez statics + bladder threshold and stiffness + Coulomb friction"
              + (" + fixed-orifice damper" if variant == "damped" else ""), ""),
             ("Seed", str(SEEDS[variant]), "")]
    for group in (MUSCLE, RIG, RECORDING):
        lines += [(k, repr(v), "") for k, v in group.items()]
    if variant == "damped":
        lines += [(k, repr(v), "") for k, v in DAMPER.items()]
        lines.append(("damper_coefficient_n_s2_per_m2", f"{damper_coefficient():.6g}", ""))
    return lines


def _cell(text: str) -> str:
    return '"' + str(text).replace('"', "'") + '"'


def _thousands(value: float, decimals: int) -> str:
    return _cell(f"{value:,.{decimals}f}")


def write_bluehill(path: Path, variant: str, rng) -> list[dict]:
    """Isometric series as an Instron Bluehill-style CSV (parameter block, names, units, quoted numbers)."""
    trials, truth = isometric_campaign(rng)
    rec = RECORDING
    rows = [",".join(_cell(c) for c in (name, value, unit) if c != "" or name) for name, value, unit
            in [("Test type", "Isometric holds", ""), ("Specimen", "PAM-300x10", ""),
                ("Specimen length", "300.0", "mm")] + parameter_lines(variant)]
    rows += ["", ",".join(_cell(c) for c in ("Time", "Extension", "Load", "Pressure", "Trial")),
             ",".join(_cell(c) for c in ("(s)", "(mm)", "(N)", "(kPa)", ""))]
    t0 = 0.0
    for trial in trials:
        t = trial["t"] + t0
        t0 = t[-1] + 1.0 / rec["sample_rate_hz"]
        length = noisy(rng, trial["length"], rec["length_noise_m"], rec["length_offset_m"]) * 1e3
        force = noisy(rng, trial["force"], rec["force_noise_n"], rec["force_offset_n"])
        pressure = noisy(rng, trial["pressure"], rec["pressure_noise_pa"], rec["pressure_offset_pa"]) / 1e3
        for i in range(len(t)):
            rows.append(",".join((_cell(f"{t[i]:.3f}"), _cell(f"{length[i]:.3f}"), _thousands(force[i], 3),
                                  _cell(f"{pressure[i]:.2f}"), _cell(str(trial["trial"])))))
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return truth


def write_tdms(path: Path, variant: str, rng) -> list[dict]:
    """Quick-release series as a TDMS file: one group, channels with units, properties as header."""
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    rec = RECORDING
    columns = {"Length": [], "Force": [], "Pressure": [], "Trigger": [], "Trial": []}
    truth = []
    for number, load in enumerate(release_loads(), start=1):
        trial = release_trial(load, variant)
        columns["Length"].append(noisy(rng, trial["length"], rec["length_noise_m"], rec["length_offset_m"]) * 1e3)
        columns["Force"].append(noisy(rng, trial["force"], rec["force_noise_n"], rec["force_offset_n"]))
        columns["Pressure"].append(noisy(rng, trial["pressure"], rec["pressure_noise_pa"],
                                         rec["pressure_offset_pa"]) / 1e3)
        columns["Trigger"].append(trial["trigger"])
        columns["Trial"].append(np.full(len(trial["t"]), float(number)))
        truth.append({"trial": number, **trial["truth"]})
    units = {"Length": "mm", "Force": "N", "Pressure": "kPa", "Trigger": "", "Trial": ""}
    props = {name.replace(" ", "_"): value for name, value, _ in parameter_lines(variant)}
    props["title"] = f"McKibben quick-release series ({variant}), SYNTHETIC DATA"
    with TdmsWriter(path) as writer:
        channels = []
        for name, parts in columns.items():
            cprops = {"wf_increment": 1.0 / rec["sample_rate_hz"], "wf_start_offset": 0.0}
            if units[name]:
                cprops["unit_string"] = units[name]
            data = np.concatenate(parts).astype(np.float32 if name in ("Trigger", "Trial") else np.float64)
            channels.append(ChannelObject("quick_release", name, data, properties=cprops))
        writer.write_segment([RootObject(properties=props),
                              GroupObject("quick_release", properties={"protocol": "quick release, isotonic",
                                                                        "synthetic": "yes"})] + channels)
    return truth


def normalization(iso_truth: list[dict]) -> dict:
    """Lo, FLo of the campaign: the tested length of maximal active force at the maximal pressure."""
    p_max = max(CAMPAIGN["pressures_pa"])
    rows = [r for r in iso_truth if r["pressure_pa"] == p_max]
    best = max(rows, key=lambda r: r["active_force_n"])
    return {"lo_m": best["length_m"], "f_lo_n": best["active_force_n"], "pressure_pa": p_max,
            "definition": "Lo: tested length of maximal active isometric force at the maximal pressure; "
                          "FLo: that force (passive bladder force subtracted)"}


def main() -> None:
    OUT.mkdir(exist_ok=True)
    truth = {"synthetic": True, "generator": GENERATOR, "generator_version": GENERATOR_VERSION,
             "muscle": MUSCLE, "rig": RIG, "damper": {**DAMPER, "coefficient_n_s2_per_m2": damper_coefficient()},
             "recording": RECORDING, "campaign": {**CAMPAIGN, "loads_n": release_loads()}, "variants": {}}
    for variant in VARIANTS:
        rng = np.random.default_rng(SEEDS[variant])
        iso_name, qr_name = f"mckibben_{variant}_isometric.csv", f"mckibben_{variant}_quick_release.tdms"
        iso = write_bluehill(OUT / iso_name, variant, rng)
        qr = write_tdms(OUT / qr_name, variant, rng)
        hold = float(muscle_force(CAMPAIGN["release_length_m"], 0.0, CAMPAIGN["release_pressure_pa"], variant))
        truth["variants"][variant] = {"files": {"isometric": iso_name, "quick_release": qr_name},
                                      "isometric": iso, "quick_release": qr,
                                      "quick_release_isometric_force_n": hold,
                                      "normalization": normalization(iso)}
    (OUT / "truth.json").write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
