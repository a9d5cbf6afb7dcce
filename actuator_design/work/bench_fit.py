"""The load, extract and fit stages for bench data: rig files in, one :class:`FitReport` out.

Every face that fits bench data (``fit``, ``report``, ``demo``, the Python API) calls
:func:`fit_bench`, so they fit the same rows with the same options:

1. **load** — each file is opened once (:func:`actuator_design.work.rigs.open_bench`);
2. **extract** — a recording (a table with a ``time`` column) is read whole and its trials'
   steady-state points are extracted (:mod:`actuator_design.work.extract`); a table of points is
   streamed chunk by chunk, never held in memory;
3. **fit** — all rows (the tables' chunks and the extracted points) feed one
   :func:`~actuator_design.work.fitting.table.fit_table`, per activation level; a table without a
   ``velocity`` column counts as isometric throughout.

The report owns what it was fitted to: the extracted points and the measured force-velocity samples
(:func:`~actuator_design.work.extract.force_velocity_samples.force_velocity_samples`), so ``check`` on
a saved fit scores exactly what ``report`` scores. A bounded, evenly thinned copy of the rows
(:data:`DISPLAY_ROWS`) is kept for figures.
"""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from actuator_design.domain.assessment import TrialTrace
from actuator_design.domain.fit_result import FitReport
from actuator_design.errors import InputFileError
from actuator_design.work.options import PipelineOptions
from actuator_design.work.rigs.tidy import ATTRS_KEY

#: Samples per trial kept for the report's trace figures.
TRACE_SAMPLES = 200
#: At most this many rows of the fitted tables are kept for figures (evenly thinned).
DISPLAY_ROWS = 100_000
_DISPLAY_COLUMNS = ("length", "force", "velocity", "activation")


@dataclass(frozen=True)
class BenchData:
    """Bench inputs read, extracted and fitted.

    Attributes
    ----------
    fit : FitReport
        The fit, owning its extracted points and measured force-velocity samples.
    table : dict of str to numpy.ndarray
        The fitted rows, thinned to at most :data:`DISPLAY_ROWS` (for figures); a table without a
        ``velocity`` column has velocity 0 (isometric), as the fit reads it.
    traces : tuple of TrialTrace
        A thinned trace of every trial a point was extracted from.
    metadata : tuple of dict
        The importer's metadata of each file.
    """

    fit: FitReport
    table: dict
    traces: tuple
    metadata: tuple

    @property
    def points(self) -> tuple:
        """The extracted points (empty for tables of points)."""
        return self.fit.points or ()

    @property
    def samples(self):
        """The measured force-velocity :class:`~actuator_design.domain.candidate.SampledCurve`, or None."""
        return self.fit.force_velocity_samples


class _DisplaySample:
    """Every ``stride``-th row of a stream, the stride doubling whenever more than ``cap`` rows are kept."""

    def __init__(self, cap: int = DISPLAY_ROWS):
        self.cap, self.stride, self.seen = cap, 1, 0
        self.kept: dict[str, list] = {c: [] for c in _DISPLAY_COLUMNS}
        self.index: list[np.ndarray] = []

    def add(self, chunk) -> None:
        n = len(chunk)
        rows = np.arange(self.seen, self.seen + n)
        pick = rows % self.stride == 0
        self.index.append(rows[pick])
        for column in _DISPLAY_COLUMNS:
            if column in chunk.columns:
                values = np.asarray(chunk[column], dtype=float)[pick]
            else:
                values = np.full(int(pick.sum()), 0.0 if column == "velocity" else np.nan)
            self.kept[column].append(values)
        self.seen += n
        if sum(len(i) for i in self.index) > self.cap:
            self._thin()

    def _thin(self) -> None:
        self.stride *= 2
        index = np.concatenate(self.index)
        keep = index % self.stride == 0
        self.index = [index[keep]]
        for column in _DISPLAY_COLUMNS:
            self.kept[column] = [np.concatenate(self.kept[column])[keep]]

    def tap(self, chunks):
        """Yield ``chunks`` unchanged, keeping the sample as they pass."""
        for chunk in chunks:
            self.add(chunk)
            yield chunk

    def table(self, columns: set) -> dict:
        """The kept rows of the columns the stream had, as arrays."""
        return {c: np.concatenate(self.kept[c]) if self.kept[c] else np.empty(0)
                for c in _DISPLAY_COLUMNS if c in columns}


