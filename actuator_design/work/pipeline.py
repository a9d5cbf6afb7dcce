"""One pipeline from input files to an :class:`~actuator_design.domain.assessment.Assessment`.

Shared by the ``report`` and ``demo`` commands (and usable by any other face): inputs in, fits,
candidate, score, peak power, key findings and provenance out. Nothing is written.

How inputs are read
-------------------
Each path is classified by its content and suffix:

- ``.toml`` — candidate parameters (:func:`actuator_design.work.candidate_files.load_candidate`);
- ``.json`` — a fit result written by ``actuator-design fit`` (``"kind": "fit"``), else candidate
  parameters;
- ``.csv``/``.tsv``/``.txt`` whose header holds only normalized curve columns (``l``, ``f``, ``v``,
  ``L/Lo``, ``F/FLo``, ``V/VLo``) or whose comment lines state scales (``# lo_mm = …``) —
  sampled candidate curves;
- anything else — bench data: a tidy table or any rig file the importer reads. All bench files
  are read (:func:`actuator_design.work.rigs.read_bench`); a recording with a ``time`` column has
  its steady-state points extracted per trial (:mod:`actuator_design.work.extract`), a table
  without one is taken as points; all points are fitted together
  (:func:`actuator_design.work.fitting.table.fit_table`).

The parts found are joined into one candidate (a force-length part from one file and a
force-velocity part from another); two sources of the same part are an error.

How bench force-velocity is judged
----------------------------------
Every bench candidate with isotonic releases carries its *measured* force-velocity samples
(:func:`actuator_design.work.extract.force_velocity_samples.force_velocity_samples`: ``f = F/F0``
with F0 the force held before the releases, ``v = V/VLo`` with VLo the unloaded velocity
extrapolated from the fastest releases, or ``v_lo_m_s`` when given), and the comparator judges the
force-velocity band, sanity and eccentric criteria on them; the Hill fit, when it converges, is
checked against eq (3d)-(3e). When Hill's law cannot be fitted (a damper's ``v|v|`` force is
concave where the hyperbola is convex), the parameters are "not assessed" but the measured curve
is still scored, so actuators of any curve shape are compared by the same rule.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from actuator_design.domain.assessment import (
    Assessment,
    Finding,
    InputFile,
    MeasuredPoints,
    PeakPower,
    TrialTrace,
)
from actuator_design.domain.candidate import Candidate, ForceVelocityParameters, SampledCurve
from actuator_design.domain.envelope import Envelope, envelope_from_selection, get_envelope
from actuator_design.domain.fit_result import FitReport
from actuator_design.domain.score import Score
from actuator_design.digest import file_sha256
from actuator_design.errors import FitError, InputFileError, UsageError

SAMPLE_COLUMNS = {"l", "f", "v", "l/lo", "f/flo", "v/vlo"}
_SCALE_COMMENT = re.compile(r"^\s*#\s*(lo_mm|f0_n|v0_mm_s)\s*[=:]", re.M)
#: How many findings the summary shows.
N_FINDINGS = 3


@dataclass(frozen=True)
class PipelineOptions:
    """Options of an assessment run.

    Attributes
    ----------
    envelope : str
        Envelope name (``klute2002`` or ``all-rows``); ignored when ``rows`` is given.
    rows : tuple of str or None
        Literature row ids to derive the envelope from.
    literature : tuple of path-like
        Extra literature CSV files.
    bounds : str or None
        Bounds for the fits (``None``: unconstrained, so the data speak; ``"klute2002"``: eq 3).
    lo_m, f0_n, v_lo_m_s : float or None
        Lo [m], FLo [N] and VLo [m/s] for the fits of bench data (see
        :func:`actuator_design.work.fitting.table.fit_table`); None: fitted.
    name : str or None
        Candidate name; default from the first file.
    title : str or None
        Report title; default from the candidate name.
    display_names : Mapping[str, str]
        Path -> the name to show for it (e.g. ``data/bench/x.csv`` for a bundled file).
    law : str
        Laws to fit to bench data: ``"both"``, ``"force-length"`` or ``"force-velocity"``.
    rig_format, rig_mapping, rig_profile
        Reader overrides passed to :func:`actuator_design.work.rigs.read_bench` for every bench file.
    """

    envelope: str = "klute2002"
    rows: tuple[str, ...] | None = None
    literature: tuple = ()
    bounds: str | None = None
    lo_m: float | None = None
    f0_n: float | None = None
    v_lo_m_s: float | None = None
    law: str = "both"
    rig_format: str | None = None
    rig_mapping: object = None
    rig_profile: object = None
    name: str | None = None
    title: str | None = None
    display_names: Mapping[str, str] = field(default_factory=dict)


def _sha256(path: Path) -> tuple[str, int]:
    """SHA-256 hex digest and size [bytes] of an input file."""
    try:
        return file_sha256(path), os.stat(path).st_size
    except FileNotFoundError:
        raise InputFileError("file not found; check the path", source=path) from None
    except IsADirectoryError:
        raise InputFileError("is a directory; give a file", source=path) from None
    except OSError as exc:
        raise InputFileError(f"cannot read the file ({exc.strerror})", source=path) from None


def _head_text(path: Path, limit: int = 8192) -> str:
    with open(path, "rb") as handle:
        return handle.read(limit).decode("utf-8", errors="replace")


def classify(path: Path) -> str:
    """The role of an input file: ``"candidate"``, ``"fit"`` or ``"bench"`` (rules in the module doc)."""
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return "candidate"
    if suffix == ".json":
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            return "candidate"
        return "fit" if isinstance(doc, dict) and doc.get("kind") == "fit" else "candidate"
    if suffix in (".csv", ".tsv", ".txt"):
        head = _head_text(path)
        if _SCALE_COMMENT.search(head):
            return "candidate"
        for line in head.splitlines():
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            cells = [c.strip().strip('"').lower().replace(" ", "") for c in re.split(r"[,;\t]", line)]
            return "candidate" if cells and set(cells) <= SAMPLE_COLUMNS else "bench"
    return "bench"


def resolve_envelope(options: PipelineOptions) -> Envelope:
    """The envelope named by the options (``rows`` win over ``envelope``)."""
    from actuator_design.domain.literature import literature_with

    db = literature_with(options.literature)
    if options.rows:
        return envelope_from_selection(db, ids=options.rows)
    return get_envelope(options.envelope, db)


def _bench_provenance(path: Path, display: str, sha: str, size: int, meta: Mapping) -> InputFile:
    """Provenance of one bench file from the importer's metadata (see ``tidy.build_metadata``)."""
    keep = {}
    for key in ("reader_version", "sample_rate_hz", "sample_rate_source", "time_source", "activation_unit"):
        if meta.get(key) is not None:
            keep[key] = meta[key]
    for key, value in (meta.get("header") or {}).items():
        if isinstance(value, (str, int, float)) and not isinstance(value, bool):
            keep[f"header: {key}"] = value
    if meta.get("protocol"):
        keep["protocol steps"] = len(meta["protocol"])
    for note in meta.get("notes") or ():
        keep.setdefault("note", note)
    units = {col: unit for col, unit in (meta.get("units") or {}).items() if unit is not None}
    return InputFile(path=str(path), name=display, role="bench", sha256=sha, size=size,
                     reader=meta.get("reader"), metadata=keep, units=units)


