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


def write_ddf(path: Path, rate_hz: float, length_m, force_n, stim=None, protocol_lines=(),
              comment: str = "synthetic fixture", end_row: bool = False) -> Path:
    """A DMC v5.3 data file as the rig writes it: header, calibration (AI0 1 mm/V, AI1 500 mN/V),
    protocol array, volts with six decimals, optionally the end-of-record row of zeros."""
    ai0 = np.asarray(length_m) * 1e3 / CALIBRATION["AI0"][1] - CALIBRATION["AI0"][2]
    ai1 = np.asarray(force_n) * 1e3 / CALIBRATION["AI1"][1] - CALIBRATION["AI1"][2]
    channels = list(CALIBRATION)
    lines = ["DMCv5.3 Data File", f"Sample Frequency (Hz): {int(rate_hz)}", "Reference Area: NaN sq. mm",
             "Reference Force: NaN mN", "Reference Length: NaN mm", "Calibration Data:",
             "Channel\t" + "\t".join(channels),
             "Units\t" + "\t".join(CALIBRATION[c][0] for c in channels),
             "Scale (units/V)\t" + "\t".join(f"{CALIBRATION[c][1]:.6f}" for c in channels),
             "Offset (volts)\t" + "\t".join(f"{CALIBRATION[c][2]:.6f}" for c in channels),
             "TADs\t" + "\t".join("0.000000" for _ in channels), "Test Comments:", comment, "",
             "Protocol Array:", "", *protocol_lines, "", "", "Test Data in Volts:", "",
             "Sample\tAI0\tAI1" + ("\tStim" if stim is not None else "")]
    for i in range(ai0.size):
        row = f"{i}\t{ai0[i]:.6f}\t{ai1[i]:.6f}"
        lines.append(row + (f"\t{int(stim[i])}" if stim is not None else ""))
    if end_row:
        lines.append(f"{ai0.size}\t0.000000\t0.000000" + ("\t0" if stim is not None else ""))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_tetanus_ddf(path: Path, *, protocol: bool = True, stim: bool = True) -> Path:
    """A DMC v5.3 file of one long tetanus; ``protocol``/``stim`` toggle the protocol array and Stim column."""
    t, length, force, pulses = tetanus_signals()
    lines = [f"0.000000\tStimulus-Tetanus\tStimulator\t{ONSET_S},100,0.5,{DURATION_S}\t",
             f"{t[-1] + 1 / RATE_HZ:.6f}\tStop\t\t\t"] if protocol else []
    return write_ddf(path, RATE_HZ, length, force, pulses if stim else None, lines, "synthetic tetanus fixture")


#: Short-tetanus fixture after the workloopR project's tetanus.ddf: 10 kHz, an 81 ms train at 275 Hz
#: from 0.1 s, a resting force of 140 mN, a peak of 2.6 N, the lever near 0.6 mm.
SHORT = {"rate_hz": 10000.0, "onset_s": 0.1, "duration_s": 0.081, "frequency_hz": 275.0, "pulse_ms": 0.2,
         "baseline_n": 0.140, "peak_n": 2.6, "lever_m": 0.6e-3, "wobble_m": 0.08e-3, "record_s": 0.4,
         "force_noise_n": 4e-3, "length_noise_m": 2e-6, "twitch_time_s": 0.015}


def short_tetanus_signals(seed: int = 11):
    """Time [s], lever position [m], force [N], stim (0/1) and the noiseless force of a short, unfused tetanus.

    Each pulse adds a twitch ``(t/tc) exp(1 - t/tc)`` (contraction time ``tc``); the summed drive
    saturates as ``1 - exp(-S)`` (so the force ripples at the pulse rate and keeps rising through the
    train), scaled to the peak. The servo gives way with force and rings at 180 Hz: the lever moves by
    about ``wobble_m`` during the contraction.
    """
    c = SHORT
    rng = np.random.default_rng(seed)
    t = np.arange(int(c["record_s"] * c["rate_hz"])) / c["rate_hz"]
    pulses = c["onset_s"] + np.arange(0.0, c["duration_s"], 1.0 / c["frequency_hz"])
    lag = t[:, None] - pulses[None, :]
    kernel = np.where(lag > 0, lag / c["twitch_time_s"] * np.exp(1 - lag / c["twitch_time_s"]), 0.0)
    drive = 1.0 - np.exp(-0.04 * kernel.sum(axis=1))
    active = (c["peak_n"] - c["baseline_n"]) * drive / drive.max()
    clean = c["baseline_n"] + active
    relative = active / active.max()
    lever = c["lever_m"] - 0.75 * c["wobble_m"] * relative + 0.25 * c["wobble_m"] * relative * np.sin(2 * np.pi * 180 * t)
    stim = np.zeros(t.size, dtype=int)
    for p in pulses:
        i = int(round(p * c["rate_hz"]))
        stim[i:i + max(1, int(round(c["pulse_ms"] * 1e-3 * c["rate_hz"])))] = 1
    force = clean + rng.normal(0.0, c["force_noise_n"], t.size)
    length = lever + rng.normal(0.0, c["length_noise_m"], t.size)
    return t, length, force, stim, clean


