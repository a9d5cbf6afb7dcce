"""The one gate every input file passes before it is opened, and the set of files a run reads.

:func:`checked_input` refuses anything that is not a regular file (a FIFO would block the read
forever, ``/dev/zero`` never ends, a directory or a symlink loop cannot be read) and, for the small
text inputs (literature files, rig profiles, design and space files, candidates, fit JSON), anything
larger than the kind's limit in :data:`SIZE_LIMITS`. :func:`read_input_bytes` then opens the file
without blocking, checks again on the open descriptor that it is a regular file (the path may have
been swapped in between) and reads at most the limit.

Every file that passes the gate while a run is active (:func:`run_inputs`, opened by the CLI for each
command) is recorded, so that :mod:`actuator_design.outputs` refuses to write over *any* file the run
reads, not only the primary inputs: profiles, literature files, design and space files, candidates
and the sample files they name. :func:`load_toml` and :func:`load_json` bound the nesting depth of
documents (stdlib only: the CLI imports this module before any command runs).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
import threading
from pathlib import Path
from typing import Iterator

from actuator_design.errors import InputFileError

MIB = 1024 * 1024

#: Largest accepted size [bytes] of each kind of small text input; rig files (``"rig"``) stream and
#: have no limit.
SIZE_LIMITS: dict[str, int | None] = {
    "literature": 4 * MIB,
    "profile": 1 * MIB,
    "design": 1 * MIB,
    "space": 1 * MIB,
    "candidate": 4 * MIB,
    "samples": 32 * MIB,
    "fit": 32 * MIB,
    "rig": None,
    "input": None,
}

#: Deepest nesting of tables/arrays (TOML) or objects/arrays (JSON) accepted in an input document.
MAX_DEPTH = 32

_FILE_TYPES = ((stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISCHR, "a character device"),
               (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


class _RunInputs:
    """Identities (device, inode) and paths of the files read by the current run."""

    def __init__(self) -> None:
        self.ids: set[tuple[int, int]] = set()
        self.paths: list[Path] = []
        self.lock = threading.Lock()

    def add(self, path: Path, st: os.stat_result) -> None:
        with self.lock:
            if (st.st_dev, st.st_ino) not in self.ids:
                self.ids.add((st.st_dev, st.st_ino))
                self.paths.append(path)


_run: _RunInputs | None = None


@contextlib.contextmanager
def run_inputs() -> Iterator[_RunInputs]:
    """Record, for the duration of the block, every file that passes :func:`checked_input`.

    Nested blocks share the outermost record. The CLI wraps each command in one; library users may
    wrap a sequence of reads and writes in one too.
    """
    global _run
    if _run is not None:
        yield _run
        return
    _run = _RunInputs()
    try:
        yield _run
    finally:
        _run = None


def read_by_run(path: os.PathLike | str) -> bool:
    """True when ``path`` names a file (same device and inode) read by the current run."""
    current = _run
    if current is None:
        return False
    try:
        st = os.stat(path)
    except OSError:
        return False
    return (st.st_dev, st.st_ino) in current.ids


def _kind_name(kind: str) -> str:
    return {"rig": "rig", "fit": "fit JSON", "samples": "samples CSV"}.get(kind, kind)


def _stat(path: Path, kind: str) -> os.stat_result:
    """``os.stat`` with the failures worded as one-line input errors."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise InputFileError(f"is a symbolic link to a missing file ({os.readlink(path)}); point it at the "
                                 "file or remove it", source=path) from None
        raise InputFileError("file not found; check the path", source=path) from None
    except PermissionError:
        raise InputFileError("permission denied; make the file readable", source=path) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputFileError("symbolic link loop; point the path at a real file", source=path) from None
        if exc.errno == errno.ENOTDIR:
            raise InputFileError("file not found (a parent in the path is not a directory); check the path",
                                 source=path) from None
        raise InputFileError(f"cannot read the {_kind_name(kind)} file ({exc.strerror}); check the path",
                             source=path) from None


def _refuse_irregular(path: Path, st: os.stat_result, kind: str) -> None:
    if stat.S_ISREG(st.st_mode):
        return
    what = next((name for test, name in _FILE_TYPES if test(st.st_mode)), "not a regular file")
    name = _kind_name(kind)
    article = "an" if name[0] in "aeiou" else "a"
    raise InputFileError(f"is {what}, not a regular file; give {article} {name} file", source=path)


