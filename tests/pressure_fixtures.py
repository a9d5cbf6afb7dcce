"""Pneumatic-muscle recordings written the way a McKibben rig writes them: one plain table (time, length,
force, pressure), no trial column, no stim channel, the pressure being the activation.

Every hold is simulated on the bundled campaign's pneumatic model (data/tools/generate_bench.py, on
:mod:`actuator_design.work.simulation`): the valve opens, the chamber fills through it (tens to
hundreds of milliseconds), the regulator holds the level, then the valve vents and the chamber
exhausts through it. On top of the simulated traces come what the model leaves out and a rig records:

- the regulator's **overshoot** after the fill (``OVERSHOOT`` of the set point in the supply-side
  pressure reading, decaying with ``OVERSHOOT_TAU_S``; the chamber, and so the force, sees a third of it);
- the regulator's **ripple** (``RIPPLE`` of the set point at ``RIPPLE_HZ`` in the pressure reading;
  the chamber's volume filters it to a tenth in the force);
- the length servo's **wobble** (``WOBBLE_M`` at ``WOBBLE_HZ``) and the generator's sensor noise and
  offsets (load cell, length transducer, pressure transducer).

The force's response to the added pressure is the model's own static slope dF/dP at that length.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


OVERSHOOT, OVERSHOOT_TAU_S = 0.08, 0.05
RIPPLE, RIPPLE_HZ = 0.015, 23.0
WOBBLE_M, WOBBLE_HZ = 1.5e-5, 31.0
#: Valve opening after the start of each hold [s]; vented tail before its end [s].
OPEN_S, VENT_S = 0.25, 0.35


def _regulator(t, open_s, close_s, level_pa, filled_s):
    """Overshoot + ripple [Pa] of the supply reading while the valve is open (zero elsewhere)."""
    on = (t >= open_s) & (t < close_s)
    after = np.clip(t - filled_s, 0.0, None)
    overshoot = np.where(t >= filled_s, OVERSHOOT * level_pa * np.exp(-after / OVERSHOOT_TAU_S), 0.0)
    ripple = RIPPLE * level_pa * np.sin(2 * np.pi * RIPPLE_HZ * t + 0.7)
    return np.where(on, overshoot + ripple, 0.0), np.where(on, overshoot / 3 + ripple / 10, 0.0)


def hold(gen, length_m, pressure_pa, duration_s, vent=True, initial_pa=0.0, open_s=OPEN_S):
    """One isometric hold at ``length_m`` [m]: valve opens at ``open_s`` to ``pressure_pa`` [Pa] (0: passive,
    the valve never opens) from a chamber at ``initial_pa``, and vents VENT_S before the end (``vent``);
    columns and the truth."""
    from actuator_design.work.simulation import Supply, simulate_isometric

    fs = gen.RECORDING["sample_rate_hz"]
    close = duration_s - VENT_S if vent else math.inf
    supply = Supply(open_s=open_s, close_s=close, pressure_pa=pressure_pa) if pressure_pa else Supply(open_s=math.inf)
    rec = simulate_isometric(gen.rig("bare", pressure_pa or None), length_m, duration_s, fs, supply, initial_pa)
    t, p, f = rec.time_s, rec.pressure_pa.copy(), rec.force_n.copy()
    truth = {"length_m": length_m, "pressure_pa": pressure_pa, "open_s": open_s if pressure_pa else None,
             "close_s": close if pressure_pa else None,
             "active_force_n": gen.active_isometric_force(length_m, pressure_pa) if pressure_pa else 0.0,
             "passive_force_n": gen.bladder_force(length_m)}
    if pressure_pa:
        filled = float(t[np.argmax(p >= 0.9 * pressure_pa)]) if np.any(p >= 0.9 * pressure_pa) else close
        slope = (gen.active_isometric_force(length_m, 1.01 * pressure_pa)
                 - gen.active_isometric_force(length_m, 0.99 * pressure_pa)) / (0.02 * pressure_pa)
        reading, chamber = _regulator(t, open_s, close, pressure_pa, filled)
        p, f = p + reading, f + slope * chamber
        truth["filled_s"] = filled
    return {"length": rec.length_m, "force": f, "pressure": p}, truth


def staircase(gen, length_m, levels_pa, level_s):
    """One hold whose pressure climbs ``levels_pa`` without venting (a regulator stepped up, each level
    held ``level_s`` [s]), then vents; columns and one truth per level."""
    parts, truths, previous = [], [], 0.0
    for k, level in enumerate(levels_pa):
        last = k == len(levels_pa) - 1
        first = k == 0
        columns, truth = hold(gen, length_m, level, (OPEN_S if first else 0.0) + level_s + (VENT_S if last else 0.0),
                              vent=last, initial_pa=previous, open_s=OPEN_S if first else 0.0)
        parts.append(columns)
        truths.append(truth)
        previous = float(columns["pressure"][-1]) if not last else 0.0
    return {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}, truths


def move(gen, length_from, length_to, speed_m_s=0.05, settle_s=0.1):
    """A vented length change between two holds (the rig moving the muscle to its next length)."""
    from actuator_design.work.simulation import Supply, simulate_length_ramp

    fs = gen.RECORDING["sample_rate_hz"]
    duration = abs(length_to - length_from) / speed_m_s + settle_s
    rec = simulate_length_ramp(gen.rig("bare"), length_from, length_to, speed_m_s, 0.0, duration, fs,
                               Supply(open_s=math.inf))
    return {"length": rec.length_m, "force": rec.force_n, "pressure": rec.pressure_pa}


def record(gen, pieces, seed=11):
    """Concatenate simulated pieces into one recording: wobble, noise and offsets added; time [s]."""
    rec = gen.RECORDING
    rng = np.random.default_rng(seed)
    columns = {c: np.concatenate([p[c] for p in pieces]) for c in ("length", "force", "pressure")}
    t = np.arange(columns["length"].size) / rec["sample_rate_hz"]
    wobble = WOBBLE_M * np.sin(2 * np.pi * WOBBLE_HZ * t)
    return {"time": t,
            "length": gen.noisy(rng, columns["length"] + wobble, rec["length_noise_m"], rec["length_offset_m"]),
            "force": gen.noisy(rng, columns["force"], rec["force_noise_n"], rec["force_offset_n"]),
            "pressure": gen.noisy(rng, columns["pressure"], rec["pressure_noise_pa"], rec["pressure_offset_pa"])}


def write_plain(path: Path, columns: dict) -> Path:
    """The recording as a pneumatic rig writes it: ``time [s], length [mm], force [N], pressure [kPa]``."""
    import pandas as pd

    pd.DataFrame({"time [s]": columns["time"], "length [mm]": columns["length"] * 1e3,
                  "force [N]": columns["force"], "pressure [kPa]": columns["pressure"] / 1e3}).to_csv(
        path, index=False, float_format="%.6f")
    return path