def write_short_tetanus_ddf(path: Path, *, protocol: bool = True) -> Path:
    """The short tetanus as a DMC file, with ``Stimulus-Tetanus 0.1,275,0.2,0.081`` in its protocol array."""
    c = SHORT
    t, length, force, stim, _ = short_tetanus_signals()
    lines = [f"0.000000\tStimulus-Tetanus\tStimulator\t{c['onset_s']},{c['frequency_hz']:g},{c['pulse_ms']},"
             f"{c['duration_s']}\t", f"{c['record_s']:.6f}\tStop\t\t\t"] if protocol else []
    return write_ddf(path, c["rate_hz"], length, force, stim, lines, "synthetic short tetanus", end_row=True)


#: Work-loop fixture: a 4-cycle 10 Hz sine of 1 mm amplitude, a 3-pulse 200 Hz train each cycle.
LOOP = {"rate_hz": 5000.0, "wait_s": 0.05, "frequency_hz": 10.0, "amplitude_mm": 1.0, "cycles": 4,
        "lever_m": 0.5e-3, "passive_n": 0.3, "stiffness_n_per_m": 200.0, "active_n": 1.5, "after_s": 0.1}


def work_loop_signals(seed: int = 5):
    """Time [s], lever position [m], force [N] and stim of a work loop (sine length, phased bursts)."""
    c = LOOP
    rng = np.random.default_rng(seed)
    duration = c["wait_s"] + c["cycles"] / c["frequency_hz"] + c["after_s"]
    t = np.arange(int(duration * c["rate_hz"])) / c["rate_hz"]
    phase = np.clip(t - c["wait_s"], 0.0, c["cycles"] / c["frequency_hz"])
    length = c["lever_m"] + c["amplitude_mm"] * 1e-3 * np.sin(2 * np.pi * c["frequency_hz"] * phase)
    bursts = c["wait_s"] + 0.02 + np.arange(c["cycles"]) / c["frequency_hz"]
    stim = np.zeros(t.size, dtype=int)
    active = np.zeros(t.size)
    for b in bursts:
        for k in range(3):
            stim[int(round((b + k / 200.0) * c["rate_hz"]))] = 1
        lag = t - b
        active += np.where(lag > 0, c["active_n"] * lag / 0.015 * np.exp(1 - lag / 0.015), 0.0)
    force = c["passive_n"] + c["stiffness_n_per_m"] * (length - c["lever_m"]) + active
    return (t, length + rng.normal(0, 2e-6, t.size), force + rng.normal(0, 3e-3, t.size), stim)


def write_work_loop_ddf(path: Path, *, protocol: bool = True) -> Path:
    """The work loop as a DMC file: ``Stimulus-Train``, ``Sine Wave``, train off, ``Stop``."""
    c = LOOP
    t, length, force, stim = work_loop_signals()
    lines = ["0.000000\tStimulus-Train\tStimulator\t.07,200,0.2,3,10\t",
             f"{c['wait_s']:.6f}\tSine Wave\tLength Out\t{c['frequency_hz']:g},{c['amplitude_mm']:g},{c['cycles']}\t",
             "0.000000\tStimulus-Train\tStimulator\t0,0,0,0,0\t",
             f"{c['after_s']:.6f}\tStop\t\t\t"] if protocol else []
    return write_ddf(path, c["rate_hz"], length, force, stim, lines, "synthetic work loop")
