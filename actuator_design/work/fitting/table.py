"""Fitting a tidy bench table (see :mod:`actuator_design.work.rigs.tidy`): which rows feed which law.

Rules
-----
* **Force-length** uses the *isometric* rows: all rows when the table has no ``velocity`` column,
  otherwise rows with ``|velocity| <= isometric_velocity`` (default 0.1 mm/s).
* **Force-velocity** uses the rows with a ``velocity`` column value: shortening (``V >= 0``,
  isometric rows included, they anchor F0) for Hill's law and lengthening (``V < 0``) for the
  eccentric asymptote. When Lo is known (``lo`` given, or fitted by the force-length fit of the
  same level) and the table has a ``length`` column, isometric rows farther than 2 % from Lo are
  left out of the force-velocity fit: they belong to the force-length curve, not to F0.
* **Normalization of force-velocity rows** (:mod:`.normalization`): each row's force is divided by
  FL at its own length from the force-length fit of the same level and fitted as ``F FLo / FL(L)``
  (eq 2 uses FL, the isometric force at the instantaneous length); rows where that fit does not
  rest on data are left out, and without a force-length fit at the level the rows are fitted as
  measured. Both are stated in the notes.
* ``law="both"`` fits every law the table has rows for and says which was skipped; asking for one
  law whose rows are missing is an error.
* **Activation levels.** With an ``activation`` column each level is fitted separately. Levels are
  the nominal set points of the drive, which a measured drive wobbles around (:func:`group_levels`):
  sorted values join the level opened by the lowest of them while they lie within
  ``max(2 % of that level, the sensor noise, 1 % of the whole range)`` of it (the last term only
  matters near zero, e.g. unpressurized holds). When the set points are known (a rig profile's
  ``levels``), each value joins the nearest one. The highest
  level counts as maximal: its fits are the report's ``force_length``/``force_velocity`` (the ones
  ``check`` scores). ``lo`` applies to every level (it is geometry); ``f0``, ``v_lo`` and the bounds
  apply to the maximal level only (the envelope describes maximal activation), lower levels fit F0
  and take VLo = V0. Each part of each level is fitted on its own: a failed part at a lower level
  becomes a note and never discards the other part; at the maximal level it raises (a failed Hill
  fit may instead become a note, ``force_velocity_failure="note"``).
* **Fit range** (:mod:`.fit_range`): a note warns when most force-length samples of a level lie
  outside the operating range of eq (3) (0.7-1.2 L/Lo) at its fitted Lo; ``length_range`` fits only
  the rows within a range, iterating Lo when it is not given.
* The ``trial`` and ``time`` columns are not used by the fits. Duplicated rows count as separate
  samples.

The table may be one DataFrame or an iterable of chunks (:func:`actuator_design.work.rigs.iter_bench_chunks`,
or the numpy :class:`~actuator_design.work.rigs.tidy.TidyChunk` of :func:`~actuator_design.work.rigs.iter_bench_arrays`):
force-length rows are reduced to sufficient statistics chunk by chunk, while force-velocity rows
(velocity, force, length: 24 bytes per row) are collected: which isometric rows anchor F0 depends on
Lo, known only after the force-length fit, and the eccentric asymptote is fitted on its samples.
(The concentric Hill fit itself does not need them: above 65536 samples it is refined on velocity
bins, and :func:`~.force_velocity_fit.solve_force_velocity` fits merged chunk statistics.)
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from actuator_design.domain.fit_result import FitReport, LevelFit
from actuator_design.errors import ActuatorDesignError, ValidationError
from actuator_design.formatting import activation_text
from actuator_design.work.fitting.force_length_fit import solve_force_length
from actuator_design.work.options import DEFAULT_ISOMETRIC_VELOCITY, LAWS
from actuator_design.work.fitting.force_velocity_fit import fit_force_velocity
from actuator_design.work.fitting.fit_range import LengthHistogram, fit_in_range, outside_note
from actuator_design.work.fitting.normalization import fl_at_length
from actuator_design.work.fitting.sufficient_stats import reduce_force_length

LEVEL_TOLERANCE = 0.02                 # fraction of the level: one set point
RANGE_FLOOR = 0.01                     # fraction of the activation range: the tolerance near zero
FV_LENGTH_WINDOW = 0.02                # isometric rows within 2 % of Lo anchor F0


def group_levels(values, *, nominal=None, noise: float = 0.0) -> list[np.ndarray]:
    """Cluster activation values into levels by nominal set point (rules in the module doc).

    Parameters
    ----------
    values : array_like
        Activation values (any unit; duplicates are merged).
    nominal : sequence of float, optional
        Known set points, in the unit of ``values``: each value joins the nearest.
    noise : float
        Sensor noise of the activation, in the unit of ``values``.

    Returns
    -------
    list of numpy.ndarray
        The members of each level, ascending; no empty levels.
    """
    values = np.unique(np.asarray(values, dtype=float))
    if values.size <= 1:
        return [values]
    if nominal is not None and len(nominal):
        centres = np.sort(np.asarray(nominal, dtype=float))
        nearest = np.argmin(np.abs(values[:, None] - centres[None, :]), axis=1)
        return [values[nearest == k] for k in range(centres.size) if np.any(nearest == k)]
    floor = max(float(noise), RANGE_FLOOR * float(values[-1] - values[0]))
    levels, anchor = [[values[0]]], values[0]
    for value in values[1:]:
        if value - anchor <= max(LEVEL_TOLERANCE * abs(anchor), floor):
            levels[-1].append(value)
        else:
            levels.append([value])
            anchor = value
    return [np.array(level) for level in levels]


def level_summary(values, *, nominal=None) -> list[tuple[float, int]]:
    """``(median, count)`` of each activation level of ``values`` (see :func:`group_levels`), ascending."""
    values = np.asarray(values, dtype=float)
    out = []
    for members in group_levels(values, nominal=nominal):
        inside = (values >= members[0]) & (values <= members[-1])
        out.append((float(np.median(values[inside])), int(inside.sum())))
    return out


class _Accumulator:
    """Per exact activation value: force-length statistics and force-velocity samples."""

    def __init__(self, isometric_velocity, source, keep_rows=False):
        self.isometric_velocity = isometric_velocity
        self.source = source
        self.fl_stats = {}
        self.lengths = LengthHistogram()
        self.fl_rows = defaultdict(lambda: ([], [])) if keep_rows else None
        self.fv = defaultdict(lambda: ([], [], []))
        self.reference = None
        self.columns = set()
        self.activation_unit = None
        self.rows = 0

    def add(self, frame) -> None:
        cols = set(frame.columns)
        self.columns |= cols
        meta = frame.attrs.get("actuator_design", {}) if hasattr(frame, "attrs") else {}
        self.activation_unit = self.activation_unit or meta.get("activation_unit")
        if "force" not in cols:
            raise ValidationError("the table has no 'force' column; map a force channel (e.g. --map force=AI1)",
                                  source=self.source)
        self.rows += len(frame)
        force = _column(frame, "force")
        level = _column(frame, "activation") if "activation" in cols else None
        velocity = _column(frame, "velocity") if "velocity" in cols else None
        length = _column(frame, "length") if "length" in cols else None
        # Row masks: None selects every row (no mask built, no copy made).
        iso = None if velocity is None else _all_or_mask(np.abs(velocity) <= self.isometric_velocity)
        for value in np.unique(level) if level is not None else [math.nan]:
            rows = None if level is None else _all_or_mask(level == value)
            fl_rows = iso if rows is None else (rows if iso is None else rows & iso)
            if length is not None and (fl_rows is None or fl_rows.any()):
                stats = reduce_force_length(_select(length, fl_rows), _select(force, fl_rows),
                                            reference=self.reference, source=self.source)
                self.reference = self.reference or stats
                key = float(value)
                self.fl_stats[key] = stats if key not in self.fl_stats else self.fl_stats[key].merge(stats)
                self.lengths.add(key, _select(length, fl_rows))
                if self.fl_rows is not None:
                    self.fl_rows[key][0].append(_select(length, fl_rows))
                    self.fl_rows[key][1].append(_select(force, fl_rows))
            if velocity is not None and (rows is None or rows.any()):
                v_list, f_list, l_list = self.fv[float(value)]
                v_list.append(_select(velocity, rows))
                f_list.append(_select(force, rows))
                l_list.append(_select(length, rows) if length is not None
                              else np.full(len(v_list[-1]), math.nan))


def _column(frame, name: str) -> np.ndarray:
    """A column of a DataFrame or :class:`~actuator_design.work.rigs.tidy.TidyChunk` as float64."""
    return np.asarray(frame[name], dtype=float)


def _all_or_mask(mask: np.ndarray) -> np.ndarray | None:
    """``None`` when ``mask`` selects every row, else ``mask``."""
    return None if mask.all() else mask


def _select(values: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    return values if mask is None else values[mask]


def _merged_stats(acc, members):
    stats = [acc.fl_stats[m] for m in members if m in acc.fl_stats]
    if not stats:
        return None
    total = stats[0]
    for s in stats[1:]:
        total = total.merge(s)
    return total


def _fv_samples(acc, members):
    parts = [acc.fv[m] for m in members if m in acc.fv]
    if not parts:
        return None
    return tuple(np.concatenate([a for part in parts for a in part[i]]) for i in range(3))


def fit_table(table, *, law: str = "both", lo=None, f0=None, v_lo=None, bounds=None,
              isometric_velocity: float = DEFAULT_ISOMETRIC_VELOCITY, source=None, levels=None,
              force_velocity_failure: str = "raise", length_range=None) -> FitReport:
    """Fit eq (1) and/or eq (2) to a tidy bench table, per activation level (rules in the module doc).

    Parameters
    ----------
    table : pandas.DataFrame, TidyChunk or an iterable of them
        Tidy columns in SI (``length`` [m], ``force`` [N], ``velocity`` [m/s], ``activation``).
    law : str
        ``"force-length"``, ``"force-velocity"`` or ``"both"``.
    lo : float, optional
        Lo [m], every level.
    f0 : float, optional
        FLo/F0 [N] at the maximal level.
    v_lo : float, optional
        VLo [m/s] at the maximal level.
    bounds : None, str or mapping
        Bounds at the maximal level (see :func:`actuator_design.work.fitting.bounds.resolve_bounds`).
    isometric_velocity : float
        Rows with ``|velocity|`` up to this [m/s] are isometric.
    source : str, optional
        The data file, named in messages and stored in the report.
    levels : sequence of float, optional
        Nominal activation set points in the activation's SI unit (a rig profile's ``levels``); None:
        clustered from the values.
    force_velocity_failure : {"raise", "note"}
        What a failed Hill fit at the maximal level does: raise, or (with ``law="both"``) become a
        note, the force-length part kept. At lower levels a failed part is always a note, and never
        discards the other part of its level.
    length_range : (float, float), optional
        Fit force-length only on the rows within this range [L/Lo], Lo iterated when not given
        (:func:`~.fit_range.fit_in_range`; the isometric rows are then held in memory). Without it, a
        note warns when most samples lie outside the operating range of eq (3).

    Returns
    -------
    FitReport

    Raises
    ------
    ValidationError, FitError
    """
    if law not in LAWS:
        raise ValidationError(f"unknown law {law!r}; use one of {', '.join(LAWS)}")
    chunks = [table] if hasattr(table, "columns") else table     # one table, or chunks of one
    acc = _Accumulator(isometric_velocity, source, keep_rows=length_range is not None)
    for frame in chunks:
        acc.add(frame)
    if acc.rows == 0:
        raise ValidationError("the table has no rows", source=source)
    want_fl = law in ("force-length", "both")
    want_fv = law in ("force-velocity", "both")
    notes = []
    if want_fl and not acc.fl_stats:
        why = "no 'length' column" if "length" not in acc.columns else "no isometric rows (|velocity| <= " \
              f"{isometric_velocity * 1e3:g} mm/s)"
        if law == "force-length":
            raise ValidationError(f"cannot fit force-length: {why}", source=source)
        notes.append(f"force-length not fitted: {why}")
        want_fl = False
    if want_fv and not acc.fv:
        if law == "force-velocity":
            raise ValidationError("cannot fit force-velocity: the table has no 'velocity' column", source=source)
        notes.append("force-velocity not fitted: the table has no 'velocity' column")
        want_fv = False
    if not (want_fl or want_fv):
        raise ValidationError("nothing to fit: " + "; ".join(notes), source=source)

    has_activation = "activation" in acc.columns
    values = sorted(set(acc.fl_stats) | set(acc.fv))
    groups = group_levels(values, nominal=levels) if has_activation else [np.array([math.nan])]
    levels = []
    for index, members in enumerate(groups):
        maximal = index == len(groups) - 1
        activation = float(np.median(members)) if has_activation else None
        label = f"activation {activation_text(activation, acc.activation_unit)}" if has_activation else ""
        strict = {"force_length": maximal,
                  "force_velocity": maximal and (force_velocity_failure == "raise" or law != "both")}
        fl, fv = _fit_level(acc, members.tolist() if has_activation else [math.nan], want_fl, want_fv,
                            lo=lo, f0=f0 if maximal else None, v_lo=v_lo if maximal else None,
                            bounds=bounds if maximal else None, activation=activation, source=source,
                            notes=notes, label=label, strict=strict, maximal=maximal, length_range=length_range)
        levels.append(LevelFit(activation if activation is not None else math.nan, fl, fv))
    top = levels[-1]
    if has_activation:
        _note_maximal(levels, notes, acc.activation_unit)
    return FitReport(top.force_length, top.force_velocity, tuple(levels) if has_activation else (),
                     float(top.activation) if has_activation else None, acc.activation_unit if has_activation else None,
                     None if source is None else str(source), tuple(notes))


def _fit_level(acc, members, want_fl, want_fv, *, lo, f0, v_lo, bounds, activation, source, notes, label,
               strict, maximal, length_range=None):
    """Fit the laws at one level, each part on its own: a part that fails raises when ``strict[part]``,
    else becomes a note, and never discards the other part."""
    prefix = f"{label}: " if label else ""
    key_members = [float(m) for m in members]
    fl = fv = None
    if want_fl:
        stats = _merged_stats(acc, key_members)
        if stats is None:
            notes.append(f"{prefix}force-length not fitted: no isometric rows")
        else:
            def solve(s, lo_m):
                return solve_force_length(s, lo=lo_m, f0=f0, bounds=bounds, activation=activation, source=source)

            if length_range is None:
                fl = _attempt("force_length", lambda: solve(stats, lo), strict, notes, label, maximal)
                warning = None if fl is None else outside_note(acc.lengths.share_outside(key_members, fl.lo_m), prefix)
                notes.extend([warning] if warning else [])
            else:
                fl = _attempt("force_length", lambda: _fit_range(acc, key_members, length_range, solve, lo, source,
                                                                 notes, prefix), strict, notes, label, maximal)
    if want_fv:
        samples = _fv_samples(acc, key_members)
        if samples is None:
            notes.append(f"{prefix}force-velocity not fitted: no velocity rows")
        else:
            V, F = _fv_rows(acc, samples, lo if lo is not None else (fl.lo_m if fl is not None else None),
                            fl, notes, prefix)
            fv = _attempt("force_velocity", lambda: fit_force_velocity(
                V, F, f0=f0, v_lo=v_lo, bounds=bounds, activation=activation, source=source),
                strict, notes, label, maximal)
    return fl, fv


def _fit_range(acc, members, length_range, solve, lo, source, notes, prefix):
    """The force-length fit on the level's rows within ``length_range`` [L/Lo], its note added."""
    rows = [acc.fl_rows[m] for m in members if m in acc.fl_rows]
    length = np.concatenate([a for part in rows for a in part[0]])
    force = np.concatenate([a for part in rows for a in part[1]])
    fit, note = fit_in_range(length, force, length_range, solve, lo=lo, source=source)
    notes.append(prefix + note)
    return fit


