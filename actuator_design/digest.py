"""SHA-256 of input files for provenance, read once per file version in a process (stdlib only)."""

from __future__ import annotations

import hashlib
import os
from functools import lru_cache


@lru_cache(maxsize=64)
def _sha256_of_version(path: str, size: int, mtime_ns: int, inode: int) -> str:
    with open(path, "rb") as handle:
        return hashlib.file_digest(handle, "sha256").hexdigest()


def file_sha256(path) -> str:
    """SHA-256 hex digest of a file, read once per file version (path, size, mtime, inode) per process.

    The report pipeline records every input's digest before reading it, and the rig readers record it
    again in the import metadata; with this cache a file is hashed once. A file changed in between has
    a new size or modification time and is hashed again.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    str
        64 hex digits.

    Raises
    ------
    OSError
        The file cannot be read (callers word the message).
    InputFileError
        Missing, or not a regular file (:func:`actuator_design.inputs.checked_input`).
    """
    from actuator_design.inputs import checked_input

    checked_input(path, "input")  # a FIFO or device would never end; InputFileError for those
    resolved = os.path.realpath(path)
    st = os.stat(resolved)
    return _sha256_of_version(resolved, st.st_size, st.st_mtime_ns, st.st_ino)
