"""Atomic, non-destructive output writing shared by every command that writes files.

An output is written to a temporary file in the destination directory and then renamed over the
destination with :func:`os.replace`, which is atomic on POSIX and Windows. A reader therefore sees
either the old file or the complete new one, never a partial file, even when the run is killed or two
runs race for the same path.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterable, Iterator

from actuator_design.errors import OutputError


def _same_file(a: Path, b: Path) -> bool:
    """True when ``a`` and ``b`` name the same file (same inode, or same resolved path)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        try:
            return a.resolve() == b.resolve()
        except OSError:
            return False


def check_output_path(path: os.PathLike | str, *, inputs: Iterable[os.PathLike | str] = (),
                      force: bool = False) -> Path:
    """Validate an output path before any work is done.

    Parameters
    ----------
    path : path-like
        Destination file.
    inputs : iterable of path-like
        Input files of the run; writing over one of them is always refused.
    force : bool
        Allow replacing an existing output.

    Returns
    -------
    pathlib.Path
        The destination path.

    Raises
    ------
    OutputError
        The directory is missing or not writable, the path is a directory, the path is one of the
        inputs, or the file exists and ``force`` is false.
    """
    out = Path(path)
    for item in inputs:
        if _same_file(Path(item), out):
            raise OutputError("refusing to write over an input file; choose another output path",
                              source=out)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"output directory '{parent}' does not exist; create it first", source=out)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"output directory '{parent}' is not writable; choose another location",
                          source=out)
    if out.is_dir():
        raise OutputError("output path is a directory; give a file name", source=out)
    if out.exists() and not force:
        raise OutputError("output file exists; pass --force to replace it", source=out)
    return out


@contextlib.contextmanager
def atomic_path(path: os.PathLike | str) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` only on success.

    Parameters
    ----------
    path : path-like
        Final destination.

    Yields
    ------
    pathlib.Path
        Temporary file in the same directory to write to. It is removed if the block raises.
    """
    out = Path(path)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent or ".")
    except OSError as exc:
        raise OutputError(f"cannot create a file in '{out.parent}': {exc.strerror}", source=out) from exc
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_bytes_atomic(path: os.PathLike | str, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    return Path(path)


def write_text_atomic(path: os.PathLike | str, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically (see :func:`atomic_path`)."""
    return write_bytes_atomic(path, text.encode("utf-8"))
