"""A synthetic study archive with known truth: several actuators, three pressures, isometric series and
quick releases, written as rig CSVs the way a bench writes them (a load-cell offset, noise, servo wobble
of the lever, a pre-stimulus baseline, and after each release a re-stretch ramp back to the hold length).

Each actuator follows Klute et al. (2002) eq (1), ``f(l) = k1 l^2 + k2 l + k3`` with ``l = L/Lo``, and
Hill's eq (2), ``(F + a)(V + b) = (F0 + b') ...`` written as ``V = b (F0 - F) / (F + a)``, with FLo
growing with the supply pressure."""

from __future__ import annotations

from pathlib import Path

import numpy as np

RATE_HZ = 1000.0
LO_M = 0.2
#: Truth of each actuator: eq (1) coefficients, a/F0 and b/V0 (Hill), FLo [N] at 600 kPa, V0 [m/s].
ACTUATORS = {
    "pam-a": {"k": (-6.79, 14.69, -6.88), "a_rel": 0.25, "f0_n": 300.0, "v0_m_s": 0.5},
    "pam-b": {"k": (-8.0, 16.6, -7.6), "a_rel": 0.30, "f0_n": 250.0, "v0_m_s": 0.4},
    "pam-c": {"k": (-5.5, 12.1, -5.6), "a_rel": 0.20, "f0_n": 350.0, "v0_m_s": 0.6},
    "pam-d": {"k": (-7.2, 15.4, -7.2), "a_rel": 0.35, "f0_n": 200.0, "v0_m_s": 0.45},
}
PRESSURES_KPA = (200, 400, 600)
LENGTHS = (0.85, 0.95, 1.0, 1.05, 1.15)
LOADS = (0.15, 0.3, 0.45, 0.6, 0.7)
FORCE_NOISE_N, LENGTH_NOISE_M, WOBBLE_M = 0.05, 2e-6, 4e-6   # wobble: 0.9 mm/s peak at 35 Hz
FORCE_OFFSET_N = 0.0          # the load cell is tared before each run
RECOIL_M = 2e-4
#: Passive force at 1.15 Lo [FLo] (none below Lo).
PASSIVE_REL = 0.1


def flo_n(actuator: str, pressure_kpa: float) -> float:
    """FLo [N] of ``actuator`` at ``pressure_kpa`` (proportional to the pressure)."""
    return ACTUATORS[actuator]["f0_n"] * pressure_kpa / 600.0


def fl_normalized(actuator: str, l):
    k1, k2, k3 = ACTUATORS[actuator]["k"]
    return (k1 * l + k2) * l + k3


def _stim_trial(rng, length_m, force_n, stim, velocity=None):
    n = length_m.size
    wobble = WOBBLE_M * np.sin(2 * np.pi * 35.0 * np.arange(n) / RATE_HZ) * (stim > 0)
    return {"length": length_m + wobble + rng.normal(0, LENGTH_NOISE_M, n),
            "force": force_n + FORCE_OFFSET_N + rng.normal(0, FORCE_NOISE_N, n), "stim": stim}


def isometric_trial(rng, actuator, pressure_kpa, l):
    """A hold at ``l`` L/Lo: 0.1 s baseline, 0.35 s stimulus with a first-order rise, 0.05 s relaxation."""
    t = np.arange(int(0.5 * RATE_HZ)) / RATE_HZ
    on = (t >= 0.1) & (t < 0.45)
    active = flo_n(actuator, pressure_kpa) * fl_normalized(actuator, l)
    passive = flo_n(actuator, pressure_kpa) * PASSIVE_REL * max(l - 1.0, 0.0) / 0.15
    rise = np.where(on, 1 - np.exp(-(t - 0.1) / 0.01), 0.0)
    after = t >= 0.45
    rise[after] = (1 - np.exp(-0.35 / 0.01)) * np.exp(-(t[after] - 0.45) / 0.01)
    return _stim_trial(rng, np.full(t.size, l * LO_M), passive + active * rise, on.astype(float))


