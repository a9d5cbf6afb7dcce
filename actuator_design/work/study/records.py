"""The per-recording stages of a study (load and extract) and the record each leaves.

A record is plain JSON-able data, so it is what the resume cache stores and what a Dask worker sends
back: the entry, the file's SHA-256, the status (``ok`` or ``failed``, with the one-line error), the
extracted points field by field in SI (floats kept exactly: JSON round-trips a float's ``repr``),
the trials that gave no point, and the seconds the stages took. A failing recording is recorded, never
raised: the study goes on.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import time
from pathlib import Path

from actuator_design.domain.points import BenchPoint
from actuator_design.domain.study_entry import StudyEntry
from actuator_design.errors import ActuatorDesignError
from actuator_design.work.options import PipelineOptions

#: Bumped when the record layout or the extraction changes, so old cache entries are not reused.
RECORD_VERSION = 1


def options_key(options: PipelineOptions) -> str:
    """SHA-256 of what the per-recording stages depend on: the rig and extract options and the versions."""
    from actuator_design import __version__

    text = json.dumps([RECORD_VERSION, __version__, repr(options.rig), repr(options.extract)])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def record_key(sha256: str, options_digest: str) -> str:
    """The cache key of one recording: its content's SHA-256 and the options' digest."""
    return hashlib.sha256(f"{sha256}:{options_digest}".encode("ascii")).hexdigest()


def point_record(point: BenchPoint) -> dict:
    """Every field of ``point`` as plain values (SI floats unchanged)."""
    return {f.name: getattr(point, f.name) for f in dataclasses.fields(point)}


def point_from_record(data: dict) -> BenchPoint:
    """The :class:`BenchPoint` of :func:`point_record` (lists back to tuples)."""
    data = dict(data, window_s=tuple(data["window_s"]), warnings=tuple(data["warnings"]))
    return BenchPoint(**data)


def new_record(entry: StudyEntry, sha256: str | None = None) -> dict:
    """A record of ``entry`` before its stages ran (status ``ok``, no points yet)."""
    return {"entry": entry.to_dict(), "sha256": sha256, "status": "ok", "error": None, "points": [],
            "skipped": []}


@contextlib.contextmanager
def recorded_failure(record: dict, path: Path):
    """Run the block; an ActuatorDesignError or OSError it raises makes ``record`` ``failed`` with the
    one-line error (no points) instead of propagating."""
    try:
        yield
    except (ActuatorDesignError, OSError) as exc:
        fail(record, exc.one_line() if isinstance(exc, ActuatorDesignError) else f"{path}: {exc}")


def fail(record: dict, message: str) -> None:
    """Mark ``record`` failed with the one-line ``message`` (its points dropped)."""
    record.update(status="failed", error=message, points=[])


def fill(record: dict, found, path: Path) -> None:
    """Put the points and skipped trials of ``found`` (an Extraction) in ``record``.

    Raises
    ------
    ActuatorDesignError
        No active point was extracted.
    """
    record["points"] = [point_record(p) for p in found.points]
    record["skipped"] = [s.reason for s in found.skipped]
    if not any(p.role == "active" for p in found.points):
        raise ActuatorDesignError("no active steady-state point was extracted; check the trials with "
                                  "`actuator-design extract`", source=path)


def extract_entry(entry: StudyEntry, options: PipelineOptions, sha256: str | None = None) -> dict:
    """Load and extract one recording (whole); failures become a ``failed`` record with the error.

    Parameters
    ----------
    entry : StudyEntry
    options : PipelineOptions
        ``options.rig`` and ``options.extract`` apply.
    sha256 : str, optional
        The file's digest when already known.

    Returns
    -------
    dict
        The record (module doc).
    """
    from actuator_design.digest import file_sha256
    from actuator_design.work.bench_fit import extract_found, open_recording

    start = time.perf_counter()
    path = Path(entry.file)
    record = new_record(entry, sha256)
    with recorded_failure(record, path):
        record["sha256"] = sha256 or file_sha256(path)
        fill(record, extract_found(open_recording(path, options, record["sha256"]).table(), path, options), path)
    record["seconds"] = time.perf_counter() - start
    return record


def extract_batch(entries, options: PipelineOptions) -> list[dict]:
    """:func:`extract_entry` over a batch of recordings (one coarse task of a distributed study)."""
    return [extract_entry(entry, options) for entry in entries]


def record_json(record: dict) -> str:
    """A record as JSON text (numpy scalars as floats)."""
    return json.dumps(record, default=float, allow_nan=True)


__all__ = ["RECORD_VERSION", "extract_batch", "extract_entry", "fail", "fill", "new_record", "options_key",
           "point_from_record", "point_record", "record_json", "record_key", "recorded_failure"]