def _level_rows(table, report: FitReport) -> np.ndarray:
    """Rows of the maximal activation level (all rows without an activation column)."""
    from actuator_design.work.fitting.table import group_levels

    if "activation" not in table.columns or report.maximal_activation is None:
        return np.ones(len(table), dtype=bool)
    values = table["activation"].to_numpy(dtype=float)
    top = group_levels(np.unique(values))[-1]
    return (values >= top[0]) & (values <= top[-1])


def measured_points(table, report: FitReport, samples=None) -> tuple[MeasuredPoints, ...]:
    """The maximal-level points behind each fit, normalized by the fit's Lo, FLo, VLo.

    Force-length: isometric rows (``|velocity| <= 0.1 mm/s`` or no velocity column), ``L/Lo`` and
    ``F/FLo``. Force-velocity: the measured samples when given (a
    :class:`~actuator_design.domain.candidate.SampledCurve`, normalized as scored), else rows with
    a velocity, ``V/VLo`` and ``F/F0``, leaving out isometric rows farther than 2 % from Lo as the
    fit does (:mod:`actuator_design.work.fitting.table`).
    """
    from actuator_design.work.fitting.table import DEFAULT_ISOMETRIC_VELOCITY, FV_LENGTH_WINDOW

    rows = _level_rows(table, report)
    has_v = "velocity" in table.columns
    velocity = table["velocity"].to_numpy(dtype=float) if has_v else np.zeros(len(table))
    iso = np.abs(velocity) <= DEFAULT_ISOMETRIC_VELOCITY
    force = table["force"].to_numpy(dtype=float)
    level = ""
    if report.maximal_activation is not None:
        value, unit = report.maximal_activation, report.activation_unit or ""
        level = f", {value / 1e3:.4g} kPa" if unit == "Pa" else f", {value:.4g} {unit}".rstrip()
    out = []
    fl = report.force_length
    if fl is not None and "length" in table.columns:
        sel = rows & iso
        length = table["length"].to_numpy(dtype=float)
        out.append(MeasuredPoints("force_length", length[sel] / fl.lo_m, force[sel] / fl.f0_n,
                                  label=f"bench points{level}"))
    fv = report.force_velocity
    if samples is not None:
        out.append(MeasuredPoints("force_velocity", samples.x, samples.f,
                                  label=f"measured releases{level} (scored)"))
    elif fv is not None and has_v:
        sel = rows.copy()
        if fl is not None and "length" in table.columns:
            length = table["length"].to_numpy(dtype=float)
            far = iso & (np.abs(length / fl.lo_m - 1.0) > FV_LENGTH_WINDOW)
            sel &= ~far
        v_ref = fv.v_lo_m_s if fv.v_lo_m_s is not None else fv.refined.v0_m_s
        out.append(MeasuredPoints("force_velocity", velocity[sel] / v_ref, force[sel] / fv.refined.f0_n,
                                  label=f"bench points{level}"))
    return tuple(p for p in out if p.x)


