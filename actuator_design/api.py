"""The Python API: the pipeline's stages for a notebook, with what a notebook user has in hand.

Every function takes paths, pandas DataFrames or arrays, and runs the same stages with the same
options as the CLI (:mod:`actuator_design.work.pipeline`), so the answers agree with the terminal's.
Everything is SI: lengths in m, forces in N, velocities in m/s, activation in its SI unit (Pa for a
pressure). A DataFrame states its units in its column labels (``length [mm]``) or comes from
:func:`read_rig`; a DataFrame whose measured columns carry no unit is refused unless ``units="SI"``.

Results report themselves: a short repr, ``report()`` (the text the CLI prints), ``_repr_html_()``,
``to_dict()`` (the CLI's JSON), ``to_frame()`` and ``plot(ax=None)``.

Example
-------
>>> import actuator_design as ad                                    # doctest: +SKIP
>>> fit = ad.fit(frame, lo=0.3)                                     # doctest: +SKIP
>>> ad.check(fit).verdict                                           # doctest: +SKIP
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, Sequence

from actuator_design.work.options import (
    CompareSettings, EnvelopeOptions, ExtractOptions, FitOptions, PipelineOptions, RigOptions,
)

_COMPARE_KEYS = ("precision", "tolerance", "min_coverage", "peak_margin", "eccentric_range")


def _inputs(data, units, rig: RigOptions):
    """``data`` as a list of paths and tidy SI DataFrames (DataFrames mapped as a rig file with their
    header is, with the run's mapping and profile)."""
    from actuator_design.work.rigs.frames import tidy_frame

    items = list(data) if isinstance(data, (list, tuple)) else [data]
    out = []
    for index, item in enumerate(items):
        if isinstance(item, (str, os.PathLike)):
            out.append(item)
        else:
            out.append(tidy_frame(item, units=units, mapping=list(rig.mapping) if rig.mapping else None,
                                  profile=rig.profile, source=f"DataFrame {index + 1}"))
    return out


def _ids(rows) -> tuple | None:
    """Literature row ids from a sequence or a comma-separated string (as the CLI's ``--rows``)."""
    if not rows:
        return None
    items = rows.split(",") if isinstance(rows, str) else rows
    return tuple(item.strip() for item in items if item.strip()) or None


def _rig(reader, mapping, profile, sheet) -> RigOptions:
    if sheet is not None:
        from actuator_design.work.rigs.mapping import coerce_profile

        profile = coerce_profile(profile).model_copy(update={"sheet": sheet})
    if isinstance(mapping, Mapping):
        mapping = [f"{column}={channel}" for column, channel in mapping.items()]
    elif isinstance(mapping, str):
        mapping = mapping.split()
    return RigOptions(reader=reader, mapping=tuple(mapping) if mapping else None, profile=profile)


def _options(*, reader=None, mapping=None, profile=None, sheet=None, protocol="auto", window=None,
             at_length=None, law="both", lo=None, f0=None, v_lo=None, bounds=None, isometric_velocity=1e-4,
             envelope=None, rows=None, literature=(), name=None, title=None, **compare) -> PipelineOptions:
    unknown = sorted(set(compare) - set(_COMPARE_KEYS))
    if unknown:
        raise TypeError(f"unexpected keyword argument {unknown[0]!r}")
    return PipelineOptions(
        rig=_rig(reader, mapping, profile, sheet),
        extract=ExtractOptions(protocol=protocol, window=tuple(window) if window else None, at_length_m=at_length),
        fit=FitOptions(law=law, lo_m=lo, f0_n=f0, v_lo_m_s=v_lo, bounds=bounds, isometric_velocity_m_s=isometric_velocity),
        envelope=EnvelopeOptions(envelope=envelope, rows=_ids(rows), literature=tuple(literature)),
        compare=CompareSettings(**compare), name=name, title=title)


def read_rig(path, *, reader: str | None = None, mapping=None, profile=None, sheet: str | None = None):
    """Read a rig file into a tidy DataFrame in SI, with its provenance in ``attrs["actuator_design"]``.

    Parameters
    ----------
    path : path-like
        Aurora DMC ``.ddf``, CSV, Instron Bluehill CSV, xlsx, NI TDMS or parquet.
    reader : str, optional
        Reader instead of detection (``aurora_ddf``, ``csv_generic``, ``bluehill_csv``, ``xlsx``, ``tdms``,
        ``parquet``).
    mapping : mapping or sequence of str, optional
        Tidy column -> channel, e.g. ``{"length": "AI0", "force": "AI1[mN]"}``.
    profile : path-like or RigProfile, optional
    sheet : str, optional
        Worksheet of an xlsx workbook.
    """
    from actuator_design.work.rigs import read_bench

    rig = _rig(reader, mapping, profile, sheet)
    return read_bench(path, format=rig.reader, mapping=list(rig.mapping) if rig.mapping else None,
                      profile=rig.profile)


def extract(data, *, units: str | None = None, **options):
    """Steady-state points of recordings (isometric plateaus, twitch and tetanus peaks, releases, ramps).

    Parameters
    ----------
    data : path-like, DataFrame or a sequence of them
        Recordings (a ``time`` column) in any rig format, or DataFrames with unit-labelled columns.
    units : {None, "SI"}
        ``"SI"`` when DataFrame columns without units are SI.
    **options
        ``protocol`` (``"auto"``, ``"isometric"``, ``"isotonic"``, ``"isovelocity"``), ``window``
        (``["T0:T1", ...]`` [s]), ``at_length`` [m], and the rig options of :func:`read_rig`.

    Returns
    -------
    Extraction
        The points (``.points``, ``.to_frame()``) and the trials that gave none (work loops).
    """
    from actuator_design.work.bench_fit import extract_points

    opts = _options(**options)
    return extract_points(_inputs(data, units, opts.rig), opts)


def fit(data, *, units: str | None = None, **options):
    """Fit eq (1) and Hill's eq (2) to bench data: the ``fit`` command's stages.

    Parameters
    ----------
    data : path-like, DataFrame, Extraction or a sequence of them
        Tables of points or recordings (extracted first), or the :class:`Extraction` that
        :func:`extract` returned (its points are fitted as they are); all are fitted together.
    units : {None, "SI"}
        ``"SI"`` when DataFrame columns without units are SI.
    **options
        ``law`` (``"both"``, ``"force-length"``, ``"force-velocity"``), ``lo`` [m], ``f0`` [N], ``v_lo``
        [m/s] (a target VLo), ``bounds`` (None or ``"klute2002"``), ``isometric_velocity`` [m/s], and the
        extraction and rig options of :func:`extract`.

    Returns
    -------
    FitReport
    """
    from actuator_design.domain.points import Extraction
    from actuator_design.errors import ParameterError
    from actuator_design.work.bench_fit import fit_bench, fit_point_sets

    opts = _options(**options)
    items = list(data) if isinstance(data, (list, tuple)) else [data]
    if items and all(isinstance(item, Extraction) for item in items):
        return fit_point_sets([list(item.points) for item in items], opts, source="extraction")
    if any(isinstance(item, Extraction) for item in items):
        raise ParameterError("data: give extractions alone, or files and DataFrames alone: "
                             "fit(extract(files)) or fit(files)")
    return fit_bench(_inputs(data, units, opts.rig), opts).fit


def fit_force_length(length, force, *, lo: float | None = None, f0: float | None = None, bounds=None):
    """Fit eq (1) to isometric samples: ``length`` [m] and ``force`` [N] arrays.

    ``lo`` [m] and ``f0`` [N] default to the vertex and peak of the fitted quadratic; ``bounds`` is
    None or an envelope name (``"klute2002"``: eq 3a-3c). Returns a ``ForceLengthFit``.
    """
    from actuator_design.work.fitting import fit_force_length as fit_law

    return fit_law(length, force, lo=lo, f0=f0, bounds=bounds)


def fit_force_velocity(velocity, force, *, f0: float | None = None, v_lo: float | None = None, bounds=None):
    """Fit Hill's eq (2) to ``velocity`` [m/s, shortening positive] and ``force`` [N] arrays.

    Lengthening samples (``velocity < 0``) fit the eccentric asymptote. ``f0`` [N] defaults to the fitted
    isometric force, ``v_lo`` [m/s] to the fitted V0. Returns a ``ForceVelocityFit``.
    """
    from actuator_design.work.fitting import fit_force_velocity as fit_law

    return fit_law(velocity, force, f0=f0, v_lo=v_lo, bounds=bounds)


def _candidate(candidate):
    from actuator_design.domain.candidate import Candidate
    from actuator_design.domain.fit_result import FitReport
    from actuator_design.work.candidate_files import candidate_from_mapping, load_candidate_spec

    if isinstance(candidate, Candidate):
        return candidate
    if isinstance(candidate, FitReport):
        sources = (candidate.source or "fit").split(", ")
        name = Path(sources[0]).stem + (f" (+{len(sources) - 1} inputs)" if len(sources) > 1 else "")
        return Candidate.from_fit(candidate, name=name, sources=(candidate.source or "fit",))
    if isinstance(candidate, Mapping):
        return candidate_from_mapping(candidate, source="parameters", name=str(candidate.get("name", "candidate")))
    return load_candidate_spec(os.fspath(candidate))


def check(candidate, **options):
    """Score a candidate against an envelope: the ``check`` command's stage.

    Parameters
    ----------
    candidate : FitReport, Candidate, mapping or path-like
        A fit (scored with its measured samples, as ``report`` scores it), a candidate, parameters
        (``{"k1": ..., "k2": ..., "k3": ..., "a_rel": ..., "b_rel": ...}``) or a candidate file.
    **options
        ``envelope`` (``"klute2002"``, ``"all-rows"``) or ``rows`` (literature ids), ``literature``
        (extra CSV files), and the comparator's ``precision``, ``tolerance``, ``min_coverage``,
        ``peak_margin``, ``eccentric_range``.

    Returns
    -------
    Score
    """
    from actuator_design.work.pipeline import score

    return score(_candidate(candidate), _options(**options))


def assess(inputs, *, units: str | None = None, **options):
    """The whole chain, as ``report`` runs it: load, extract, fit, score, findings, provenance.

    Parameters
    ----------
    inputs : path-like, DataFrame or a sequence of them
        Rig files, tables, DataFrames, a fit JSON or candidate files.
    units : {None, "SI"}
    **options
        Every option of :func:`fit` and :func:`check`, and ``name``, ``title``.

    Returns
    -------
    Assessment
    """
    from actuator_design.work.pipeline import assess as run

    opts = _options(**options)
    return run(_inputs(inputs, units, opts.rig), opts)


def write_report(assessment, path, *, formats: Sequence[str] = ("html", "pdf"), force: bool = False):
    """Write an assessment's design report (HTML and/or PDF) atomically; returns the paths written.

    Parameters
    ----------
    assessment : Assessment
        From :func:`assess`.
    path : path-like
        Base name (``reports/my_pam`` writes ``my_pam.html`` and ``my_pam.pdf``).
    formats : sequence of str
    force : bool
        Replace existing files.
    """
    from actuator_design.report.render import (
        check_report_paths, output_paths, parse_formats, render_report, report_meta, write_report as write,
    )

    wanted = parse_formats(list(formats))
    paths = output_paths(path, wanted)
    check_report_paths(paths, inputs=[i.path for i in assessment.inputs if os.path.exists(i.path)], force=force)
    return write(render_report(assessment, report_meta("actuator_design.write_report (Python API)"), wanted), paths)


def envelope(name: str = "klute2002", *, rows: Sequence[str] | None = None, literature: Sequence = ()):
    """An envelope: the published preset ``klute2002``, ``all-rows``, or one derived from literature ``rows``."""
    return EnvelopeOptions(envelope=None if rows else name, rows=_ids(rows), literature=tuple(literature)).resolve()


def literature(*extra):
    """The literature database (Klute et al. 2002, Tables 1 and 2), extended by ``extra`` CSV files."""
    from actuator_design.domain.literature import literature_with

    return literature_with(extra)


def predict_design(design, *, simulate: bool = True, **options):
    """Predict a McKibben design's curves, fit eq (1)/(2) to them and score both.

    ``design`` is a design file (TOML) or a ``Design``; ``v_lo`` (SI, as for :func:`fit`) a common
    target VLo [m/s] (default the design's own unloaded velocity); ``simulate`` also simulates its
    bench campaign on the pneumatic rig and analyses it as measured data; the other ``options`` are
    the scoring options of :func:`check`. Returns a ``DesignPrediction``.
    """
    from actuator_design.domain.design import load_design
    from actuator_design.work.design.predict import predict_design as predict

    opts = _options(**options)
    source = os.fspath(design) if isinstance(design, (str, os.PathLike)) else None
    design = load_design(design) if source is not None else design
    return predict(design, opts.envelope.resolve(), opts.compare, source=source, v_lo_m_s=opts.fit.v_lo_m_s,
                   simulate=simulate)


def search_designs(space, *, budget: int | None = None, seed: int | None = None, workers: int | None = None,
                   scheduler: str | None = None, **options):
    """Search a design space file (TOML) for designs that meet the envelope; returns a ``SearchResult``.

    ``workers``/``scheduler`` evaluate the samples on a Dask ``LocalCluster`` of ``workers``
    processes or on the cluster at ``scheduler`` (extra ``[dask]``), with the in-process result.
    """
    from actuator_design.work.design.search import search_designs as search
    from actuator_design.work.design.space import load_space

    opts = _options(**options)
    return search(load_space(space), opts.envelope.resolve(), opts.compare, budget=budget, seed=seed,
                  workers=workers, scheduler=scheduler)


def study(sources, *, pattern: str | None = None, cache=None, workers: int | None = None,
          scheduler: str | None = None, progress=None, split_rows: int | None = None, **options):
    """A batch study: every recording extracted once, pooled per actuator and condition, scored and ranked.

    Parameters
    ----------
    sources : path-like, str or a sequence of them
        Manifests (``.csv``/``.toml`` with ``file``, ``actuator``, ``condition``, ``trial``), directories
        or globs of rig recordings.
    pattern : str, optional
        Labels from the paths of a directory or glob, e.g. ``"{actuator}/{condition}/{trial}.csv"``.
    cache : path-like, optional
        Resume cache directory: finished recordings (keyed by SHA-256 and options) are not redone.
    workers, scheduler : optional
        Run the per-recording stages on a Dask ``LocalCluster`` of ``workers`` processes, or on the
        cluster at ``scheduler`` (extra ``[dask]``).
    progress : callable, optional
        ``progress(done, total, failed, cached)`` after each recording.
    split_rows : int, optional
        A recording of more rows is split into ranges of about this many rows (whole trials), extracted
        one range at a time (tasks on Dask) and reduced into the whole file's record, bit for bit
        (default :data:`~actuator_design.work.study.split.SPLIT_ROWS`; 0 keeps every file whole).
    **options
        The options of :func:`fit` and :func:`check` (``lo`` [m], ``law``, ``protocol``, ``envelope``, ...).

    Returns
    -------
    StudyResult
        ``to_frame()`` (the tidy table: one row per recording, point, and group and part, SI units in
        the column names) and ``ranking()`` (one row per group, best first) are DataFrames.
    """
    from actuator_design.work.study.manifest import find_entries
    from actuator_design.work.study.run import run_study

    items = list(sources) if isinstance(sources, (list, tuple)) else [sources]
    entries = [entry for item in items for entry in find_entries(item, pattern)]
    return run_study(entries, _options(**options), cache_dir=cache, progress=progress, workers=workers,
                     scheduler=scheduler, split_rows=split_rows)


__all__ = ["assess", "check", "envelope", "extract", "fit", "fit_force_length", "fit_force_velocity",
           "literature", "predict_design", "read_rig", "search_designs", "study", "write_report"]
