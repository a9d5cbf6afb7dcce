"""Aurora DMC (.ddf) recordings for the physiology tests, written the way DMC writes them.

Layout as the real DMC v5.3 files: header, calibration block of AI0..AI7, AO0, AO1, comments, protocol
array, ``Test Data in Volts`` with every channel, 10 kHz, 6 decimals and the end-of-record row of zeros.
Signals carry sensor noise, a pre-stimulus baseline and, for length, servo wobble.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

RATE_HZ = 10000.0
#: Calibration of the fixtures: channel -> (unit, scale [unit/V]); offsets are 0 as in the real files.
CALIBRATION = {"AI0": ("mm", 1.0), "AI1": ("mN", 500.0), "AI2": ("TTL", 0.2), "AI3": ("", 0.0),
               "AI4": ("", 0.0), "AI5": ("", 0.0), "AI6": ("", 0.0), "AI7": ("", 0.0),
               "AO0": ("mm", 1.0), "AO1": ("mN", 500.0)}


def write_ddf(path: Path, length_mm: np.ndarray, force_mn: np.ndarray, stim: np.ndarray | None,
              protocol: list[str], seed: int = 3, comment: str = "physiology fixture") -> Path:
    """Write a DMC v5.3 file; ``protocol`` lines are ``wait\\taction\\tport\\tparameters``."""
    rng = np.random.default_rng(seed)
    n = length_mm.size
    volts = {"AI0": length_mm / 1.0, "AI1": force_mn / 500.0}
    for name in ("AI2", "AI3", "AI4", "AI5", "AI6", "AI7"):
        volts[name] = rng.normal(0.0, 3e-3, n)
    volts["AO0"] = np.round(length_mm, 3)
    volts["AO1"] = np.zeros(n)
    channels = list(CALIBRATION)
    lines = ["DMCv5.3 Data File", f"Sample Frequency (Hz): {int(RATE_HZ)}", "Reference Area: NaN sq. mm",
             "Reference Force: NaN mN", "Reference Length: NaN mm", "Calibration Data:",
             "Channel\t" + "\t".join(channels), "Units\t" + "\t".join(CALIBRATION[c][0] for c in channels),
             "Scale (units/V)\t" + "\t".join(f"{CALIBRATION[c][1]:.6f}" for c in channels),
             "Offset (volts)\t" + "\t".join("0.000000" for _ in channels),
             "TADs\t" + "\t".join("0.000000" for _ in channels), "Test Comments:", comment, "",
             "Protocol Array:", "", *protocol, "", "", "Test Data in Volts:", "",
             "Sample\t" + "\t".join(channels) + ("\tStim" if stim is not None else "")]
    for i in range(n):
        row = f"{i}\t" + "\t".join(f"{volts[c][i]:.6f}" for c in channels)
        lines.append(row + (f"\t{int(stim[i])}" if stim is not None else ""))
    lines.append(f"{n}\t" + "\t".join("0.000000" for _ in channels) + ("\t0" if stim is not None else ""))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def tetanus_signals(seed: int = 11, onset_s: float = 0.1, duration_s: float = 0.2, total_s: float = 0.5,
                    rise_s: float = 0.012, relax_s: float = 0.025, baseline_mn: float = 180.0,
                    active_mn: float = 900.0, pulse_hz: float = 100.0):
    """Length [mm], force [mN], stim (0/1) of an isometric tetanus with first-order rise and fall.

    Pulses of 2 samples (0.2 ms) at ``pulse_hz`` from ``onset_s`` for ``duration_s``; force noise 0.6 mN
    rms, a 0.4 mN ripple at the pulse frequency during the tetanus, length servo wobble 2 µm at 60 Hz.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(total_s * RATE_HZ))) / RATE_HZ
    on, off = onset_s, onset_s + duration_s
    plateau = active_mn * (1.0 - np.exp(-duration_s / rise_s))
    active = np.where(t < on, 0.0, np.where(t < off, active_mn * (1.0 - np.exp(-(t - on) / rise_s)),
                                            plateau * np.exp(-(t - off) / relax_s)))
    ripple = np.where((t >= on) & (t < off), 0.4 * np.sin(2 * np.pi * pulse_hz * (t - on)), 0.0)
    force = baseline_mn + active + ripple + rng.normal(0.0, 0.6, t.size)
    length = 5.0 + 0.002 * np.sin(2 * np.pi * 60.0 * t) + rng.normal(0.0, 5e-4, t.size)
    stim = np.zeros(t.size, dtype=int)
    starts = np.round(np.arange(on, off - 1e-9, 1.0 / pulse_hz) * RATE_HZ).astype(int)
    stim[starts] = 1
    stim[starts + 1] = 1
    return t, length, force, stim


def work_loop_signals(seed: int = 5, frequency_hz: float = 10.0, cycles: int = 5, amplitude_mm: float = 1.5,
                      damping_mn_s_per_mm: float = 4.0, stiffness_mn_per_mm: float = 60.0,
                      rest_s: float = 0.05, stim_phase: float = 0.1):
    """Length [mm], force [mN], stim of a sinusoidal work loop against a spring-damper actuator.

    Length ``L0 + A sin(2π f t)`` for ``cycles`` cycles between rests of ``rest_s``; force
    ``F0 + k (L − L0) + c · v`` with shortening velocity ``v = −dL/dt``, so the net work per cycle is
    ``c π ω A²`` (ω = 2π f). Sensor noise 0.5 mN, servo wobble 1 µm at 180 Hz; a 4-pulse 300 Hz train
    each cycle at ``stim_phase`` of a cycle after each length upcrossing.
    """
    rng = np.random.default_rng(seed)
    period = 1.0 / frequency_hz
    t = np.arange(int(round((2 * rest_s + cycles * period) * RATE_HZ))) / RATE_HZ
    s = np.clip(t - rest_s, 0.0, cycles * period)
    omega = 2 * np.pi * frequency_hz
    length = 5.0 + amplitude_mm * np.sin(omega * s) + 0.001 * np.sin(2 * np.pi * 180.0 * t)
    moving = (t > rest_s) & (t < rest_s + cycles * period)
    shortening_mm_s = np.where(moving, -amplitude_mm * omega * np.cos(omega * s), 0.0)
    force = 400.0 + stiffness_mn_per_mm * (length - 5.0) + damping_mn_s_per_mm * shortening_mm_s
    force = force + rng.normal(0.0, 0.5, t.size)
    length = length + rng.normal(0.0, 2e-4, t.size)
    stim = np.zeros(t.size, dtype=int)
    for k in range(cycles):
        first = rest_s + (k + stim_phase) * period
        for pulse in range(4):
            i = int(round((first + pulse / 300.0) * RATE_HZ))
            stim[i:i + 2] = 1
    return t, length, force, stim


def write_work_loop(path: Path, frequency_hz: float = 10.0, cycles: int = 5, **kwargs) -> Path:
    """A DMC work-loop file with a Stimulus-Train and a Sine Wave step (amplitude 3 mm peak to peak)."""
    t, length, force, stim = work_loop_signals(frequency_hz=frequency_hz, cycles=cycles, **kwargs)
    protocol = [f"0.000000\tStimulus-Train\tStimulator\t.06, 300, 0.2, 4, {frequency_hz:g}\t",
                f"0.050000\tSine Wave\tLength Out\t{frequency_hz:g},3,{cycles}\t", "0.000000\tStop\t\t\t"]
    return write_ddf(path, length, force, stim, protocol)