def peak_power(candidate: Candidate, fit: FitReport | None = None, velocity_max: float = 1.0) -> PeakPower | None:
    """Peak of the concentric power ``p = f(v)·v`` [FLo·VLo] and the velocity it occurs at.

    For the Hill law (Klute et al. 2002, eq 2, normalized) ``dp/dv = 0`` gives
    ``v* = b'(sqrt((1 + a')/a') − 1)``, ``p* = f(v*) v*``; for samples the maximum over the samples
    with ``0 <= v <= velocity_max`` (the measured samples of a bench candidate when it has them).
    Dimensional values use the samples' scales, else F0 and VLo of the fit (VLo = V0 when no VLo was
    given), else the candidate's scales ``f0_n``, ``v0_mm_s``.

    Returns
    -------
    PeakPower or None
        None without a force-velocity part or without concentric samples.
    """
    from actuator_design.models import hill_force_normalized

    part = candidate.force_velocity_curve
    if part is None:
        return None
    if isinstance(part, ForceVelocityParameters):
        a, b = part.a_rel, part.b_rel
        if not (a > 0 and b > 0):
            return None
        v_star = b * (math.sqrt((1.0 + a) / a) - 1.0)
        p_star = float(hill_force_normalized(v_star, a, b)) * v_star
        method = "closed form, eq (2)"
    else:
        keep = (part.x >= 0) & (part.x <= velocity_max)
        if keep.sum() < 1:
            return None
        power = part.x[keep] * part.f[keep]
        i = int(np.argmax(power))
        v_star, p_star, method = float(part.x[keep][i]), float(power[i]), "maximum over the samples"
    f0 = v_ref = None
    if isinstance(part, SampledCurve) and "v0_mm_s" in part.scales:
        f0, v_ref = part.scales.get("f0_n"), part.scales["v0_mm_s"]
    elif fit is not None and fit.force_velocity is not None:
        fv = fit.force_velocity
        f0 = fv.refined.f0_n
        v_ref = (fv.v_lo_m_s if fv.v_lo_m_s is not None else fv.refined.v0_m_s) * 1e3
    else:
        f0, v_ref = candidate.scales.get("f0_n"), candidate.scales.get("v0_mm_s")
    velocity = None if v_ref is None else v_star * v_ref
    power_w = None if (f0 is None or v_ref is None) else p_star * f0 * v_ref / 1e3
    return PeakPower(v_star, p_star, velocity, power_w, method)


def key_findings(score: Score, n: int = N_FINDINGS) -> tuple[Finding, ...]:
    """The ``n`` most important findings, worst first.

    Failures come first, ordered by their quality (the most severe, lowest quality, first); then
    criteria that could not be assessed; the remaining places go to the passed criteria closest to
    their bounds (smallest margin), so the reader sees where the headroom is thinnest.
    """
    failures = sorted(score.failures, key=lambda c: c.quality)
    chosen = [Finding("fail", c.name, c.message) for c in failures[:n]]
    if len(failures) > n:
        chosen[-1] = Finding("fail", chosen[-1].criterion,
                             chosen[-1].text + f" ({len(failures) - n + 1} more failures in Table 2)")
    for c in score.not_assessed:
        if len(chosen) >= n:
            break
        chosen.append(Finding("not assessed", c.name, c.message))
    passed = [c for c in score.criteria if c.passed and c.margin is not None]
    for c in sorted(passed, key=lambda c: c.margin)[:max(0, n - len(chosen))]:
        chosen.append(Finding("pass", c.name, c.message))
    return tuple(chosen)


