"""One pipeline from input files to an :class:`~actuator_design.domain.assessment.Assessment`.

The stages every face runs (CLI commands, the report, the Python API), with the options of
:mod:`actuator_design.work.options`: load, extract and fit (:func:`~actuator_design.work.bench_fit.fit_bench`),
score (:func:`score`, :func:`check`) and assess (:func:`assess`: inputs in; fits, candidate, score,
peak power, key findings and provenance out). Nothing is written; rendering is the faces' job.
A fit becomes a candidate by :meth:`~actuator_design.domain.candidate.Candidate.from_fit`, the same
for a fit made in this run and one read from ``fit -o``'s JSON, so ``report`` and ``fit`` + ``check``
give the same verdict, score and criteria.

How inputs are read
-------------------
Each path is classified by its content and suffix:

- ``.toml`` — candidate parameters (:func:`actuator_design.work.candidate_files.load_candidate`);
- ``.json`` — a fit result written by ``actuator-design fit`` (``"kind": "fit"``), else candidate
  parameters;
- ``.csv``/``.tsv``/``.txt`` whose header holds only normalized curve columns (``l``, ``f``, ``v``,
  ``L/Lo``, ``F/FLo``, ``V/VLo``) or whose comment lines state scales (``# lo_mm = …``) —
  sampled candidate curves;
- anything else — bench data: a tidy table or any rig file the importer reads, loaded, extracted
  and fitted together by :func:`actuator_design.work.bench_fit.fit_bench` (the same stage ``fit``
  runs).

The parts found are joined into one candidate (a force-length part from one file and a
force-velocity part from another); two sources of the same part are an error.

How bench force-velocity is judged
----------------------------------
Every bench candidate with isotonic releases carries its *measured* force-velocity samples
(:func:`actuator_design.work.extract.force_velocity_samples.force_velocity_samples`: ``f = F/FL(L)``
with FL at each release's length from the force-length fit of its level, F0 = FLo the same force,
active or total, as the force-length points; ``v = V/VLo`` with VLo the fitted Hill V0, or
``v_lo_m_s`` when given), and the comparator judges the
force-velocity band, sanity and eccentric criteria on them; the Hill fit, when it converges, is
checked against eq (3d)-(3e). When Hill's law cannot be fitted (a damper's ``v|v|`` force is
concave where the hyperbola is convex), the parameters are "not assessed" but the measured curve
is still scored, so actuators of any curve shape are compared by the same rule.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from actuator_design.domain.assessment import (
    Assessment,
    Finding,
    InputFile,
    MeasuredPoints,
    PeakPower,
)
from actuator_design.domain.candidate import Candidate, ForceVelocityParameters, SampledCurve
from actuator_design.domain.envelope import Envelope
from actuator_design.domain.fit_result import FitReport
from actuator_design.domain.score import Score
from actuator_design.digest import file_sha256
from actuator_design.errors import InputFileError, UsageError
from actuator_design.inputs import load_json, read_input_bytes
from actuator_design.work.options import DEFAULT_ISOMETRIC_VELOCITY, PipelineOptions

SAMPLE_COLUMNS = {"l", "f", "v", "l/lo", "f/flo", "v/vlo"}
_SCALE_COMMENT = re.compile(r"^\s*#\s*(lo_mm|f0_n|v0_mm_s)\s*[=:]", re.M)
#: How many findings the summary shows.
N_FINDINGS = 3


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


def _read_json(path: Path):
    """The parsed JSON document of ``path`` (size- and depth-bounded), or None when it is not UTF-8 JSON;
    the candidate reader then words the error."""
    try:
        return load_json(read_input_bytes(path, "fit").decode("utf-8"), path)
    except (OSError, ValueError):
        return None


def read_input(path: Path) -> tuple[str, object]:
    """The role of an input file and, for JSON, its parsed document (each file is parsed once).

    Returns
    -------
    tuple
        ``(role, document)``: role ``"candidate"``, ``"fit"`` or ``"bench"`` (rules in the module doc);
        the document is the parsed JSON of a ``.json`` file, else None.
    """
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return "candidate", None
    if suffix == ".json":
        doc = _read_json(path)
        return ("fit" if isinstance(doc, dict) and doc.get("kind") == "fit" else "candidate"), doc
    if suffix in (".csv", ".tsv", ".txt"):
        head = _head_text(path)
        if _SCALE_COMMENT.search(head):
            return "candidate", None
        for line in head.splitlines():
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            cells = [c.strip().strip('"').lower().replace(" ", "") for c in re.split(r"[,;\t]", line)]
            return ("candidate" if cells and set(cells) <= SAMPLE_COLUMNS else "bench"), None
    return "bench", None


def classify(path: Path) -> str:
    """The role of an input file: ``"candidate"``, ``"fit"`` or ``"bench"`` (rules in the module doc)."""
    return read_input(Path(path))[0]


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

    if "activation" not in table or report.maximal_activation is None:
        return np.ones(len(table["force"]), dtype=bool)
    values = np.asarray(table["activation"], dtype=float)
    top = group_levels(np.unique(values))[-1]
    return (values >= top[0]) & (values <= top[-1])


def measured_points(table, report: FitReport, isometric_velocity: float = DEFAULT_ISOMETRIC_VELOCITY
                    ) -> tuple[MeasuredPoints, ...]:
    """The maximal-level points behind each fit, normalized by the fit's Lo, FLo, VLo.

    ``table`` holds the fitted rows as arrays (:attr:`~actuator_design.work.bench_fit.BenchData.table`).
    Force-length: isometric rows (``|velocity| <= isometric_velocity`` [m/s] or no velocity column), ``L/Lo`` and
    ``F/FLo``. Force-velocity: the measured samples when given (a
    :class:`~actuator_design.domain.candidate.SampledCurve`, normalized as scored), else rows with
    a velocity, ``V/VLo`` and ``F/F0`` with each force divided by FL at its length relative to FLo
    and rows FL cannot normalize left out (:mod:`actuator_design.work.fitting.normalization`), and
    isometric rows farther than 2 % from Lo left out, as the fit does
    (:mod:`actuator_design.work.fitting.table`). The measured samples are the report's own
    (``report.force_velocity_samples``).
    """
    from actuator_design.work.fitting.table import FV_LENGTH_WINDOW

    samples = report.force_velocity_samples
    rows = _level_rows(table, report)
    has_v = "velocity" in table
    force = np.asarray(table["force"], dtype=float)
    velocity = np.asarray(table["velocity"], dtype=float) if has_v else np.zeros(len(force))
    iso = np.abs(velocity) <= isometric_velocity
    level = ""
    if report.maximal_activation is not None:
        value, unit = report.maximal_activation, report.activation_unit or ""
        level = f", {value / 1e3:.4g} kPa" if unit == "Pa" else f", {value:.4g} {unit}".rstrip()
    out = []
    fl = report.force_length
    if fl is not None and "length" in table:
        sel = rows & iso
        length = np.asarray(table["length"], dtype=float)
        out.append(MeasuredPoints("force_length", length[sel] / fl.lo_m, force[sel] / fl.f0_n,
                                  label=f"bench points{level}"))
    fv = report.force_velocity
    if samples is not None:
        out.append(MeasuredPoints("force_velocity", samples.x, samples.f,
                                  label=f"measured releases{level} (scored)"))
    elif fv is not None and has_v:
        sel = rows.copy()
        scale = np.full(len(force), fv.refined.f0_n)
        if fl is not None and "length" in table:
            from actuator_design.work.fitting.normalization import fl_at_length

            length = np.asarray(table["length"], dtype=float)
            far = iso & (np.abs(length / fl.lo_m - 1.0) > FV_LENGTH_WINDOW)
            scale = fl_at_length(fl, length) * fv.refined.f0_n / fl.f0_n
            sel &= ~far & np.isfinite(scale)
        v_ref = fv.v_lo_m_s if fv.v_lo_m_s is not None else fv.refined.v0_m_s
        out.append(MeasuredPoints("force_velocity", velocity[sel] / v_ref, force[sel] / scale[sel],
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
                             chosen[-1].text + f" (and {len(failures) - n} more failed criteria: see the "
                             "report's criteria table, or `actuator-design check`)")
    for c in score.not_assessed:
        if len(chosen) >= n:
            break
        chosen.append(Finding("not assessed", c.name, c.message))
    passed = [c for c in score.criteria if c.passed and c.margin is not None]
    for c in sorted(passed, key=lambda c: c.margin)[:max(0, n - len(chosen))]:
        chosen.append(Finding("pass", c.name, c.message))
    return tuple(chosen)


def score(candidate: Candidate, options: PipelineOptions | None = None, envelope: Envelope | None = None) -> Score:
    """The score stage: ``candidate`` against the envelope of ``options.envelope``, by ``options.compare``.

    Parameters
    ----------
    candidate : Candidate
    options : PipelineOptions, optional
    envelope : Envelope, optional
        An envelope already resolved from ``options.envelope`` (saves resolving it again).
    """
    from actuator_design.work.compare.score import score_candidate

    options = options or PipelineOptions()
    return score_candidate(candidate, envelope or options.envelope.resolve(), options.compare)


def fit_candidate(report: FitReport, paths: Sequence, name: str | None = None) -> Candidate:
    """The candidate a fit of ``paths`` describes (:meth:`Candidate.from_fit`), named after the files."""
    paths = [Path(p) for p in paths]
    if name is None:
        name = paths[0].stem if len(paths) == 1 else f"{paths[0].stem} (+{len(paths) - 1} inputs)"
    return Candidate.from_fit(report, name=name, sources=(", ".join(str(p) for p in paths),))


def load_fit(path: Path, doc=None) -> FitReport:
    """A fit JSON written by ``fit -o`` (``doc``: its document, when already parsed)."""
    from actuator_design.domain.fit_result import load_fit_json

    return load_fit_json(path) if doc is None else FitReport.from_dict(doc, source=path)


def _load_other(path: Path, role: str, doc, records: dict, display: str):
    """A fit JSON or candidate file as (candidate, fit or None), its provenance recorded."""
    from actuator_design.work.candidate_files import candidate_from_mapping, load_candidate

    sha, size = _sha256(path)
    if role == "fit":
        fit = load_fit(path, doc)
        records[path] = InputFile(str(path), display, "fit", sha, size, reader="fit_json",
                                  metadata={"fitted data": fit.source or "—"})
        # As `check` reads it: the same candidate, whichever face asks.
        return candidate_from_mapping(doc, source=path, name=path.stem, base=path.parent), fit
    if doc is not None:
        candidate = candidate_from_mapping(doc, source=path, name=path.stem, base=path.parent)
    else:
        candidate = load_candidate(path)
    records[path] = InputFile(str(path), display, "candidate", sha, size,
                              reader="candidate_" + path.suffix.lower().lstrip("."),
                              metadata={f"scale {k}": v for k, v in candidate.scales.items()})
    return candidate, None


def assess(inputs: Sequence, options: PipelineOptions | None = None) -> Assessment:
    """Run the whole chain on ``inputs`` (load, extract, fit, score) and return the assessment.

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
        No inputs, several fit results, or bench data together with a fit result.
    InputFileError, ValidationError, UnitError
        An input cannot be read or holds bad data (exit code 3).
    FitError
        A fit fails (exit code 4).
    """
    from actuator_design import __version__
    from actuator_design.work.bench_fit import fit_bench

    options = options or PipelineOptions()
    inputs = list(inputs)
    if not inputs:
        raise UsageError("no input files; give rig files, a tidy table, a fit JSON or candidate files")
    envelope = options.envelope.resolve()
    records: dict = {}
    candidates: list[Candidate] = []
    bench: list = []
    bench_names: list[Path] = []
    fit: FitReport | None = None
    paths = []
    for index, item in enumerate(inputs):
        if not isinstance(item, (str, os.PathLike)):
            key, table = _frame_key(item, index, records)
            paths.append(key)
            bench.append(table)
            bench_names.append(key)
            continue
        path = Path(item)
        paths.append(path)
        _sha256(path)  # a missing file, a directory or an unreadable one is refused before it is parsed
        role, doc = read_input(path)
        if role == "bench":
            bench.append(path)
            bench_names.append(path)
            continue
        if role == "fit" and fit is not None:
            raise UsageError("more than one fit result given; pass one fit JSON per report", source=path)
        candidate, loaded = _load_other(path, role, doc, records, options.display(path))
        fit = loaded or fit
        candidates.append(candidate)
    points: tuple[MeasuredPoints, ...] = ()
    bench_data = None
    if bench:
        if fit is not None:
            raise UsageError("give either bench data or a fit JSON, not both: the report would have two "
                             "sources for the same fits", source=str(bench[0]))
        bench_data = fit_bench(bench, options)
        fit = bench_data.fit
        for path, meta in zip(bench, bench_data.metadata):
            if isinstance(path, (str, os.PathLike)):
                sha, size = _sha256(Path(path))
                records[Path(path)] = _bench_provenance(Path(path), options.display(path), sha, size, meta)
        candidates.insert(0, fit_candidate(fit, bench_names))
        points = measured_points(bench_data.table, fit, options.fit.isometric_velocity_m_s)
    elif fit is not None and fit.points:
        points = measured_points(_points_rows(fit.points), fit, options.fit.isometric_velocity_m_s)
    return _assessment(candidates, envelope, fit, points, bench_data, records, paths, options, __version__)


def _frame_key(frame, index: int, records: dict) -> tuple[Path, object]:
    """A DataFrame input as its tidy table, named ``DataFrame N``, with its provenance recorded (the
    SHA-256 of its contents the frame's rig source computed)."""
    from actuator_design.work.rigs.frames import tidy_frame

    name = f"DataFrame {index + 1}"
    table = tidy_frame(frame, source=name)
    meta = table.attrs.get("actuator_design", {})
    records[Path(name)] = InputFile(name, name, "bench", meta.get("sha256", ""),
                                    int(table.memory_usage(index=False).sum()), reader=meta.get("reader"),
                                    units={k: v for k, v in (meta.get("units") or {}).items() if v is not None})
    return Path(name), table


def _points_rows(points) -> dict:
    """The active points of a fit as arrays (the rows a saved fit of recordings rests on)."""
    active = [p for p in points if p.role == "active"]
    rows = {"length": np.array([p.length_m for p in active]), "force": np.array([p.force_n for p in active]),
            "velocity": np.array([p.velocity_m_s for p in active])}
    if active and all(p.activation is not None for p in active):
        rows["activation"] = np.array([p.activation for p in active])
    return rows


def _assessment(candidates, envelope, fit, points, bench_data, records, paths, options, version) -> Assessment:
    """Join the candidates, score them and assemble the assessment."""
    candidate = candidates[0]
    for other in candidates[1:]:
        candidate = candidate.combined(other, name=candidate.name)
    if options.name:
        from dataclasses import replace

        candidate = replace(candidate, name=options.name)
    result = score(candidate, options, envelope)
    notes = list(fit.notes) if fit is not None and bench_data is not None else []
    notes.extend(result.notes)
    title = options.title or f"Design report: {candidate.name}"
    return Assessment(title=title, candidate=candidate, envelope=envelope, score=result, fit=fit,
                      points=points, peak_power=peak_power(candidate, fit, envelope.velocity_abs_max),
                      findings=key_findings(result), inputs=tuple(records[p] for p in paths),
                      extraction=(fit.points or ()) if fit is not None else (),
                      traces=bench_data.traces if bench_data is not None else (),
                      notes=tuple(notes), tool_version=version)


def check(specs: Sequence, options: PipelineOptions | None = None, scales: Mapping[str, float] | None = None
          ) -> tuple[Envelope, tuple[Score, ...]]:
    """Score candidate files (or ``a+b`` joined specs) against one envelope: the ``check`` stage.

    Parameters
    ----------
    specs : sequence of str or path-like
        Candidate files: parameters (.toml/.json), fit results (.json from ``fit -o``, scored with
        their measured samples, as ``report`` scores them) or samples (.csv); ``fl.csv+fv.csv`` joins.
    options : PipelineOptions, optional
        ``options.envelope`` and ``options.compare`` apply.
    scales : Mapping[str, float], optional
        ``lo_mm``, ``f0_n``, ``v0_mm_s`` for dimensional samples.

    Returns
    -------
    tuple
        ``(envelope, scores)``, scores in the order of ``specs``.
    """
    from actuator_design.work.candidate_files import load_candidate_spec

    options = options or PipelineOptions()
    envelope = options.envelope.resolve()
    loaded = [load_candidate_spec(str(spec), scales) for spec in specs]
    return envelope, tuple(score(c, options, envelope) for c in loaded)


__all__ = ["PipelineOptions", "assess", "check", "classify", "fit_candidate", "key_findings", "load_fit",
           "measured_points", "peak_power", "read_input", "score", "N_FINDINGS"]