def _fv_rows(acc, samples, lo_known, fl, notes, prefix):
    """Velocity and force rows for Hill's law: isometric rows farther than 2 % from Lo left out, and
    every force normalized by FL at its own length (:mod:`.normalization`), expressed at Lo."""
    V, F, L = samples
    if lo_known is not None and np.isfinite(L).all():
        far_isometric = (np.abs(V) <= acc.isometric_velocity) & (np.abs(L / lo_known - 1) > FV_LENGTH_WINDOW)
        if far_isometric.any():
            notes.append(f"{prefix}{int(far_isometric.sum())} isometric rows farther than 2% from Lo "
                         "were left out of the force-velocity fit")
            V, F, L = V[~far_isometric], F[~far_isometric], L[~far_isometric]
    if fl is None or not np.isfinite(L).all():
        why = "no force-length fit at this level" if fl is None else "the rows have no length"
        notes.append(f"{prefix}force-velocity rows not normalized by FL at their length ({why}): "
                     "F0 is fitted from the rows")
        return V, F
    fl_n = fl_at_length(fl, L)
    outside = ~np.isfinite(fl_n)
    if outside.any():
        notes.append(f"{prefix}{int(outside.sum())} force-velocity rows left out of the fit: their length lies "
                     "where the force-length fit does not rest on data, so FL there is unknown")
    keep = ~outside
    return V[keep], F[keep] * fl.f0_n / fl_n[keep]