def _hill_shortening(actuator, f0, load_rel, t_run):
    """Shortening [m] under the constant force ``load_rel`` F0 by Hill's law at the current length, in
    the multiplicative form the tool normalizes by, ``F = FL(L) f(V)`` with ``f`` eq (2) normalized
    (``a = a_rel FL(L)``, ``b = a_rel V0``), integrated sample by sample; the velocity settles onto it
    with a 1 ms lag."""
    truth = ACTUATORS[actuator]
    b, force = truth["a_rel"] * truth["v0_m_s"], load_rel * f0
    out, moved = np.empty(t_run.size), 0.0
    for i, t in enumerate(t_run):
        length = LO_M - RECOIL_M * (1 - np.exp(-t / 5e-4)) - moved
        fl = f0 * fl_normalized(actuator, length / LO_M) / fl_normalized(actuator, 1.0)
        a = truth["a_rel"] * fl
        moved += max(b * (fl - force) / (force + a), 0.0) * (1 - np.exp(-t / 1e-3)) / RATE_HZ
        out[i] = moved
    return out


def release_trial(rng, actuator, pressure_kpa, load_rel):
    """A quick release at Lo against ``load_rel`` F0: a 0.15 s isometric hold under stimulus, shortening
    by Hill's law at the current length for 0.1 s, then the stimulus off and a re-stretch ramp back to Lo."""
    f0 = flo_n(actuator, pressure_kpa) * fl_normalized(actuator, 1.0)   # F0 at Lo
    pre, hold, run, ramp, post = (int(s * RATE_HZ) for s in (0.05, 0.15, 0.1, 0.1, 0.1))
    t_run = np.arange(1, run + 1) / RATE_HZ
    # series-elastic recoil (0.2 mm in ~1 ms), then the velocity settling onto Hill's with a 1 ms lag
    shortening = RECOIL_M * (1 - np.exp(-t_run / 5e-4)) + _hill_shortening(actuator, f0, load_rel, t_run)
    back = np.linspace(LO_M - shortening[-1], LO_M, ramp)
    length = np.r_[np.full(pre + hold, LO_M), LO_M - shortening, back, np.full(post, LO_M)]
    tau = 0.01
    t_hold = np.arange(hold) / RATE_HZ
    force = np.r_[np.zeros(pre), f0 * (1 - np.exp(-t_hold / tau)), np.full(run, load_rel * f0),
                  load_rel * f0 * np.exp(-np.arange(ramp) / RATE_HZ / tau), np.zeros(post)]
    stim = np.r_[np.zeros(pre), np.ones(hold + run), np.zeros(ramp + post)]
    return _stim_trial(rng, length, force, stim)


def write_recording(path: Path, trials) -> Path:
    """Concatenate the trials (0.05 s quiet gap between them) and write a rig CSV with units in the headers."""
    gap = int(0.05 * RATE_HZ)
    cols = {"length": [], "force": [], "stim": []}
    for trial in trials:
        for key in cols:
            pad = trial[key][-1] if key == "length" else (trial["force"][-1] if key == "force" else 0.0)
            cols[key] += [trial[key], np.full(gap, pad)]
    data = {k: np.concatenate(v) for k, v in cols.items()}
    time = np.arange(data["length"].size) / RATE_HZ
    block = np.column_stack([time, data["length"] * 1e3, data["force"], data["stim"]])
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("time [s],length [mm],force [N],stim\n")
        np.savetxt(handle, block, delimiter=",", fmt=("%.5f", "%.5f", "%.4f", "%.0f"))
    return path


def write_study(root: Path, repeats: int = 4, actuators=tuple(ACTUATORS), seed: int = 18):
    """Write ``len(actuators) x 3 pressures x 2 protocols x repeats`` recordings under ``root`` and a
    manifest CSV; returns ``(manifest_path, rows)`` with one dict per file."""
    rng = np.random.default_rng(seed)
    rows = []
    root.mkdir(parents=True, exist_ok=True)
    for actuator in actuators:
        for pressure in PRESSURES_KPA:
            for rep in range(1, repeats + 1):
                for protocol in ("isometric", "release"):
                    if protocol == "isometric":
                        trials = [isometric_trial(rng, actuator, pressure, l) for l in LENGTHS]
                    else:
                        trials = [release_trial(rng, actuator, pressure, f) for f in LOADS]
                    name = f"{actuator}_{pressure}kPa_{protocol}_{rep}.csv"
                    write_recording(root / name, trials)
                    rows.append({"file": name, "actuator": actuator, "condition": f"{pressure} kPa",
                                 "trial": f"{protocol}-{rep}"})
    manifest = root / "manifest.csv"
    manifest.write_text("file,actuator,condition,trial\n" + "".join(
        f"{r['file']},{r['actuator']},{r['condition']},{r['trial']}\n" for r in rows), encoding="utf-8")
    return manifest, rows
