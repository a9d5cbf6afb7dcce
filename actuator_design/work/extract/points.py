"""The whole extraction chain: rig files -> tidy tables -> trials -> steady-state points.

:func:`points_from_rigs` is the entry point the ``extract`` and ``fit`` commands and the report use;
:func:`points_from_table` does the same for a tidy table already in memory. In ``"auto"`` mode each
trial's protocol is decided from its data: a length that stays within 0.5 % is isometric; otherwise,
over the moving phase, the share of samples with velocity within 5 % of its median (a ramp) is
compared with the share with force within 2 % of its median (a constant-force release).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.domain.points import PROTOCOLS, BenchPoint
from actuator_design.errors import UsageError, ValidationError
from actuator_design.work.extract import isometric, isotonic, isovelocity
from actuator_design.work.extract.signals import derivative, smooth
from actuator_design.work.extract.trials import find_trials

PROTOCOL_CHOICES = ("auto",) + PROTOCOLS


@dataclass(frozen=True)
class ExtractSettings:
    """Tunable thresholds of the extraction (defaults documented in each extractor module).

    Attributes
    ----------
    min_plateau_s : float
        Shortest isometric plateau [s].
    isotonic_window_s : float
        Longest constant-force window of a release [s].
    passive_fraction : float
        An isometric hold whose activation is at most this fraction of the largest is passive.
    at_length_m : float or None
        Length [m] at which ramps are evaluated (None: each ramp's mid-length).
    """

    min_plateau_s: float = isometric.MIN_WINDOW_S
    isotonic_window_s: float = isotonic.WINDOW_S
    passive_fraction: float = 0.05
    at_length_m: float | None = None


def _rate(table, time: np.ndarray, source) -> float:
    meta = table.attrs.get("actuator_design") or {}
    rate = meta.get("sample_rate_hz")
    if rate:
        return float(rate)
    dt = np.diff(time)
    dt = dt[dt > 0]
    if not dt.size:
        raise ValidationError("cannot tell the sample rate (time does not advance)", source=source)
    return float(1.0 / np.median(dt))


def classify(data: dict, rate_hz: float) -> str:
    """``"isometric"``, ``"isotonic"`` or ``"isovelocity"`` from one trial's length and force."""
    length = smooth(data["length"], rate_hz)
    span = float(np.percentile(length, 99) - np.percentile(length, 1))
    if span <= isometric.ISOMETRIC_LENGTH_FRACTION * abs(float(np.median(length))):
        return "isometric"
    v = -derivative(data["length"], rate_hz)
    moving = np.abs(v) > max(isotonic.MIN_VELOCITY_M_S, 0.2 * float(np.max(np.abs(v))))
    vm, fm = v[moving], smooth(data["force"], rate_hz)[moving]
    steady_v = float(np.mean(np.abs(vm - np.median(vm)) <= 0.05 * abs(np.median(vm))))
    steady_f = float(np.mean(np.abs(fm - np.median(fm)) <= 0.02 * abs(np.median(fm))))
    return "isovelocity" if steady_v > steady_f else "isotonic"


def points_from_table(table, *, protocol: str = "auto", window=None, settings: ExtractSettings | None = None,
                      source: str | None = None) -> tuple[BenchPoint, ...]:
    """Steady-state points of one tidy bench table.

    Parameters
    ----------
    table : pandas.DataFrame
        Tidy table (:func:`actuator_design.work.rigs.read_bench`): ``time``, ``length``, ``force``;
        optional ``activation``, ``stim``, ``trial`` and protocol metadata in ``attrs``.
    protocol : {"auto", "isometric", "isotonic", "isovelocity"}
    window : str, (float, float) or sequence of them, optional
        Explicit window(s) [s], ``"T0:T1"``; they replace trial and window detection.
    settings : ExtractSettings, optional
    source : str, optional
        File name recorded in each point and named in messages.

    Returns
    -------
    tuple of BenchPoint
        In trial order; isometric points carry passive-subtracted force where unactivated data exist.

    Raises
    ------
    UsageError
        Unknown protocol.
    ValidationError
        Missing columns, no trials, a window outside the data, or a trial without a steady state
        (the message names the trial).
    """
    if protocol not in PROTOCOL_CHOICES:
        raise UsageError(f"unknown protocol '{protocol}'; choose one of {', '.join(PROTOCOL_CHOICES)}")
    settings = settings or ExtractSettings()
    meta = table.attrs.get("actuator_design") or {}
    source = source or meta.get("source") or "table"
    for column in ("length", "force"):
        if column not in table:
            raise ValidationError(f"the table has no {column} column; map it with --map {column}=<channel>",
                                  source=source)
    if isinstance(window, str) or (window is not None and len(window) == 2
                                   and all(isinstance(w, (int, float)) for w in window)):
        window = [window]
    trials = find_trials(table, windows=window, source=source)
    time = table["time"].to_numpy(dtype=float)
    rate = _rate(table, time, source)
    columns = [c for c in ("time", "length", "force", "activation") if c in table]
    arrays = {c: table[c].to_numpy(dtype=float) for c in columns}
    activation_unit = meta.get("activation_unit") if "activation" in table else None
    iso, others = [], []
    for trial in trials:
        data = {c: a[trial.start:trial.stop] for c, a in arrays.items()}
        kind = protocol if protocol != "auto" else classify(data, rate)
        if kind == "isometric":
            iso.append(isometric.extract_isometric(data, trial, rate, source=source, activation_unit=activation_unit,
                                                   min_window_s=settings.min_plateau_s))
        elif kind == "isotonic":
            others.append(isotonic.extract_isotonic(data, trial, rate, source=source,
                                                    activation_unit=activation_unit,
                                                    window_s=settings.isotonic_window_s))
        else:
            others.append(isovelocity.extract_isovelocity(data, trial, rate, source=source,
                                                          activation_unit=activation_unit,
                                                          at_length=settings.at_length_m))
    iso = isometric.subtract_passive(isometric.assign_roles(iso, settings.passive_fraction))
    index = {t.trial: k for k, t in enumerate(trials)}
    return tuple(sorted(iso + others, key=lambda p: index[p.trial]))


def points_from_rigs(paths, *, protocol: str = "auto", window=None, format=None, mapping=None, profile=None,
                     settings: ExtractSettings | None = None) -> tuple[BenchPoint, ...]:
    """Read rig files and extract their steady-state points (each file on its own).

    Parameters
    ----------
    paths : path-like or sequence of path-like
        Rig files in any format :func:`actuator_design.work.rigs.read_bench` reads.
    protocol, window, settings
        See :func:`points_from_table`.
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench`.

    Returns
    -------
    tuple of BenchPoint
        The points of every file, in file then trial order.
    """
    import os

    from actuator_design.work.rigs import read_bench

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    points: list[BenchPoint] = []
    for path in paths:
        table = read_bench(path, format=format, mapping=mapping, profile=profile)
        points.extend(points_from_table(table, protocol=protocol, window=window, settings=settings,
                                        source=os.fspath(path)))
    return tuple(points)


def points_frame(points):
    """The points as a pandas DataFrame with unit-carrying column names (for ``-o points.csv``)."""
    import json

    import pandas as pd

    rows = []
    for p in points:
        d = p.to_dict()
        rows.append({"source": d["source"], "trial": d["trial"], "protocol": d["protocol"], "role": d["role"],
                     "window_start_s": d["window_s"][0], "window_end_s": d["window_s"][1],
                     "length [mm]": d["length_mm"], "force [N]": d["force_n"],
                     "velocity [mm/s]": d["velocity_mm_s"],
                     "activation": d["activation"], "activation_unit": d["activation_unit"],
                     "total_force [N]": d["total_force_n"], "passive_force [N]": d["passive_force_n"],
                     "detection": d["detection"], "diagnostics": json.dumps(d["diagnostics"], allow_nan=False)})
    return pd.DataFrame(rows)