def _attempt(part, solve, strict, notes, label, maximal):
    """``solve()``; on failure raise (naming the level) when ``strict[part]``, else note it and give None."""
    try:
        return solve()
    except ActuatorDesignError as exc:
        if strict[part]:
            if label:
                raise type(exc)(f"{label} (maximal): {exc.message}", source=exc.source, where=exc.where) from exc
            raise
        if maximal and part == "force_velocity":
            notes.append("force-velocity parameters not assessed: Hill's law (eq 2) could not be fitted to "
                         f"the force-velocity points{f' at {label}' if label else ''} ({exc.message})")
        else:
            notes.append(f"{label + ': ' if label else ''}{part.replace('_', '-')} not fitted: {exc.message}")
        return None


def _note_maximal(levels, notes, unit):
    top = levels[-1]
    notes.append(f"maximal activation: {activation_text(top.activation, unit)} (the highest level)")
    fl_forces = [(lv.force_length.f0_n, lv.activation) for lv in levels if lv.force_length is not None]
    if fl_forces and top.force_length is not None:
        strongest = max(fl_forces)
        if strongest[1] != top.activation:
            notes.append(f"the largest FLo ({strongest[0]:.4g} N) is at activation "
                         f"{activation_text(strongest[1], unit)}, not at the maximal level")