def _display(path: Path, options: PipelineOptions) -> str:
    return options.display_names.get(str(path), path.name)


def assess(inputs: Sequence, options: PipelineOptions | None = None) -> Assessment:
    """Run the whole chain on ``inputs`` and return the assessment.

    Parameters
    ----------
    inputs : sequence of path-like
        Rig files, tidy tables, fit JSON files and candidate files (see the module docstring).
    options : PipelineOptions, optional

    Returns
    -------
    Assessment

    Raises
    ------
    UsageError
        No inputs.
    InputFileError, ValidationError, UnitError
        An input cannot be read or holds bad data (exit code 3).
    FitError
        A fit fails (exit code 4).
    """
    from actuator_design import __version__
    from actuator_design.domain.fit_result import load_fit_json
    from actuator_design.work.candidate_files import candidate_from_mapping, load_candidate
    from actuator_design.work.compare.score import score_candidate

    options = options or PipelineOptions()
    paths = [Path(p) for p in inputs]
    if not paths:
        raise UsageError("no input files; give rig files, a tidy table, a fit JSON or candidate files")
    envelope = resolve_envelope(options)
    records: dict[Path, InputFile] = {}
    candidates: list[Candidate] = []
    bench: list[Path] = []
    fit: FitReport | None = None
    notes: list[str] = []
    for path in paths:
        sha, size = _sha256(path)
        role = classify(path)
        name = _display(path, options)
        if role == "bench":
            bench.append(path)
            records[path] = InputFile(str(path), name, "bench", sha, size)
            continue
        if role == "fit":
            if fit is not None:
                raise UsageError("more than one fit result given; pass one fit JSON per report", source=path)
            fit = load_fit_json(path)
            doc = json.loads(path.read_text(encoding="utf-8"))
            candidates.append(candidate_from_mapping(doc, source=path, name=path.stem, base=path.parent))
            records[path] = InputFile(str(path), name, "fit", sha, size, reader="fit_json",
                                      metadata={"fitted data": doc.get("source") or "—"})
        else:
            candidate = load_candidate(path)
            candidates.append(candidate)
            records[path] = InputFile(str(path), name, "candidate", sha, size,
                                      reader="candidate_" + path.suffix.lower().lstrip("."),
                                      metadata={f"scale {k}": v for k, v in candidate.scales.items()})
    points: tuple[MeasuredPoints, ...] = ()
    extraction: tuple = ()
    traces: tuple = ()
    if bench:
        if fit is not None:
            raise UsageError("give either bench data or a fit JSON, not both: the report would have two "
                             "sources for the same fits", source=str(bench[0]))
        data = fit_bench(bench, options)
        fit, extraction, traces = data.fit, data.points, data.traces
        for path, meta in zip(bench, data.metadata):
            rec = records[path]
            records[path] = _bench_provenance(path, rec.name, rec.sha256, rec.size, meta)
        candidates.insert(0, _candidate_from_fit(fit, bench, data.samples))
        points = measured_points(data.table, fit, data.samples)
        notes.extend(fit.notes)
        notes.extend(data.notes)
    candidate = candidates[0]
    for other in candidates[1:]:
        candidate = candidate.combined(other, name=candidate.name)
    if options.name:
        from dataclasses import replace

        candidate = replace(candidate, name=options.name)
    score = score_candidate(candidate, envelope)
    notes.extend(score.notes)
    title = options.title or f"Design report: {candidate.name}"
    return Assessment(title=title, candidate=candidate, envelope=envelope, score=score, fit=fit,
                      points=points, peak_power=peak_power(candidate, fit, envelope.velocity_abs_max),
                      findings=key_findings(score), inputs=tuple(records[p] for p in paths),
                      extraction=extraction, traces=traces, notes=tuple(notes), tool_version=__version__)


TRACE_SAMPLES = 200


@dataclass(frozen=True)
class BenchData:
    """Bench inputs read, extracted and fitted; ``samples``: the measured force-velocity
    :class:`~actuator_design.domain.candidate.SampledCurve` (None without usable releases)."""

    table: object
    fit: FitReport
    points: tuple
    traces: tuple
    metadata: tuple
    notes: tuple = ()
    samples: object = None


