"""One trial's columns and, computed once, what several rules read from them.

Deciding a trial's protocol and extracting its point read the same few signals again and again: the
smoothed length and force, the Savitzky–Golay velocity, the force noise. :class:`TrialData` holds
the trial's columns (it is a read-only mapping of them, so extractors take it where they took a
dict) and computes each of those on first use, with the very helpers of :mod:`.signals`, so every
rule sees the values it would have computed itself.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from actuator_design.work.extract.signals import SMOOTHING_S, derivative, noise_level, smooth


class TrialData(Mapping):
    """The columns of one trial (``time`` [s], ``length`` [m], ``force`` [N], optional ``activation``)
    sampled at ``rate_hz`` [Hz], with their smoothed versions, derivatives and noise computed once.

    Parameters
    ----------
    columns : dict of numpy.ndarray
        The trial's columns, all the same length.
    rate_hz : float
        Sample rate [Hz].
    """

    __slots__ = ("_columns", "rate_hz", "_memo")

    def __init__(self, columns: dict, rate_hz: float):
        self._columns = columns
        self.rate_hz = rate_hz
        self._memo: dict = {}

    @classmethod
    def of(cls, data, rate_hz: float) -> TrialData:
        """``data`` itself when it is a :class:`TrialData` at ``rate_hz``, else one over its columns."""
        if isinstance(data, TrialData) and data.rate_hz == rate_hz:
            return data
        return cls(dict(data), rate_hz)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __iter__(self):
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    def __repr__(self) -> str:
        n = len(next(iter(self._columns.values()))) if self._columns else 0
        return f"TrialData({', '.join(self._columns)}; {n} samples at {self.rate_hz:g} Hz)"

    def _once(self, key: tuple, compute, *args):
        """``compute(*args)``, computed on the first call with ``key`` only."""
        value = self._memo.get(key)
        if value is None:
            value = self._memo[key] = compute(*args)
        return value

    def smooth(self, name: str, span_s: float = SMOOTHING_S) -> np.ndarray:
        """:func:`.signals.smooth` of column ``name`` over ``span_s`` [s] (read-only)."""
        return self._once(("smooth", name, span_s), _frozen, smooth, self[name], self.rate_hz, span_s)

    def derivative(self, name: str, span_s: float = SMOOTHING_S) -> np.ndarray:
        """:func:`.signals.derivative` of column ``name`` over ``span_s`` [s] [unit/s] (read-only)."""
        return self._once(("derivative", name, span_s), _frozen, derivative, self[name], self.rate_hz, span_s)

    def shortening(self, span_s: float = SMOOTHING_S) -> np.ndarray:
        """Shortening velocity ``v = -dL/dt`` [m/s] of the length over ``span_s`` [s] (read-only)."""
        return self._once(("shortening", span_s), _frozen, np.negative, self.derivative("length", span_s))

    def noise(self, name: str) -> float:
        """:func:`.signals.noise_level` of column ``name`` [its unit]."""
        return self._once(("noise", name), noise_level, self[name])

    def head(self, stop: int) -> TrialData:
        """The trial's first ``stop`` samples (a new trial: its signals are computed afresh)."""
        return TrialData({c: a[:stop] for c, a in self._columns.items()}, self.rate_hz)


def _frozen(compute, *args) -> np.ndarray:
    """``compute(*args)`` made read-only, so that a rule cannot change what the others read."""
    values = compute(*args)
    values.setflags(write=False)
    return values


__all__ = ["TrialData"]
