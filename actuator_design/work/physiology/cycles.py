"""Split a work-loop recording into length cycles as workloopR's ``select_cycles`` does.

The position is smoothed (:func:`.filters.workloopr_smooth`), and its peaks are found as pracma's
``findpeaks(x, nups = q)`` finds them: runs of at least ``q`` rising steps followed by at least ``q``
falling steps, with ``q = floor(rate / (4 f)) - 1`` for cycle frequency ``f`` (a quarter cycle). Each
peak has a start (the trough before it) and an end (the trough after it). Cycle boundaries, counted from
1 in workloopR's way and converted here to 0-based sample indices:

- ``lo``: halfway between each trough and the next peak (``round``, half to even as in R); the first
  boundary is the first trough and the last one is the last peak;
- ``p2p``: the peaks;
- ``t2t``: the troughs before each peak, and the trough after the last one.

The samples before the first boundary and after the last one belong to no cycle. Cycles are numbered
from 1. workloopR warns that the first and last extrema can be misplaced: plot the cycles.

References
----------
Baliga VB, Senthivasan S (2019). workloopR, J Open Source Softw 4(43), 1856 (``select_cycles``).
Borchers HW. pracma: Practical numerical math functions (``findpeaks``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from actuator_design.work.physiology.filters import workloopr_smooth

CYCLE_DEFINITIONS = ("lo", "p2p", "t2t")


@dataclass(frozen=True)
class Peaks:
    """Peaks of a signal, 0-based indices: ``peak``, the trough ``start`` before it and ``end`` after it."""

    peak: np.ndarray
    start: np.ndarray
    end: np.ndarray


def find_peaks_pracma(values: np.ndarray, min_steps: int) -> Peaks:
    """Peaks as ``pracma::findpeaks(values, nups = min_steps)`` (``ndowns = nups``, zeros break runs).

    Parameters
    ----------
    values : numpy.ndarray
        The signal.
    min_steps : int
        Minimum number of strictly rising, then strictly falling, steps around a peak.
    """
    steps = np.sign(np.diff(np.asarray(values, dtype=float)))
    text = "".join(np.where(steps > 0, "+", np.where(steps < 0, "-", "0")))
    pattern = re.compile(r"\+{%d,}-{%d,}" % (min_steps, min_steps))
    peak, start, end = [], [], []
    for match in pattern.finditer(text):
        first, last = match.start(), match.end()  # the run covers samples first .. last
        peak.append(first + int(np.argmax(values[first:last + 1])))
        start.append(first)
        end.append(last)
    return Peaks(np.array(peak, dtype=int), np.array(start, dtype=int), np.array(end, dtype=int))


def quarter_cycle_steps(cycle_frequency_hz: float, rate_hz: float) -> int:
    """workloopR's minimum run length ``floor(0.25 · rate / f) - 1`` [samples]."""
    return int(np.floor(0.25 * (1.0 / cycle_frequency_hz) * rate_hz)) - 1


def cycle_boundaries(peaks: Peaks, definition: str) -> np.ndarray:
    """0-based start indices of the cycles plus the end (exclusive) of the last one.

    Parameters
    ----------
    peaks : Peaks
        Peaks of the smoothed position.
    definition : {"lo", "p2p", "t2t"}
        Cycle definition (see the module docstring).
    """
    if definition == "lo":
        # workloopR's 1-based split s ends a cycle at sample s, so the next one starts at 0-based index s.
        splits = np.round(((peaks.start + 1) + (peaks.peak + 1)) / 2.0).astype(int)
        splits[0] = peaks.start[0] + 1
        splits[-1] = peaks.peak[-1] + 1
        return splits
    if definition == "p2p":
        return peaks.peak + 1
    if definition == "t2t":
        return np.concatenate([peaks.start, peaks.end[-1:]]) + 1
    raise ValueError(f"unknown cycle definition {definition!r}; use one of {', '.join(CYCLE_DEFINITIONS)}")


def split_cycles(position: np.ndarray, cycle_frequency_hz: float, rate_hz: float,
                 definition: str = "lo") -> tuple[np.ndarray, Peaks]:
    """Cycle boundaries of a position record, as workloopR's ``select_cycles``.

    Parameters
    ----------
    position : numpy.ndarray
        Lever position or length [m] (any unit: the boundaries do not depend on it).
    cycle_frequency_hz : float
        Cycle frequency [Hz].
    rate_hz : float
        Sample rate [Hz].
    definition : {"lo", "p2p", "t2t"}
        Cycle definition.

    Returns
    -------
    boundaries : numpy.ndarray of int
        Cycle ``k`` (from 1) covers samples ``boundaries[k-1]`` to ``boundaries[k] - 1`` (0-based);
        empty when fewer than two boundaries are found.
    peaks : Peaks
        The peaks of the smoothed position.
    """
    peaks = find_peaks_pracma(workloopr_smooth(position), quarter_cycle_steps(cycle_frequency_hz, rate_hz))
    if peaks.peak.size == 0:
        return np.zeros(0, dtype=int), peaks
    return cycle_boundaries(peaks, definition), peaks