def _trace(table, trial, point, index: int, source: str) -> TrialTrace:
    rows = slice(trial.start, trial.stop)
    step = max(1, -(-(trial.stop - trial.start) // TRACE_SAMPLES))
    pick = lambda column, scale=1.0: tuple(float(v) * scale for v in table[column].to_numpy()[rows][::step])
    return TrialTrace(source=source, trial=point.trial, protocol=point.protocol,
                      time_s=pick("time"), force_n=pick("force"), length_mm=pick("length", 1e3),
                      window_s=tuple(point.window_s), point=index)


def points_table(points):
    """The active extracted points as a tidy table in SI for :func:`fit_table` (passive holds left out).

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


def fit_bench(paths: list[Path], options: PipelineOptions) -> BenchData:
    """Read each bench file; extract points from raw time series; fit all points together.

    A file whose table has a ``time`` column is a raw recording: its trials are found and their
    steady-state points extracted (:func:`actuator_design.work.extract.points_from_table`). A file
    without one is already a table of points and is fitted as it is.
    """
    import pandas as pd

    from actuator_design.work.extract import points_from_table
    from actuator_design.work.extract.force_velocity_samples import force_velocity_samples
    from actuator_design.work.extract.trials import find_trials
    from actuator_design.work.fitting.table import fit_table
    from actuator_design.work.rigs import ATTRS_KEY, read_bench
    from actuator_design.work.rigs.mapping import nominal_levels

    points, traces, frames, metadata = [], [], [], []
    for path in paths:
        table = read_bench(path, format=options.rig_format, mapping=options.rig_mapping,
                           profile=options.rig_profile)
        meta = table.attrs.get(ATTRS_KEY, {})
        metadata.append(meta)
        if "time" not in table.columns:
            frames.append(table[[c for c in ("length", "force", "velocity", "activation") if c in table.columns]])
            continue
        found = points_from_table(table, source=str(path))
        trials = {t.trial: t for t in find_trials(table, source=str(path))}
        traces.extend(_trace(table, trials[p.trial], p, len(points) + i, _display(path, options))
                      for i, p in enumerate(found) if p.trial in trials)
        points.extend(found)
    if points:
        frames.append(points_table(points))
    combined = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    unit = next((m.get("activation_unit") for m in metadata if m.get("activation_unit")), None)
    combined.attrs = {ATTRS_KEY: {"activation_unit": unit}}
    source = ", ".join(options.display_names.get(str(p), str(p)) for p in paths)
    fit_notes: list[str] = []
    levels = nominal_levels(options.rig_profile) if options.rig_profile is not None else None
    try:
        report = fit_table(combined, law=options.law, lo=options.lo_m, f0=options.f0_n,
                           v_lo=options.v_lo_m_s, bounds=options.bounds, source=source, levels=levels)
    except FitError as exc:
        if "velocity" not in combined.columns or options.law != "both":
            raise
        # Hill's law may not describe an actuator at all (a damper's v|v| force is concave where
        # Hill's hyperbola is convex). Report the force-length part and say why force-velocity is
        # not assessed, rather than failing the whole report or inventing a curve.
        report = fit_table(combined, law="force-length", lo=options.lo_m, f0=options.f0_n,
                           v_lo=options.v_lo_m_s, bounds=options.bounds, source=source, levels=levels)
        fit_notes.append("force-velocity parameters not assessed: Hill's law (eq 2) could not be fitted to "
                         f"the extracted force-velocity points ({exc.message})")
    built = force_velocity_samples(points, v_lo=options.v_lo_m_s, source=source)
    if built is not None:
        fit_notes.extend(built.notes)
    samples = built.curve if built is not None else None
    return BenchData(combined, report, tuple(points), tuple(traces), tuple(metadata), tuple(fit_notes), samples)


def _candidate_from_fit(report: FitReport, paths: list[Path], samples=None) -> Candidate:
    """The fitted candidate, with the measured force-velocity samples when there are any."""
    from dataclasses import replace

    from actuator_design.work.candidate_files import candidate_from_mapping

    name = paths[0].stem if len(paths) == 1 else f"{paths[0].stem} (+{len(paths) - 1} files)"
    candidate = candidate_from_mapping(report.to_dict(), source=", ".join(str(p) for p in paths), name=name)
    return replace(candidate, force_velocity_samples=samples) if samples is not None else candidate


__all__ = ["BenchData", "PipelineOptions", "assess", "classify", "fit_bench", "key_findings",
           "measured_points", "peak_power", "resolve_envelope", "N_FINDINGS"]
