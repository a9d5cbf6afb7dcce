"""One trial of a rig recording as the physiology analyses need it: arrays in SI units plus its metadata.

A recording is opened with the project's rig readers (:func:`actuator_design.work.rigs.read_bench`), or
taken as an already-read tidy table. A table with a ``trial`` column yields one recording per trial.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from actuator_design.errors import ValidationError


@dataclass(frozen=True)
class Recording:
    """One trial: time [s], length [m], force [N], stim (any scale, 0 = off) and the table's metadata.

    Attributes
    ----------
    source : str
        File the trial came from (or ``"<table>"``).
    trial : object
        Trial id (1 for a file without a ``trial`` column).
    rate_hz : float
        Sample rate [Hz]; ``time`` is ``index / rate_hz`` from the trial's first sample when the file
        was written that way.
    protocol : tuple of dict
        The Aurora DMC protocol array (``wait_s``, ``action``, ``parameters``, ``parameter_values``), or ().
    """

    source: str
    trial: object
    rate_hz: float
    time: np.ndarray
    length: np.ndarray | None
    force: np.ndarray
    stim: np.ndarray | None
    activation: np.ndarray | None
    protocol: tuple = ()
    metadata: dict = field(default_factory=dict, repr=False)

    @property
    def where(self) -> str:
        """``"trial 3"``: where in the source an error was found."""
        return f"trial {self.trial}"

    def fail(self, message: str) -> ValidationError:
        """A ValidationError naming this recording's file and trial."""
        return ValidationError(message, source=self.source, where=self.where)


def _rate(time: np.ndarray, metadata: dict, source: str) -> float:
    rate = metadata.get("sample_rate_hz")
    if rate:
        return float(rate)
    dt = np.diff(time)
    dt = dt[dt > 0]
    if not dt.size:
        raise ValidationError("cannot tell the sample rate: time does not advance; give a time column",
                              source=source)
    return float(1.0 / np.median(dt))


def _column(table, name: str) -> np.ndarray | None:
    return table[name].to_numpy(dtype=float) if name in table.columns else None


def open_table(table_or_path, *, format=None, mapping=None, profile=None):
    """The tidy table and a display name: read a rig file, or pass a table through."""
    if isinstance(table_or_path, (str, os.PathLike)):
        from actuator_design.work.rigs import read_bench

        return read_bench(table_or_path, format=format, mapping=mapping, profile=profile), os.fspath(table_or_path)
    meta = table_or_path.attrs.get("actuator_design") or {}
    return table_or_path, str(meta.get("source") or "<table>")


def recordings(table_or_path, *, format=None, mapping=None, profile=None) -> list[Recording]:
    """The trials of a rig file or tidy table as :class:`Recording` objects, in table order.

    Parameters
    ----------
    table_or_path : path-like or pandas.DataFrame
        A rig file in any format the rig readers read, or a tidy table.
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench`; the profile's gear ratios and signs (position
        inversion) are applied there.
    """
    table, source = open_table(table_or_path, format=format, mapping=mapping, profile=profile)
    meta = dict(table.attrs.get("actuator_design") or {})
    if "force" not in table.columns or "time" not in table.columns:
        raise ValidationError("the table has no force or time column; map them (mapping force=CHANNEL)",
                              source=source)
    if "trial" in table.columns:
        groups = [(key, part) for key, part in table.groupby("trial", sort=False)]
    else:
        groups = [(1, table)]
    out = []
    for trial, part in groups:
        time = part["time"].to_numpy(dtype=float)
        out.append(Recording(source=source, trial=trial, rate_hz=_rate(time, meta, source), time=time,
                             length=_column(part, "length"), force=part["force"].to_numpy(dtype=float),
                             stim=_column(part, "stim"), activation=_column(part, "activation"),
                             protocol=tuple(meta.get("protocol") or ()), metadata=meta))
    return out


def protocol_action(recording: Recording, prefix: str) -> dict | None:
    """The first protocol step whose action starts with ``prefix`` (case-insensitive), or None."""
    for step in recording.protocol:
        if str(step.get("action") or "").lower().startswith(prefix.lower()):
            return step
    return None
