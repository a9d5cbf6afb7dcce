"""Atomic, non-destructive output writing shared by every command that writes files.

An output is written to a temporary file in the destination directory and then moved into place:
with :func:`os.replace` when replacing is allowed (``--force``), atomic on POSIX and Windows; and
otherwise with :func:`os.link`, which fails when the destination already exists, so that of several
runs racing to create the same file the first wins and the others fail with :class:`OutputError`
instead of replacing it. A reader sees either the old file or the complete new one, never a partial
file, even when the run is killed.

No output may replace a file the run reads: the primary inputs passed as ``inputs=`` and every file
recorded by :func:`actuator_design.inputs.checked_input` during the run (profiles, literature files,
design and space files, candidates). A new file gets the mode the umask allows (as ``open`` would
create it); a replaced file keeps its mode. Temporary files are named
``.NAME.actuator-design-PID-XXXX.tmp``; one left behind by a killed run (its process gone) is removed
by the next run that writes the same output.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
from pathlib import Path
from typing import Iterable, Iterator

from actuator_design.errors import OutputError
from actuator_design.inputs import read_by_run

_TMP_TAG = "actuator-design"

#: How :func:`check_output_path` decided for each destination (absolute path -> replacing allowed);
#: :func:`atomic_path` consumes the decision.
_replace_allowed: dict[str, bool] = {}


def _same_file(a: Path, b: Path) -> bool:
    """True when ``a`` and ``b`` name the same file (same inode, or same resolved path)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        try:
            return a.resolve() == b.resolve()
        except (OSError, RuntimeError):  # RuntimeError: a symlink loop (Python < 3.13)
            return False


def _refuse_inputs(out: Path, inputs: Iterable) -> None:
    if read_by_run(out) or any(_same_file(Path(item), out) for item in inputs):
        raise OutputError("refusing to write over an input file; choose another output path", source=out)


def check_output_path(path: os.PathLike | str, *, inputs: Iterable[os.PathLike | str] = (),
                      force: bool = False) -> Path:
    """Validate an output path before any work is done.

    Parameters
    ----------
    path : path-like
        Destination file.
    inputs : iterable of path-like
        Input files of the run; writing over one of them, or over any file the run has read so far
        (see :func:`actuator_design.inputs.run_inputs`), is always refused.
    force : bool
        Allow replacing an existing output. Without it the final step of :func:`atomic_path` creates
        the file exclusively.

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
    _refuse_inputs(out, inputs)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() else "does not exist"
        raise OutputError(f"output directory '{parent}' {what}; create it first", source=out)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"output directory '{parent}' is not writable; choose another location",
                          source=out)
    if out.is_dir():
        raise OutputError("output path is a directory; give a file name", source=out)
    if out.exists() and not force:
        raise OutputError("output file exists; pass --force to replace it", source=out)
    _replace_allowed[os.path.abspath(out)] = force
    return out


def ensure_output_dir(path: os.PathLike | str) -> Path:
    """Create the output directory ``path`` (and its parents) if missing.

    Raises
    ------
    OutputError
        ``path`` or a parent exists as a file, or the directory cannot be created.
    """
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError("exists and is not a directory; give a directory for the outputs",
                          source=out) from None
    except OSError as exc:
        raise OutputError(f"cannot create the output directory ({exc.strerror})", source=out) from None
    return out


def _temp_pattern(name: str) -> re.Pattern:
    return re.compile(rf"\.{re.escape(name)}\.{_TMP_TAG}-(\d+)-[0-9a-f]+\.tmp")


def _remove_stale_temporaries(out: Path) -> None:
    """Remove our temporary files for ``out`` whose writing process no longer exists."""
    pattern = _temp_pattern(out.name)
    with contextlib.suppress(OSError):
        for entry in os.scandir(out.parent or "."):
            match = pattern.fullmatch(entry.name)
            if not match or int(match.group(1)) == os.getpid():
                continue
            try:
                os.kill(int(match.group(1)), 0)
            except ProcessLookupError:
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
            except (PermissionError, OverflowError):
                continue


def _create_temporary(out: Path) -> Path:
    """Create an empty, recognizably named temporary file beside ``out``, with the umask's mode."""
    parent = out.parent if str(out.parent) else Path(".")
    for _ in range(16):
        tmp = parent / f".{out.name}.{_TMP_TAG}-{os.getpid()}-{secrets.token_hex(4)}.tmp"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666))
            return tmp
        except FileExistsError:
            continue
        except OSError as exc:
            raise OutputError(f"cannot create a file in '{parent}': {exc.strerror}", source=out) from exc
    raise OutputError(f"cannot create a temporary file in '{parent}'", source=out)


def _move_into_place(tmp: Path, out: Path, replace: bool) -> None:
    """Rename ``tmp`` over ``out`` (keeping an existing file's mode), or link it exclusively."""
    if replace:
        with contextlib.suppress(OSError):
            os.chmod(tmp, stat.S_IMODE(os.stat(out).st_mode))
        os.replace(tmp, out)
        return
    try:
        os.link(tmp, out)
    except FileExistsError:
        raise OutputError("output file was created by another run meanwhile; pass --force to replace it",
                          source=out) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
            raise
        if os.path.lexists(out):  # no hard links here: the best this file system allows
            raise OutputError("output file exists; pass --force to replace it", source=out) from None
        os.replace(tmp, out)
        return
    os.unlink(tmp)


@contextlib.contextmanager
def atomic_path(path: os.PathLike | str, *, replace: bool | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it into place only on success.

    Parameters
    ----------
    path : path-like
        Final destination.
    replace : bool, optional
        Allow replacing an existing file. Default: as :func:`check_output_path` decided for this path
        (its ``force``), or True when the path was not checked.

    Yields
    ------
    pathlib.Path
        Temporary file in the same directory to write to. It is removed if the block raises.

    Raises
    ------
    OutputError
        The destination is a file the run reads, exists when replacing is not allowed, or writing
        fails (disk full, file-size limit).
    """
    out = Path(path)
    if replace is None:
        replace = _replace_allowed.pop(os.path.abspath(out), True)
    _refuse_inputs(out, ())
    _remove_stale_temporaries(out)
    tmp = _create_temporary(out)
    try:
        try:
            yield tmp
            _refuse_inputs(out, ())
            _move_into_place(tmp, out, replace)
        except OSError as exc:
            if isinstance(exc, OutputError):
                raise
            raise OutputError(f"cannot write the output ({exc.strerror or type(exc).__name__}); check the "
                              "free space and file-size limits", source=out) from exc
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
    return write_bytes_atomic(path, text.encode("utf-8", errors="backslashreplace"))


@contextlib.contextmanager
def run_scope() -> Iterator[None]:
    """One run of a command: record the files it reads (:func:`actuator_design.inputs.run_inputs`) so
    that no output replaces them, and forget the output decisions of earlier runs."""
    from actuator_design.inputs import run_inputs

    _replace_allowed.clear()
    with run_inputs():
        try:
            yield
        finally:
            _replace_allowed.clear()
