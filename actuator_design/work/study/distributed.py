"""Scale-out of a study's per-recording stages on Dask (``pip install 'actuator_design[dask]'``).

Optional and never needed on one machine: ``workers`` starts a
:class:`distributed.LocalCluster` of that many single-threaded worker processes; ``scheduler`` (or the
``DASK_SCHEDULER_ADDRESS`` environment variable) connects to an existing cluster (Kubernetes, SLURM
through dask-jobqueue, Coiled). Tasks are coarse: each is a batch of recordings
(:func:`~actuator_design.work.study.records.extract_batch`), about :data:`TASKS_PER_WORKER` batches per
worker, because a task costs milliseconds of scheduling; a recording too large to hold whole is a plan
task and one task per row range of it (:mod:`~actuator_design.work.study.split`), whose partial results
are reduced in the calling process. Workers return plain records; the pooled fits
run in the calling process on the records in study order, so the table is the in-process one bit for
bit. :func:`dask_client` is the one way the package gets a cluster (the design search's tasks,
:mod:`actuator_design.work.design.distributed`, use it too).
"""

from __future__ import annotations

import contextlib
import math
import os

from actuator_design.errors import UsageError

#: Batches per worker: enough to balance uneven files, few enough to keep per-task overhead small.
TASKS_PER_WORKER = 4
EXTRA_HINT = "install the optional extra: pip install 'actuator_design[dask]'"


def scheduler_address(scheduler: str | None) -> str | None:
    """``scheduler``, else ``DASK_SCHEDULER_ADDRESS`` from the environment, else None."""
    return scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None


def require_dask():
    """The ``distributed`` module; a UsageError naming the extra when it is not installed."""
    try:
        import distributed
    except ImportError:
        raise UsageError(f"workers and scheduler need dask.distributed; {EXTRA_HINT}") from None
    return distributed


def batches(entries, n_workers: int) -> list[list]:
    """``entries`` in contiguous batches, about :data:`TASKS_PER_WORKER` per worker."""
    size = max(1, math.ceil(len(entries) / max(1, n_workers * TASKS_PER_WORKER)))
    return [entries[i:i + size] for i in range(0, len(entries), size)]


def map_batches(entries, options, *, workers: int | None = None, scheduler: str | None = None,
                split_rows: int | None = None):
    """Run a study's per-recording stages over ``entries`` on Dask.

    Recordings that :func:`~actuator_design.work.study.split.splits` keeps whole go in batches
    (:func:`~actuator_design.work.study.records.extract_batch`); each larger one is a plan task, then one
    task per row range, whose parts are reduced here, where the record is finished (:func:`_split_tasks`).

    Parameters
    ----------
    entries : sequence of StudyEntry
    options : PipelineOptions
    workers : int, optional
        Worker processes of a local cluster (ignored when a scheduler address is given).
    scheduler : str, optional
        Address of an existing scheduler.
    split_rows : int, optional
        Rows of a range of a split recording (0 or None: no file is split).

    Yields
    ------
    dict
        Records as they finish (any order).

    Raises
    ------
    UsageError
        dask.distributed is not installed, or ``workers`` is not positive.
    """
    from actuator_design.work.study.records import extract_batch
    from actuator_design.work.study.split import plan_file, splits

    distributed = require_dask()
    entries = list(entries)
    large = [splits(e, options, split_rows) for e in entries]
    with dask_client(workers, scheduler) as client:
        n = worker_count(client, workers)
        options_future = client.scatter(options, broadcast=True)
        whole = [e for e, big in zip(entries, large) if not big]
        tasks, queue = {}, distributed.as_completed()
        for future in client.map(extract_batch, batches(whole, n), options=options_future, pure=False):
            tasks[future.key] = ("batch",)
            queue.add(future)
        for entry in (e for e, big in zip(entries, large) if big):
            future = client.submit(plan_file, entry, options_future, split_rows, pure=False)
            tasks[future.key] = ("plan", entry)
            queue.add(future)
        yield from _split_tasks(client, queue, tasks, options, options_future)


def _split_tasks(client, queue, tasks: dict, options, options_future):
    """Records from the finished futures of ``queue`` (``tasks``: each future's role by key): a batch's
    records; a plan's range tasks submitted (or its failed record); a file's record once its last
    range task is done."""
    from actuator_design.work.study.records import extract_batch
    from actuator_design.work.study.split import extract_ranges, reduce_record

    for future in queue:
        role = tasks.pop(future.key)
        result = future.result()
        if role[0] == "batch":
            yield from result
        elif role[0] == "plan" and result.error:
            yield reduce_record(role[1], options, result, [])
        elif role[0] == "plan" and not result.exact:         # table rows are not file rows: whole
            whole = client.submit(extract_batch, [role[1]], options_future, pure=False)
            tasks[whole.key] = ("batch",)
            queue.add(whole)
        elif role[0] == "plan":
            tasks_of_plan = result.tasks(worker_count(client))
            state = {"plan": result, "parts": [None] * len(tasks_of_plan), "left": len(tasks_of_plan)}
            plan_future = client.scatter(result)
            for k, (start, stop) in enumerate(tasks_of_plan):
                part = client.submit(extract_ranges, role[1], options_future, plan_future, start, stop, pure=False)
                tasks[part.key] = ("ranges", role[1], state, k)
                queue.add(part)
        else:
            _, entry, state, k = role
            state["parts"][k] = result
            state["left"] -= 1
            if not state["left"]:
                yield reduce_record(entry, options, state["plan"], [p for parts in state["parts"] for p in parts])


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, environ: dict | None = None):
    """A :class:`distributed.Client` of the cluster at ``scheduler`` (or ``DASK_SCHEDULER_ADDRESS``),
    else of a new :class:`distributed.LocalCluster` of ``workers`` single-threaded processes, closed
    on exit.

    ``environ`` overrides Dask's ``distributed.nanny.pre-spawn-environ`` for the workers of a local
    cluster (a value of None unsets a variable).

    Raises
    ------
    UsageError
        dask.distributed is not installed, or ``workers`` is not positive.
    """
    distributed = require_dask()
    address = scheduler_address(scheduler)
    if address is None and (workers is None or workers < 1):
        raise UsageError(f"workers must be a positive number, not {workers}")
    cluster = None
    if address is None:
        import dask

        overrides = {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in (environ or {}).items()}
        with dask.config.set(overrides):
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                               dashboard_address=None)
    try:
        with distributed.Client(address or cluster) as client:
            yield client
    finally:
        if cluster is not None:
            cluster.close()


def worker_count(client, workers: int | None = None) -> int:
    """Workers of ``client``'s cluster (``workers``, else 1, when it reports none yet)."""
    return len(client.scheduler_info().get("workers", {})) or (workers or 1)


__all__ = ["EXTRA_HINT", "TASKS_PER_WORKER", "batches", "dask_client", "map_batches", "require_dask",
           "scheduler_address", "worker_count"]
