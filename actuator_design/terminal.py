"""The one sanitizer for text that reaches a terminal: control characters from input are shown escaped.

A column name, a candidate or design name, a literature label or a file name may hold ``ESC ] 0;…``
(set the window title), ``ESC [2J`` (clear the screen), an OSC 52 clipboard write, a carriage return
that overwrites the line, or bidirectional overrides that reorder it. :func:`escape_controls` shows
each such character as ``\\x1b`` or ``\\u202e``, and a byte of a non-UTF-8 file name (decoded by
Python as a lone surrogate) as ``\\xNN``, so that printing never fails with ``UnicodeEncodeError``.

The CLI applies it where text leaves the process: :func:`sanitized_streams` wraps ``sys.stdout`` and
``sys.stderr`` for the run (every ``typer.echo`` and ``print``), :func:`console_class` gives the
rich console that escapes every string it renders (its own styling still reaches the terminal), and
:func:`json_text` escapes what ``json.dumps(..., ensure_ascii=False)`` leaves raw. Stdlib only.
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
from typing import Iterator

_UNSAFE = "\x00-\x08\x0a-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069\ud800-\udfff"
_UNSAFE_ALL = re.compile(f"[\t{_UNSAFE}]")
_UNSAFE_KEEP_LINES = re.compile(f"[{_UNSAFE.replace(chr(10) + '-', chr(11) + '-')}]")


def _escape(match: re.Match) -> str:
    code = ord(match.group())
    if 0xDC80 <= code <= 0xDCFF:  # a byte of a non-UTF-8 name, decoded with surrogateescape
        return f"\\x{code - 0xDC00:02x}"
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def escape_controls(text: str, *, keep_lines: bool = False) -> str:
    """``text`` with every control, bidirectional-override and lone-surrogate character escaped.

    Parameters
    ----------
    text : str
    keep_lines : bool
        Leave line feeds and tabs as they are (multi-line output); otherwise they are escaped too.

    Returns
    -------
    str
        Printable text: ``"a\\x1b]0;x"`` for ``"a" + ESC + "]0;x"``.
    """
    pattern = _UNSAFE_KEEP_LINES if keep_lines else _UNSAFE_ALL
    return pattern.sub(_escape, text)


_JSON_RAW = re.compile("[\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069\ud800-\udfff]")


def json_text(text: str) -> str:
    """JSON text from ``json.dumps(..., ensure_ascii=False)`` with the characters it leaves raw
    (DEL, C1 controls, bidirectional overrides, lone surrogates) written as ``\\uXXXX`` escapes."""
    return _JSON_RAW.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


class SanitizingStream(io.TextIOBase):
    """A text stream that escapes control characters (keeping lines and tabs) before passing text on.

    Parameters
    ----------
    raw : text stream
        The stream written to (``sys.stdout`` or ``sys.stderr`` of the process).
    """

    def __init__(self, raw) -> None:
        super().__init__()
        self.raw = raw

    @property
    def encoding(self):
        return getattr(self.raw, "encoding", "utf-8")

    @property
    def errors(self):
        return getattr(self.raw, "errors", "strict")

    def write(self, text) -> int:
        if not isinstance(text, str):
            raise TypeError(f"write() argument must be str, not {type(text).__name__}")
        self.raw.write(escape_controls(text, keep_lines=True))
        return len(text)

    def flush(self) -> None:
        self.raw.flush()

    def isatty(self) -> bool:
        return bool(getattr(self.raw, "isatty", lambda: False)())

    def fileno(self) -> int:
        return self.raw.fileno()

    def writable(self) -> bool:
        return True


def raw_stream(stderr: bool = False):
    """The process's own stdout (or stderr) under a :class:`SanitizingStream`, for rich, which
    escapes the strings it renders itself and must send its styling unescaped."""
    stream = sys.stderr if stderr else sys.stdout
    return stream.raw if isinstance(stream, SanitizingStream) else stream


@contextlib.contextmanager
def sanitized_streams() -> Iterator[None]:
    """Wrap ``sys.stdout`` and ``sys.stderr`` in :class:`SanitizingStream` for the block."""
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = (s if isinstance(s, SanitizingStream) else SanitizingStream(s) for s in saved)
    try:
        yield
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        sys.stdout, sys.stderr = saved


def console_class():
    """A :class:`rich.console.Console` subclass that escapes control characters in every string it
    renders (cells, titles, printed text) before rich parses its markup (rich imported lazily)."""
    from rich.console import Console

    class SafeConsole(Console):
        def render_str(self, text: str, **kwargs):
            return super().render_str(escape_controls(text, keep_lines=True), **kwargs)

    return SafeConsole


__all__ = ["SanitizingStream", "console_class", "escape_controls", "json_text", "raw_stream",
           "sanitized_streams"]