def _refuse_oversize(path: Path, size: int, kind: str) -> None:
    limit = SIZE_LIMITS.get(kind)
    if limit is not None and size > limit:
        raise InputFileError(f"is {size / MIB:.1f} MiB; a {_kind_name(kind)} file may be at most "
                             f"{limit / MIB:g} MiB; check that this is the right file", source=path)


def checked_input(path: os.PathLike | str, kind: str = "rig") -> Path:
    """Refuse what is not a regular file within the kind's size limit; record it as read by the run.

    Parameters
    ----------
    path : path-like
    kind : str
        A key of :data:`SIZE_LIMITS`: named in the messages and selecting the size limit.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputFileError
        Missing, unreadable, a symlink loop, a directory, FIFO, device or socket, or too large.
    """
    path = Path(path)
    st = _stat(path, kind)
    _refuse_irregular(path, st, kind)
    _refuse_oversize(path, st.st_size, kind)
    if _run is not None:
        _run.add(path, st)
    return path


def read_input_bytes(path: os.PathLike | str, kind: str) -> bytes:
    """The bytes of a small input file, after :func:`checked_input`, read without blocking.

    The file is opened with ``O_NONBLOCK`` and checked again on the open descriptor, so a path swapped
    for a FIFO after the check cannot block the read; at most the size limit (plus one byte, to see
    a file that grew) is read.

    Raises
    ------
    InputFileError
        See :func:`checked_input`; also a file that grew past the limit while being read.
    """
    path = checked_input(path, kind)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except PermissionError:
        raise InputFileError("permission denied; make the file readable", source=path) from None
    except OSError as exc:
        raise InputFileError(f"cannot open the file ({exc.strerror}); check the path", source=path) from None
    with os.fdopen(fd, "rb") as handle:
        st = os.fstat(fd)
        _refuse_irregular(path, st, kind)
        limit = SIZE_LIMITS.get(kind)
        try:
            data = handle.read() if limit is None else handle.read(limit + 1)
        except OSError as exc:
            raise InputFileError(f"cannot read the file ({exc.strerror}); check the file", source=path) from None
    _refuse_oversize(path, len(data), kind)
    return data


def _depth(doc) -> int:
    """Nesting depth of dicts and lists in ``doc`` (a scalar is depth 0), without recursion."""
    deepest, stack = 0, [(doc, 1)]
    while stack:
        item, level = stack.pop()
        children = item.values() if isinstance(item, dict) else item if isinstance(item, list) else None
        if children is None:
            continue
        deepest = max(deepest, level)
        if level > MAX_DEPTH:
            break
        stack.extend((child, level + 1) for child in children)
    return deepest


def _too_deep(path) -> InputFileError:
    return InputFileError(f"nests tables or arrays more than {MAX_DEPTH} levels deep; no input of this tool "
                          "needs that, check the file", source=path)


def load_toml(text: str, source) -> dict:
    """Parse TOML ``text`` with the nesting depth bounded by :data:`MAX_DEPTH`.

    Raises
    ------
    InputFileError
        Not valid TOML (naming the line), or nested too deeply.
    """
    import tomllib

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputFileError(f"is not valid TOML ({' '.join(str(exc).split())}); fix the syntax",
                             source=source) from None
    except RecursionError:
        raise _too_deep(source) from None
    if _depth(doc) > MAX_DEPTH:
        raise _too_deep(source)
    return doc


def load_json(text: str, source):
    """Parse JSON ``text`` with the nesting depth bounded by :data:`MAX_DEPTH`.

    Raises
    ------
    InputFileError
        Not valid JSON (naming the line), or nested too deeply.
    """
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(f"is not valid JSON ({exc.msg} at line {exc.lineno})", source=source) from None
    except RecursionError:
        raise _too_deep(source) from None
    if _depth(doc) > MAX_DEPTH:
        raise _too_deep(source)
    return doc


__all__ = ["MAX_DEPTH", "SIZE_LIMITS", "checked_input", "load_json", "load_toml", "read_by_run",
           "read_input_bytes", "run_inputs"]
