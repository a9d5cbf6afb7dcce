"""The resume cache of a study: one JSON record per recording, keyed by its SHA-256 and the options.

A record is written atomically (:func:`actuator_design.outputs.write_text_atomic`) as soon as its
recording is done, so a study interrupted at any point resumes with every finished recording reused
and none redone; a changed file (new digest) or changed rig or extract options (new key) is redone.
"""

from __future__ import annotations

import json
from pathlib import Path

from actuator_design.work.study.records import record_json, record_key


class RecordCache:
    """Records on disk under ``directory`` (None: no cache).

    Parameters
    ----------
    directory : path-like or None
    options_digest : str
        :func:`~actuator_design.work.study.records.options_key` of the run's options.
    """

    def __init__(self, directory, options_digest: str):
        self.directory = None if directory is None else Path(directory)
        self.digest = options_digest

    def _path(self, sha256: str) -> Path:
        return self.directory / f"{record_key(sha256, self.digest)}.json"

    def load(self, sha256: str | None, entry=None):
        """The cached record of a recording with this digest, or None (also for an unreadable entry).

        With ``entry`` (the :class:`~actuator_design.domain.study_entry.StudyEntry` now asking), the
        record carries that entry's file and labels, and its points name that file: the cache is keyed
        by content, so a relabelled, moved or copied recording reuses its extraction. A failed record
        whose file has moved is not reused (its error names the old path; failures are cheap to redo).
        """
        if self.directory is None or sha256 is None:
            return None
        try:
            record = json.loads(self._path(sha256).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(record, dict) or record.get("sha256") != sha256:
            return None
        return record if entry is None else _relabelled(record, entry)

    def store(self, record: dict) -> None:
        """Write a finished record (failed ones too: an unchanged bad file is not read again)."""
        if self.directory is None or record.get("sha256") is None:
            return
        from actuator_design.outputs import ensure_output_dir, write_text_atomic

        ensure_output_dir(self.directory)
        write_text_atomic(self._path(record["sha256"]), record_json(record))


def _relabelled(record: dict, entry) -> dict | None:
    """``record`` for ``entry``: its entry and point sources replaced (see :meth:`RecordCache.load`)."""
    moved = record.get("entry", {}).get("file") != entry.file
    if moved and record.get("status") != "ok":
        return None
    for point in record.get("points", []):
        point["source"] = entry.file
    return dict(record, entry=entry.to_dict())


__all__ = ["RecordCache"]
