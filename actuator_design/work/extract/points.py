"""The whole extraction chain: rig files -> tidy tables -> trials -> steady-state points.

:func:`extract_rigs` (and :func:`points_from_rigs`, its points only) is the entry point of the
``extract`` and ``fit`` commands and the report; :func:`extract_table` / :func:`points_from_table` do
the same for a tidy table already in memory.

Each trial's protocol is decided from evidence, in this order, and the evidence is kept on its point:

1. the protocol given (``protocol=``), or the rig profile's ``protocol``;
2. the recording's protocol metadata: the Aurora DMC protocol array (:mod:`.protocol`: a stimulus with
   no commanded motion is isometric, one during a ``Sine Wave`` a work loop, during a ``Ramp``
   isovelocity), or a header field naming the protocol (a TDMS ``protocol`` property, a Bluehill
   ``Test type``);
3. the signals (:func:`classify`): a length that stays within 0.5 % is isometric; a length that
   oscillates is a work loop; otherwise, over the moving phase (faster than a fifth of the median
   speed of the samples that move at all, so that a release's brief recoil does not set the scale),
   the share of samples with velocity within 5 % of its median (a ramp) is compared with the share with
   force within 2 % of its median (a constant-force release).

Before the signals are read, a re-stretch ramp after a release (:mod:`.motion`) is cut off the trial.
Work-loop trials give no steady-state point: they are listed as skipped with the advice to analyse
them with ``actuator-design workloop``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from actuator_design.domain.points import PROTOCOLS, BenchPoint, Extraction, SkippedTrial
from actuator_design.errors import UsageError, ValidationError
from actuator_design.work.extract import isometric, isotonic, isovelocity, motion, passive, stimulated
from actuator_design.work.extract import pressure_steps, release_or_ramp
from actuator_design.work.extract.protocol import metadata_protocol
from actuator_design.work.extract.signals import mean, median, percentiles
from actuator_design.work.extract.trialdata import TrialData
from actuator_design.work.extract.trials import FLOAT_COLUMNS, require_time, sample_rate, table_columns, trials_of

PROTOCOL_CHOICES = ("auto",) + PROTOCOLS
WORK_LOOP = "work loop"


@dataclass(frozen=True)
class ExtractSettings:
    """Tunable thresholds of the extraction (defaults documented in each extractor module).

    Attributes
    ----------
    min_plateau_s : float
        Shortest isometric plateau of a hold [s].
    isotonic_window_s : float
        Longest constant-force window of a release [s].
    passive_fraction : float
        An isometric hold whose activation is at most this fraction of the largest is passive.
    at_length_m : float or None
        Length [m] at which ramps are evaluated (None: each ramp's mid-length).
    strict : bool
        Refuse (ValidationError) a point that would carry a warning, instead of keeping it.
    subtract_passive : bool
        Subtract the passive force at each point's length (:mod:`.passive`); False keeps total force.
    """

    min_plateau_s: float = isometric.MIN_WINDOW_S
    isotonic_window_s: float = isotonic.WINDOW_S
    passive_fraction: float = 0.05
    at_length_m: float | None = None
    strict: bool = False
    subtract_passive: bool = True


def classify(data, rate_hz: float) -> tuple[str, str]:
    """Protocol of one trial from its length and force signals, and the evidence (rules in the module doc).

    Parameters
    ----------
    data : dict of numpy.ndarray or TrialData
        The trial's ``length`` [m] and ``force`` [N].
    rate_hz : float

    Returns
    -------
    (str, str)
        ``"isometric"``, ``"isotonic"``, ``"isovelocity"`` or ``"work loop"``, and why.
    """
    data = TrialData.of(data, rate_hz)
    kind, evidence, _ = _held_or_looping(data)
    return (kind, evidence) if kind is not None else _moving_kind(data)


def _held_or_looping(data: TrialData) -> tuple[str | None, str | None, list | None]:
    """The first rules of :func:`classify`: ``("isometric", evidence, None)``, ``("work loop",
    evidence, strokes)``, or ``(None, None, strokes)`` for a length that moves otherwise (the
    strokes of :func:`.motion.strokes`)."""
    length = data.smooth("length")
    low, high = percentiles(length, (1, 99))
    span = float(high - low)
    middle = abs(median(length))
    if span <= isometric.ISOMETRIC_LENGTH_FRACTION * middle:
        return "isometric", f"signals: length stays within {span * 1e3:.3g} mm (under 0.5 % of {middle * 1e3:.4g} mm)", None
    moves = motion.strokes(data["length"], data.rate_hz, data.shortening(motion.SPAN_S))
    if motion.is_work_loop(moves):
        return WORK_LOOP, motion.describe_work_loop(moves, data["length"]), moves
    return None, None, moves


def _moving_kind(data: TrialData) -> tuple[str, str]:
    """The last rule of :func:`classify`: a moving trial's ramp (constant velocity) or release
    (constant force), and the evidence: what its main stroke holds constant
    (:mod:`.release_or_ramp`), else the shares of its moving samples."""
    found = release_or_ramp.moving_kind(data, data.rate_hz)
    if found is not None:
        return found
    v = data.shortening()
    # "moving" is judged against the typical speed of the motion, not its peak: a release's recoil (the
    # series elasticity giving up force) is brief and much faster than the shortening that follows
    speed = np.abs(v)
    fast = speed[speed > isotonic.MIN_VELOCITY_M_S]
    typical = median(fast) if fast.size else float(np.max(speed))
    moving = speed > max(isotonic.MIN_VELOCITY_M_S, 0.2 * typical)
    vm, fm = v[moving], data.smooth("force")[moving]
    centre_v, centre_f = median(vm), median(fm)
    steady_v = mean(np.abs(vm - centre_v) <= 0.05 * abs(centre_v))
    steady_f = mean(np.abs(fm - centre_f) <= 0.02 * abs(centre_f))
    kind = "isovelocity" if steady_v > steady_f else "isotonic"
    return kind, (f"signals: while moving, {steady_v:.0%} of samples at constant velocity, {steady_f:.0%} at "
                  f"constant force")


def _cut_restretch(data: TrialData, trial, moves=None) -> tuple[TrialData, str | None]:
    """The trial's data without a re-stretch ramp after its release, and a note when one was cut
    (``moves``: the strokes of ``data["length"]`` when already found)."""
    if "length" not in data or trial.explicit:
        return data, None
    if moves is None:
        moves = motion.strokes(data["length"], data.rate_hz, data.shortening(motion.SPAN_S))
    cut = motion.restretch_start(moves, after=trial.active_start - trial.start)
    if cut is None or motion.is_work_loop(moves):
        return data, None
    t = data["time"]
    note = f"re-stretch ramp from {t[cut]:.4g} s to the trial's end excluded"
    return data.head(cut), note


def _decide(trial, data: TrialData, protocol, fallback) -> tuple[str, str, TrialData]:
    """The trial's protocol, its evidence and the data to extract from (order of the module doc).

    A re-stretch ramp is cut off before the signals are read, and off releases and ramps.
    """
    if protocol != "auto":
        kind, evidence = protocol, f"protocol '{protocol}' given"
    elif trial.hint:
        kind, evidence = trial.hint, trial.evidence
    elif fallback is not None:
        kind, evidence = fallback
    else:
        kind, evidence, moves = _held_or_looping(data)
        if kind is None:                 # a release or a ramp: classified after any re-stretch is cut
            data, cut = _cut_restretch(data, trial, moves)
            kind, evidence = classify(data, data.rate_hz) if cut else _moving_kind(data)
            if cut:
                evidence = f"{evidence}; {cut}"
        return kind, evidence, data
    if kind in ("isotonic", "isovelocity"):
        data, cut = _cut_restretch(data, trial)
        if cut:
            evidence = f"{evidence}; {cut}"
    return kind, evidence, data


def _context(trial, auto_trials):
    """For an explicit window: the detected trial it lies in (its protocol evidence and baseline)."""
    for other in auto_trials:
        if other.start <= trial.start < other.stop:
            return other
    return None


def _one_point(kind, evidence, data: TrialData, trial, settings, source, unit, context, force):
    """The point of one trial, with its evidence (dispatch to the extractor of ``kind``; ``force``: the
    whole table's force [N], for the baseline of an explicit window inside a stimulated trial)."""
    stimulated_trial = not trial.explicit and (trial.stimulus is not None or trial.detection == "stim channel")
    rate, common = data.rate_hz, {"source": source, "activation_unit": unit, "evidence": evidence}
    if kind == "isometric" and stimulated_trial:
        return stimulated.extract_stimulated(data, trial, rate, **common)
    if kind == "isometric":
        baseline = None
        if trial.explicit and context is not None and context.active_start - context.start >= 5 \
                and trial.start >= context.active_start and context.detection != "trial column":
            baseline = median(force[context.start:context.active_start])
        elif trial.detection.startswith(pressure_steps.DETECTION) and trial.active_start - trial.start >= 5:
            baseline = median(data["force"][:trial.active_start - trial.start])     # vented, at the same length
        return isometric.extract_isometric(data, trial, rate, min_window_s=settings.min_plateau_s,
                                           baseline_n=baseline, **common)
    if kind == "isotonic":
        return isotonic.extract_isotonic(data, trial, rate, window_s=settings.isotonic_window_s, **common)
    return isovelocity.extract_isovelocity(data, trial, rate, at_length=settings.at_length_m, **common)


def extract_table(table, *, protocol: str = "auto", window=None, settings: ExtractSettings | None = None,
                  source: str | None = None, profile_protocol: str | None = None) -> Extraction:
    """Steady-state points of one tidy bench table, and the trials that gave none.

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
    profile_protocol : str, optional
        The rig profile's protocol (used in ``"auto"`` mode before the recording's metadata).

    Returns
    -------
    Extraction
        Points in trial order (isometric points passive-subtracted where unactivated data exist) and
        the skipped trials: work loops, and trials without a steady state (with the reason, which
        names the trial).

    Raises
    ------
    UsageError
        Unknown protocol.
    ValidationError
        Missing columns, no trials, a window outside the data, an explicit window or (under
        ``settings.strict``) a trial without a steady state, a warning under ``settings.strict``, or
        no trial that gave a point.
    """
    settings = settings or ExtractSettings()
    meta = table.attrs.get("actuator_design") or {}
    source = source or meta.get("source") or "table"
    check_request(table.columns, protocol, source)
    if isinstance(window, str) or (window is not None and len(window) == 2
                                   and all(isinstance(w, (int, float)) for w in window)):
        window = [window]
    require_time(table, source)
    columns = table_columns(table)
    trials = trials_of(columns, meta, windows=window, source=source)
    auto_trials = _auto_trials(columns, meta, source) if window else []
    parts = _extract_columns(columns, meta, trials, auto_trials, protocol, protocol_fallback(meta, profile_protocol),
                             settings, source)
    return reduce_trials(trials, *parts, settings, source)


def check_request(columns, protocol: str, source) -> None:
    """The first step of :func:`extract_table`: refuse an unknown protocol or a table (of ``columns``)
    without length or force.

    Raises
    ------
    UsageError
        Unknown protocol.
    ValidationError
        No ``length`` or no ``force`` column.
    """
    if protocol not in PROTOCOL_CHOICES:
        raise UsageError(f"unknown protocol '{protocol}'; choose one of {', '.join(PROTOCOL_CHOICES)}")
    for column in ("length", "force"):
        if column not in columns:
            raise ValidationError(f"the table has no {column} column; map it with --map {column}=<channel>",
                                  source=source)


def protocol_fallback(meta: dict, profile_protocol: str | None):
    """``(protocol, evidence)`` that applies in ``"auto"`` mode before the signals: the rig profile's
    protocol, else the recording's header (``meta["header"]``), else None."""
    if profile_protocol:
        return profile_protocol, f"rig profile: protocol = '{profile_protocol}'"
    return metadata_protocol(meta.get("header"))


def reduce_trials(trials, iso, others, skipped, settings: ExtractSettings, source) -> Extraction:
    """The cross-trial step of :func:`extract_table`: the points of :func:`extract_trials` (every trial's,
    in trial order) with isometric roles assigned, passive force subtracted and sorted in the order of
    ``trials``.

    Raises
    ------
    ValidationError
        Every trial was skipped (only work loops).
    """
    if not iso and not others and skipped:
        raise ValidationError(skipped[0].reason, source=source)
    iso = passive.subtract_passive(isometric.assign_roles(iso, settings.passive_fraction),
                                   settings.subtract_passive)
    index = {t.trial: k for k, t in enumerate(trials)}
    return Extraction(tuple(sorted(iso + others, key=lambda p: index[p.trial])), tuple(skipped))


def extract_trials(table, trials, auto_trials, protocol, fallback, settings, source):
    """Isometric points, other points and skipped trials of ``trials`` (evidence decided per trial;
    :func:`_extract_columns` on the table's columns).

    ``table`` holds the trials' rows (their ``start``/``stop`` index it); its metadata's
    ``sample_rate_hz``, when set, is the rate (else :func:`sample_rate` of its time column).
    """
    meta = table.attrs.get("actuator_design") or {}
    return _extract_columns(table_columns(table), meta, trials, auto_trials, protocol, fallback, settings, source)


def _extract_columns(columns, meta, trials, auto_trials, protocol, fallback, settings, source):
    """Isometric points, other points and skipped trials of ``trials``, from the table's columns
    (:func:`.trials.table_columns`) and metadata ``meta``."""
    rate = sample_rate(meta, columns["time"], source)
    unit = meta.get("activation_unit") if "activation" in columns else None
    arrays = {c: columns[c] for c in FLOAT_COLUMNS if c in columns}
    iso, others, skipped = [], [], []
    for trial in trials:
        context = _context(trial, auto_trials) if trial.explicit else None
        if context is not None and context.hint:
            trial = replace(trial, hint=context.hint, evidence=f"window inside trial {context.trial}; {context.evidence}")
        data = TrialData({c: a[trial.start:trial.stop] for c, a in arrays.items()}, rate)
        kind, evidence, data = _decide(trial, data, protocol, fallback)
        if kind == WORK_LOOP:
            skipped.append(SkippedTrial(source, trial.trial, WORK_LOOP, evidence,
                                        f"trial {trial.trial} is a work-loop trial ({evidence}); a work loop gives "
                                        "no steady-state point: analyse it with `actuator-design workloop`"))
            continue
        try:
            point = _one_point(kind, evidence, data, trial, settings, source, unit, context, columns["force"])
        except ValidationError as exc:
            if trial.explicit or settings.strict:     # a window asked for, or strict: the recording fails
                raise
            skipped.append(SkippedTrial(source, trial.trial, kind, evidence, exc.message))
            continue
        if point.warnings and settings.strict:
            raise ValidationError(f"trial {trial.trial} refused under strict: {point.warnings[0]}", source=source)
        (iso if point.protocol == "isometric" else others).append(point)
    return iso, others, skipped


def _auto_trials(columns, meta, source):
    """The trials detection finds without windows (empty when it finds none)."""
    try:
        return trials_of(columns, meta, source=source)
    except ValidationError:
        return []


def points_from_table(table, **options) -> tuple[BenchPoint, ...]:
    """The points of :func:`extract_table` (same parameters)."""
    return extract_table(table, **options).points


def extract_rigs(paths, *, protocol: str = "auto", window=None, format=None, mapping=None, profile=None,
                 settings: ExtractSettings | None = None) -> Extraction:
    """Read rig files and extract their steady-state points (each file on its own).

    Parameters
    ----------
    paths : path-like or sequence of path-like
        Rig files in any format :func:`actuator_design.work.rigs.read_bench` reads.
    protocol, window, settings
        See :func:`extract_table`.
    format, mapping, profile
        See :func:`actuator_design.work.rigs.read_bench`; the profile's ``protocol`` is used in
        ``"auto"`` mode.

    Returns
    -------
    Extraction
        The points of every file, in file then trial order, and the skipped trials.
    """
    import os

    from actuator_design.work.rigs import read_bench
    from actuator_design.work.rigs.mapping import coerce_profile

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    profile_protocol = coerce_profile(profile).protocol if profile is not None else None
    points, skipped = [], []
    for path in paths:
        table = read_bench(path, format=format, mapping=mapping, profile=profile)
        found = extract_table(table, protocol=protocol, window=window, settings=settings, source=os.fspath(path),
                              profile_protocol=profile_protocol)
        points.extend(found.points)
        skipped.extend(found.skipped)
    return Extraction(tuple(points), tuple(skipped))


def points_from_rigs(paths, **options) -> tuple[BenchPoint, ...]:
    """The points of :func:`extract_rigs` (same parameters)."""
    return extract_rigs(paths, **options).points


#: Activation units written in kPa at the file edge (SI inside).
_ACTIVATION_EDGE = {"Pa": ("kPa", 1e-3)}


def _activation_column(points) -> tuple[str, float] | None:
    """(column name with unit, factor from SI) of the points' activation, None when any lacks one."""
    units = {p.activation_unit for p in points}
    if not points or any(p.activation is None for p in points) or len(units) != 1:
        return None
    unit = units.pop()
    edge, factor = _ACTIVATION_EDGE.get(unit, (unit, 1.0))
    return (f"activation [{edge}]" if edge else "activation"), factor


def points_frame(points):
    """The *active* points as a table ``fit`` reads back (``extract -o points.csv``; units in the names).

    Columns: ``source, trial, protocol, window_start [s], window_end [s], length [mm], force [N],
    velocity [mm/s]``, ``activation [kPa]`` (or its drive's unit; left out when a point has none),
    ``total_force [N], passive_force [N]`` and ``evidence``. Passive holds are left out, as in the
    fits (their force is the ``passive_force`` of the active points); every point with its
    diagnostics is in :func:`diagnostics_frame`.
    """
    import pandas as pd

    active = [p for p in points if p.role == "active"]
    activation = _activation_column(active)
    rows = []
    for p in active:
        row = {"source": p.source, "trial": p.trial, "protocol": p.protocol, "window_start [s]": p.window_s[0],
               "window_end [s]": p.window_s[1], "length [mm]": p.length_m * 1e3, "force [N]": p.force_n,
               "velocity [mm/s]": p.velocity_m_s * 1e3}
        if activation is not None:
            row[activation[0]] = p.activation * activation[1]
        row.update({"total_force [N]": p.total_force_n, "passive_force [N]": p.passive_force_n,
                    "evidence": p.evidence})
        rows.append(row)
    return pd.DataFrame(rows)


def _flat(key: str, value) -> dict:
    """One diagnostic as columns: a pair ``[a, b]`` as ``key_from``/``key_to``, other lists joined."""
    if isinstance(value, (list, tuple)):
        if len(value) == 2:
            return {f"{key}_from": value[0], f"{key}_to": value[1]}
        return {key: "; ".join(map(str, value))}
    return {key: value}


def diagnostics_frame(points):
    """Every point (passive holds included) with its role, detection, evidence, warnings and one column per
    diagnostic (keys carry their unit: ``force_noise_n``, ``release_s``); the sidecar of ``extract -o``."""
    import pandas as pd

    rows = []
    for p in points:
        d = p.to_dict()
        row = {"source": d["source"], "trial": d["trial"], "protocol": d["protocol"], "role": d["role"],
               "detection": d["detection"], "evidence": d["evidence"], "warnings": " | ".join(d["warnings"]),
               "activation": d["activation"], "activation_unit": d["activation_unit"]}
        for key, value in d["diagnostics"].items():
            row.update(_flat(key, value))
        rows.append(row)
    return pd.DataFrame(rows)