def points_table(points):
    """The active extracted points as a tidy table in SI for the fits (passive holds left out).

    A ``velocity`` column is present only when some point is not isometric, so isometric-only data
    are fitted for force-length alone.
    """
    import pandas as pd

    active = [p for p in points if p.role == "active"]
    columns = {"length": [p.length_m for p in active], "force": [p.force_n for p in active]}
    if any(p.protocol != "isometric" for p in active):
        columns["velocity"] = [p.velocity_m_s for p in active]
    if active and all(p.activation is not None for p in active):
        columns["activation"] = [p.activation for p in active]
    table = pd.DataFrame(columns)
    table.attrs = {"actuator_design": {"activation_unit": active[0].activation_unit if active else None}}
    return table


def _trace(table, trial, point, index: int, source: str) -> TrialTrace:
    rows = slice(trial.start, trial.stop)
    step = max(1, -(-(trial.stop - trial.start) // TRACE_SAMPLES))

    def pick(column, scale=1.0):
        return tuple(float(v) * scale for v in table[column].to_numpy()[rows][::step])

    return TrialTrace(source=source, trial=point.trial, protocol=point.protocol,
                      time_s=pick("time"), force_n=pick("force"), length_mm=pick("length", 1e3),
                      window_s=tuple(point.window_s), point=index)


def extract_arguments(path: Path, options: PipelineOptions) -> dict:
    """The keyword arguments of :func:`~actuator_design.work.extract.extract_table` for one recording
    at ``path`` under ``options`` (protocol, windows, settings, source, the rig profile's protocol)."""
    from actuator_design.work.rigs.mapping import coerce_profile

    extract, profile = options.extract, options.rig.profile
    return {"protocol": extract.protocol, "window": list(extract.window or ()) or None,
            "settings": extract.settings(), "source": str(path),
            "profile_protocol": coerce_profile(profile).protocol if profile is not None else None}


def extract_found(table, path: Path, options: PipelineOptions):
    """The extract stage for one recording, points only: the
    :class:`~actuator_design.domain.points.Extraction` of ``table`` (see :func:`extract_recording`)."""
    from actuator_design.work.extract import extract_table

    return extract_table(table, **extract_arguments(path, options))


def extract_recording(table, path: Path, options: PipelineOptions, first_index: int = 0):
    """The extract stage for one recording: its points, the trials that gave none, and their traces.

    Parameters
    ----------
    table : pandas.DataFrame
        A tidy recording (with a ``time`` column) as :func:`~actuator_design.work.rigs.read_bench` gives.
    path : Path
        The file, named in points and messages.
    options : PipelineOptions
        ``options.extract`` chooses the protocol and windows; the rig profile's ``protocol`` applies in
        ``"auto"`` mode.
    first_index : int
        Index of the first point among all points of the run (traces refer to points by index).

    Returns
    -------
    tuple
        ``(extraction, traces)``: an :class:`~actuator_design.domain.points.Extraction` and the
        :class:`~actuator_design.domain.assessment.TrialTrace` of each point's trial.
    """
    from actuator_design.work.extract.trials import find_trials

    found = extract_found(table, path, options)
    windows = list(options.extract.window or ()) or None
    trials = {t.trial: t for t in find_trials(table, windows=windows, source=str(path))}
    traces = [_trace(table, trials[p.trial], p, first_index + i, options.display(path))
              for i, p in enumerate(found.points) if p.trial in trials]
    return found, traces


def open_recording(path: Path, options: PipelineOptions, sha256: str | None = None):
    """The load stage for one file: the bench stream :func:`~actuator_design.work.rigs.open_bench` gives,
    read with ``options.rig`` (``sha256``: the file's digest when the caller has it, so the load does
    not hash the file again)."""
    from actuator_design.work.rigs import open_bench

    rig = options.rig
    return open_bench(path, format=rig.reader, mapping=list(rig.mapping) if rig.mapping else None,
                      profile=rig.profile, sha256=sha256)


def bench_item(item, index: int = 0, units: str | None = None):
    """``(name, item)``: a path as a :class:`~pathlib.Path`, or a DataFrame as a tidy table in SI
    (:func:`~actuator_design.work.rigs.frames.tidy_frame`) named ``DataFrame N``."""
    if isinstance(item, (str, os.PathLike)):
        return Path(item), Path(item)
    from actuator_design.work.rigs.frames import tidy_frame

    name = f"DataFrame {index + 1}"
    table = tidy_frame(item, units=units, source=name)
    return Path(table.attrs[ATTRS_KEY].get("source") or name), table


def extract_points(paths, options: PipelineOptions | None = None) -> tuple:
    """The load and extract stages alone: every file's steady-state points, in file then trial order.

    Parameters
    ----------
    paths : sequence of path-like
        Rig recordings (tables with a ``time`` column).
    options : PipelineOptions, optional
        ``options.rig`` and ``options.extract`` apply.

    Returns
    -------
    Extraction
        The points and the trials that gave none (work loops); releases passive-subtracted against
        the holds of every file, as :func:`fit_bench` fits them.
    """
    from actuator_design.domain.points import Extraction

    from actuator_design.work.extract.passive import subtract_passive_releases

    options = options or PipelineOptions()
    points, skipped = [], []
    for index, item in enumerate(paths):
        name, item = bench_item(item, index)
        table = open_recording(item, options).table() if isinstance(item, Path) else item
        found, _ = extract_recording(table, name, options, len(points))
        points.extend(found.points)
        skipped.extend(found.skipped)
    points = subtract_passive_releases(points, options.extract.subtract_passive)
    return Extraction(tuple(points), tuple(skipped))


def fit_bench(paths, options: PipelineOptions | None = None) -> BenchData:
    """Load, extract and fit bench files (the stages in the module docstring).

    Parameters
    ----------
    paths : sequence of path-like or pandas.DataFrame
        Rig recordings and tidy tables of points, in any format the importer reads, or DataFrames
        with unit-labelled columns (:func:`~actuator_design.work.rigs.frames.tidy_frame`).
    options : PipelineOptions, optional

    Returns
    -------
    BenchData

    Raises
    ------
    InputFileError, ValidationError, UnitError
        A file cannot be read or holds bad data.
    FitError
        The maximal-level fit fails.
    """
    options = options or PipelineOptions()
    items = [bench_item(p, i) for i, p in enumerate(paths)]
    points, skipped, traces, streams, metadata = [], [], [], [], []
    columns: set = set()
    for name, item in items:
        stream = open_recording(item, options) if isinstance(item, Path) else None
        metadata.append(stream.metadata if stream else item.attrs[ATTRS_KEY])
        have = list(stream.columns if stream else item.columns)
        columns.update(have)
        if "time" in have:
            found, found_traces = extract_recording(stream.table() if stream else item, name, options, len(points))
            points.extend(found.points)
            skipped.extend(found.skipped)
            traces.extend(found_traces)
        else:
            streams.append(stream.chunks if stream else [item])
    sources = list(streams)
    if points:
        from actuator_design.work.extract.passive import subtract_passive_releases

        points = subtract_passive_releases(points, options.extract.subtract_passive)
        sources.append([points_table(points)])
        columns.update(sources[-1][0].columns)
    source = ", ".join(options.display_names.get(str(name), str(name)) for name, _ in items)
    if not sources:
        raise InputFileError("no steady-state points were extracted; check the recording's trials with "
                             "`actuator-design extract`", source=source)
    display = _DisplaySample()
    report = _fit(display.tap(itertools.chain.from_iterable(sources)), options, source)
    report = _with_samples(report, points, options, source)
    if skipped:
        report = replace(report, notes=tuple(report.notes) + tuple(f"skipped: {s.reason}" for s in skipped))
    return BenchData(report, display.table(columns), tuple(traces), tuple(metadata))


def fit_point_sets(point_sets, options: PipelineOptions, source: str) -> FitReport:
    """The fit stage on points already extracted, one set per recording, pooled into one fit.

    Each set becomes one chunk of :func:`~actuator_design.work.fitting.table.fit_table`, so the
    force-length fit is solved from the recordings' sufficient statistics merged exactly, as
    :func:`fit_bench` pools its files; the report owns the points and their measured force-velocity
    samples.

    Parameters
    ----------
    point_sets : sequence of sequence of BenchPoint
        The points of each recording, in the order they are pooled.
    options : PipelineOptions
        ``options.fit`` applies.
    source : str
        Named in messages and stored in the report.

    Returns
    -------
    FitReport

    Raises
    ------
    InputFileError
        No set holds an active point.
    ValidationError, FitError
        As :func:`fit_bench`.
    """
    from actuator_design.work.extract.passive import subtract_passive_releases

    sizes = [len(points) for points in point_sets]
    pooled = subtract_passive_releases([p for points in point_sets for p in points], options.extract.subtract_passive)
    bounds = list(itertools.accumulate([0, *sizes]))
    point_sets = [pooled[a:b] for a, b in zip(bounds, bounds[1:])]  # releases against every set's 0 kPa holds
    active = [[p for p in points if p.role == "active"] for points in point_sets]
    active = [points for points in active if points]
    if not active:
        raise InputFileError("no steady-state points were extracted; check the recordings' trials with "
                             "`actuator-design extract`", source=source)
    velocity = any(p.protocol != "isometric" for points in active for p in points)
    activation = all(p.activation is not None for points in active for p in points)
    chunks = [_points_chunk(points, velocity, activation) for points in active]
    return _with_samples(_fit(chunks, options, source), list(pooled), options, source)


def _points_chunk(active, velocity: bool, activation: bool):
    """The active points of one recording as a fit chunk in SI (numpy columns, no DataFrame): the
    rows :func:`points_table` gives, with ``velocity`` (0 for a recording of holds only) and
    ``activation`` columns when asked."""
    from actuator_design.work.rigs.tidy import TidyChunk

    data = {"length": np.array([p.length_m for p in active], dtype=float),
            "force": np.array([p.force_n for p in active], dtype=float)}
    if velocity:
        moving = any(p.protocol != "isometric" for p in active)
        data["velocity"] = (np.array([p.velocity_m_s for p in active], dtype=float) if moving
                            else np.zeros(len(active)))
    if activation:
        data["activation"] = np.array([p.activation for p in active], dtype=float)
    return TidyChunk(data, {ATTRS_KEY: {"activation_unit": active[0].activation_unit}})


def _fit(chunks, options: PipelineOptions, source: str) -> FitReport:
    """Fit the chunks with ``options.fit``. Hill's law may not describe an actuator at all (a damper's
    ``v|v|`` force is concave where Hill's hyperbola is convex): with ``law="both"`` a failed Hill fit
    becomes a note and the force-length part is kept, rather than failing the run or inventing a curve."""
    from actuator_design.work.fitting.table import fit_table

    from actuator_design.work.rigs.mapping import nominal_levels

    fit, profile = options.fit, options.rig.profile
    return fit_table(chunks, law=fit.law, lo=fit.lo_m, f0=fit.f0_n, v_lo=fit.v_lo_m_s, bounds=fit.bounds,
                     isometric_velocity=fit.isometric_velocity_m_s, source=source,
                     levels=nominal_levels(profile) if profile is not None else None,
                     force_velocity_failure="note" if fit.law == "both" else "raise", length_range=fit.length_range)


def _with_samples(report: FitReport, points, options: PipelineOptions, source: str) -> FitReport:
    """The report owning its points, the measured force-velocity samples built from them and the fit,
    and the normalization rule they share (:mod:`actuator_design.work.fitting.normalization`)."""
    from actuator_design.work.extract.force_velocity_samples import force_velocity_samples

    built = force_velocity_samples(points, report, v_lo=options.fit.v_lo_m_s, source=source) if points else None
    normalization = _normalization(report, built, points, options)
    if not points:
        return replace(report, normalization=normalization)
    notes = tuple(report.notes) + (tuple(built.notes) if built is not None else ())
    if built is not None:
        annotated = {(p.source, p.trial): p for p in built.points}
        points = [annotated.get((p.source, p.trial), p) for p in points]
    return replace(report, points=tuple(points), notes=notes, normalization=normalization,
                   force_velocity_samples=built.curve if built is not None else None)


def _normalization(report: FitReport, built, points, options: PipelineOptions) -> dict:
    """The normalization statement of a fit: the rule, F0's force and value, VLo and its source, the
    passive subtraction (tables of points are fitted with the forces they hold)."""
    from actuator_design.work.extract.force_velocity_samples import force_quantity
    from actuator_design.work.extract.passive import passive_statement
    from actuator_design.work.fitting.normalization import RULE

    if built is not None:
        v_lo, source = built.v_lo_m_s, built.v_lo_method
    else:
        fv, target = report.force_velocity, options.fit.v_lo_m_s
        v_lo = target if target is not None else (None if fv is None else fv.refined.v0_m_s)
        source = "given target" if target is not None else "fitted Hill V0"
    fl = report.force_length
    return {"rule": RULE, "force": force_quantity(points) if points else "as in the table",
            "f0_n": None if fl is None else fl.f0_n, "v_lo_mm_s": None if v_lo is None else v_lo * 1e3,
            "v_lo_source": source,
            "passive_subtraction": (passive_statement(points, options.extract.subtract_passive) if points
                                    else "as in the table: a table of points is fitted with the forces it holds")}


__all__ = ["BenchData", "DISPLAY_ROWS", "extract_arguments", "extract_found", "extract_points", "extract_recording", "fit_bench",
           "fit_point_sets", "open_recording", "points_table"]
