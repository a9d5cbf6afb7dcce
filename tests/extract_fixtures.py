"""Small Aurora DMC (.ddf) tetanus recordings written by the extraction tests themselves."""

from __future__ import annotations

from pathlib import Path

import numpy as np

RATE_HZ = 2000.0
#: Tetanus fixture: stimulus onset and duration [s], passive and active force [N], length [m].
ONSET_S, DURATION_S = 0.2, 0.5
PASSIVE_N, ACTIVE_N, LENGTH_M = 0.020, 0.200, 0.0105
RISE_S, RELAX_S = 0.03, 0.05
#: Calibration: channel -> (unit, scale [unit/V], offset [V]).
CALIBRATION = {"AI0": ("mm", 1.0, 0.0), "AI1": ("mN", 500.0, 0.0)}


def tetanus_signals(seed: int = 7, duration_s: float = 1.0):
    """Time [s], length [m], force [N] and stim (0/1) of a fused tetanus at 100 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration_s * RATE_HZ)) / RATE_HZ
    on, off = ONSET_S, ONSET_S + DURATION_S
    rise = np.where(t >= on, 1.0 - np.exp(-(t - on) / RISE_S), 0.0)
    level = ACTIVE_N * (1.0 - np.exp(-DURATION_S / RISE_S))
    active = np.where(t < off, ACTIVE_N * rise, level * np.exp(-(t - off) / RELAX_S))
    force = PASSIVE_N + active + rng.normal(0.0, 2e-4, t.size)
    length = LENGTH_M + rng.normal(0.0, 1e-7, t.size)
    stim = np.zeros(t.size, dtype=int)
    pulses = np.arange(on, off, 0.01)
    stim[np.round(pulses * RATE_HZ).astype(int)] = 1
    return t, length, force, stim


def write_tetanus_ddf(path: Path, *, protocol: bool = True, stim: bool = True) -> Path:
    """A DMC v5.3 file of one tetanus; ``protocol``/``stim`` toggle the protocol array and Stim column."""
    t, length, force, pulses = tetanus_signals()
    ai0 = length * 1e3 / CALIBRATION["AI0"][1] - CALIBRATION["AI0"][2]
    ai1 = force * 1e3 / CALIBRATION["AI1"][1] - CALIBRATION["AI1"][2]
    channels = list(CALIBRATION)
    lines = ["DMCv5.3 Data File", f"Sample Frequency (Hz): {int(RATE_HZ)}", "Reference Area: NaN sq. mm",
             "Reference Force: NaN mN", "Reference Length: 10.5 mm", "Calibration Data:",
             "Channel\t" + "\t".join(channels),
             "Units\t" + "\t".join(CALIBRATION[c][0] for c in channels),
             "Scale (units/V)\t" + "\t".join(f"{CALIBRATION[c][1]:.6f}" for c in channels),
             "Offset (volts)\t" + "\t".join(f"{CALIBRATION[c][2]:.6f}" for c in channels),
             "TADs\t" + "\t".join("0.000000" for _ in channels), "Test Comments:", "synthetic tetanus fixture", "",
             "Protocol Array:", ""]
    if protocol:
        lines += [f"0.000000\tStimulus-Tetanus\tStimulator\t{ONSET_S},0.5,100,{DURATION_S}\t",
                  f"{t[-1] + 1 / RATE_HZ:.6f}\tStop\t\t\t"]
    lines += ["", "Test Data in Volts:", "", "Sample\tAI0\tAI1" + ("\tStim" if stim else "")]
    for i in range(t.size):
        row = f"{i}\t{ai0[i]:.6f}\t{ai1[i]:.6f}"
        lines.append(row + (f"\t{pulses[i]}" if stim else ""))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
