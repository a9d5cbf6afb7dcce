"""A batch study in one process: every recording loaded and extracted once, each group pooled and scored.

Stages, on the pipeline's own (:mod:`actuator_design.work.bench_fit`, :mod:`actuator_design.work.pipeline`):

1. **per recording** (:mod:`.records`): load and extract, in this process or on Dask
   (:mod:`.distributed`), a large recording range by range (:mod:`.split`); a failure is recorded with
   its error and the study goes on; finished records are reused from the resume cache (:mod:`.cache`);
2. **per group** (an actuator at a condition): the points of its recordings, in study order, pooled
   into one fit (at the group's Lo when the manifest gives one, else the study's) from merged
   sufficient statistics (:func:`~actuator_design.work.bench_fit.fit_point_sets`), the fit's candidate scored against the
   envelope (:func:`~actuator_design.work.pipeline.score`);
3. the groups ranked by score.
"""

from __future__ import annotations

import dataclasses

from actuator_design.domain.study import GroupResult, StudyResult
from actuator_design.errors import ActuatorDesignError
from actuator_design.work.options import PipelineOptions
from actuator_design.work.study.cache import RecordCache
from actuator_design.work.study.manifest import check_distinct, check_distinct_content
from actuator_design.work.study.records import options_key, point_from_record
from actuator_design.work.study.split import SPLIT_ROWS, study_record


def _digest(entry):
    from actuator_design.digest import file_sha256

    try:
        return file_sha256(entry.file)
    except (ActuatorDesignError, OSError):
        return None                                   # extract_entry words the error


def _records(entries, options, cache: RecordCache, progress, workers, scheduler, split_rows):
    """Every entry's record, in study order: cached ones reused, the rest computed (``progress`` is
    called with ``(done, total, failed, cached)`` after each)."""
    digests = [_digest(e) for e in entries]
    check_distinct_content(entries, digests)
    records = [cache.load(d, e) for d, e in zip(digests, entries)]
    for record in records:
        if record is not None:
            record["cached"] = True
    pending = [i for i, r in enumerate(records) if r is None]
    state = {"done": len(entries) - len(pending), "failed": sum(r["status"] != "ok" for r in records if r)}
    cached = state["done"]

    def finish(index, record):
        record["cached"] = False
        cache.store(record)
        records[index] = record
        state["done"] += 1
        state["failed"] += record["status"] != "ok"
        if progress is not None:
            progress(state["done"], len(entries), state["failed"], cached)

    if progress is not None:
        progress(state["done"], len(entries), state["failed"], cached)
    if workers is None and scheduler is None:
        for i in pending:
            finish(i, study_record(entries[i], options, split_rows, digests[i]))
    else:
        from actuator_design.work.study.distributed import map_batches

        where = {entries[i].file: i for i in pending}
        for record in map_batches([entries[i] for i in pending], options, workers=workers, scheduler=scheduler,
                                  split_rows=split_rows):
            finish(where[record["entry"]["file"]], record)
    return records


def _group_options(entries, options: PipelineOptions) -> PipelineOptions:
    """``options`` with the group's own Lo when its manifest lines give one (``lo_mm``)."""
    lo = next((e.lo_m for e in entries if e.lo_m is not None), None)
    return options if lo is None else dataclasses.replace(options, fit=dataclasses.replace(options.fit, lo_m=lo))


def _group(actuator, condition, records, options, envelope) -> GroupResult:
    from actuator_design.domain.candidate import Candidate
    from actuator_design.work.bench_fit import fit_point_sets
    from actuator_design.work.pipeline import score

    name = f"{actuator} @ {condition}" if condition else actuator
    good = [r for r in records if r["status"] == "ok"]
    if not good:
        return GroupResult(actuator, condition, 0, error="no recording of the group gave points")
    point_sets = [[point_from_record(p) for p in r["points"]] for r in good]
    try:
        fit = fit_point_sets(point_sets, options, source=name)
        candidate = Candidate.from_fit(fit, name=name, sources=tuple(r["entry"]["file"] for r in good))
        return GroupResult(actuator, condition, len(good), fit, score(candidate, options, envelope))
    except ActuatorDesignError as exc:
        return GroupResult(actuator, condition, len(good), error=exc.one_line())


def run_study(entries, options: PipelineOptions | None = None, *, cache_dir=None, progress=None,
              workers: int | None = None, scheduler: str | None = None,
              split_rows: int | None = None) -> StudyResult:
    """Run a study over ``entries`` (stages in the module doc).

    Parameters
    ----------
    entries : sequence of StudyEntry
        The recordings (:func:`~actuator_design.work.study.manifest.find_entries`).
    options : PipelineOptions, optional
        Rig, extract, fit, envelope and compare options, as every face takes them.
    cache_dir : path-like, optional
        Directory of the resume cache (None: no cache).
    progress : callable, optional
        ``progress(done, total, failed, cached)`` after each recording.
    workers : int, optional
        Run the per-recording stages on a Dask ``LocalCluster`` of this many processes.
    scheduler : str, optional
        Run them on the Dask cluster at this address.
    split_rows : int, optional
        A recording of more rows is split into ranges of about this many rows, extracted one by one
        (or as tasks on Dask) and reduced into the record of the whole file (:mod:`.split`; default
        :data:`~.split.SPLIT_ROWS`); 0 keeps every file whole.

    Returns
    -------
    StudyResult

    Raises
    ------
    ValidationError
        Two entries name the same file, or two files have the same content (before any extraction).
    """
    options = options or PipelineOptions()
    split_rows = SPLIT_ROWS if split_rows is None else split_rows
    entries = list(entries)
    check_distinct(entries)
    records = _records(entries, options, RecordCache(cache_dir, options_key(options)), progress, workers, scheduler,
                       split_rows)
    members: dict = {}
    for entry, record in zip(entries, records):
        members.setdefault(entry.group, []).append((entry, record))
    envelope = options.envelope.resolve()
    groups = [_group(actuator, condition, [r for _, r in pairs], _group_options([e for e, _ in pairs], options),
                     envelope) for (actuator, condition), pairs in members.items()]
    return StudyResult(tuple(records), tuple(sorted(groups, key=GroupResult.sort_key)), envelope.name)


__all__ = ["run_study"]
