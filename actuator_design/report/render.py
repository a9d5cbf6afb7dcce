"""Build a report in memory from an assessment and write its files together, atomically.

:func:`render_report` makes every figure and both documents before anything touches the disk;
:func:`write_report` then writes all files to temporary names beside their destinations and renames
them only once every one is complete, so an existing report is replaced whole or not at all.
"""

from __future__ import annotations

import contextlib
import os
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterable, Mapping

from actuator_design.domain.assessment import Assessment
from actuator_design.errors import UsageError
from actuator_design.outputs import atomic_path, check_output_path
from actuator_design.report.content import ReportMeta, build_content

FORMATS = ("html", "pdf")


def report_date(environ: Mapping[str, str] | None = None) -> tuple[datetime, str]:
    """The report date: ``SOURCE_DATE_EPOCH`` (seconds since 1970, UTC) when set, else the clock.

    Returns
    -------
    (datetime, str)
        The date (UTC, whole seconds) and where it came from (``"SOURCE_DATE_EPOCH"`` or ``"clock"``).

    Raises
    ------
    UsageError
        ``SOURCE_DATE_EPOCH`` is set but not a non-negative whole number, or too large for a date.
    """
    environ = os.environ if environ is None else environ
    raw = environ.get("SOURCE_DATE_EPOCH", "").strip()
    if raw:
        if not (raw.isascii() and raw.isdigit()):
            raise UsageError(f"SOURCE_DATE_EPOCH={raw[:40]!r} is not a whole number of seconds since 1970; "
                             "set it to e.g. $(git log -1 --format=%ct) or unset it")
        try:
            return datetime.fromtimestamp(int(raw), tz=timezone.utc), "SOURCE_DATE_EPOCH"
        except (OverflowError, OSError, ValueError):
            raise UsageError(f"SOURCE_DATE_EPOCH={raw[:40]!r} lies beyond the year 9999; set it to e.g. "
                             "$(git log -1 --format=%ct) or unset it") from None
    return datetime.now(timezone.utc).replace(microsecond=0), "clock"


def library_versions() -> tuple[tuple[str, str], ...]:
    """Versions of the tool and of the libraries that shape the numbers and the files."""
    from importlib.metadata import PackageNotFoundError, version

    from actuator_design import __version__

    out = [("actuator-design", __version__)]
    for name in ("numpy", "scipy", "cvxpy", "clarabel", "pandas", "matplotlib", "fpdf2", "jinja2", "pybtex"):
        try:
            out.append((name, version(name)))
        except PackageNotFoundError:
            continue
    import platform

    out.append(("python", platform.python_version()))
    return tuple(out)


def report_meta(command: str, environ: Mapping[str, str] | None = None) -> ReportMeta:
    """The reproducibility facts of this run."""
    date, source = report_date(environ)
    return ReportMeta(command=command, date=date, date_source=source, versions=library_versions())


def parse_formats(text: str | Iterable[str]) -> tuple[str, ...]:
    """``"html,pdf"`` -> ``("html", "pdf")``.

    Raises
    ------
    UsageError
        An unknown or empty format list.
    """
    items = text.split(",") if isinstance(text, str) else list(text)
    formats = tuple(dict.fromkeys(i.strip().lower() for i in items if i.strip()))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise UsageError(f"unknown report format {', '.join(bad) or repr(text)}; use html, pdf or html,pdf")
    return formats


def render_report(assessment: Assessment, meta: ReportMeta, formats: Iterable[str] = FORMATS) -> dict[str, bytes]:
    """Render the report documents in memory.

    Parameters
    ----------
    assessment : Assessment
    meta : ReportMeta
        Command, date and versions (section 7).
    formats : iterable of {"html", "pdf"}

    Returns
    -------
    dict
        ``{"html": bytes, "pdf": bytes}`` for the requested formats.
    """
    from actuator_design.report import figures
    from actuator_design.report.extraction import evidence_table, extraction_figures, extraction_table

    main_figures = (figures.force_length_figure(assessment), figures.force_velocity_figure(assessment))
    content = build_content(assessment, main_figures, extraction_figures(assessment),
                            tuple(t for t in (extraction_table(assessment), evidence_table(assessment)) if t), meta)
    out = {}
    for fmt in formats:
        if fmt == "html":
            from actuator_design.report.html import render_html

            out["html"] = render_html(content)
        elif fmt == "pdf":
            from actuator_design.report.pdf import render_pdf

            out["pdf"] = render_pdf(content)
        else:
            raise UsageError(f"unknown report format {fmt!r}; use html or pdf")
    return out


def output_paths(base: os.PathLike | str, formats: Iterable[str]) -> dict[str, Path]:
    """``reports/NAME`` -> ``{"html": reports/NAME.html, "pdf": reports/NAME.pdf}`` (a given
    ``.html``/``.pdf`` suffix is dropped first)."""
    base = Path(base)
    if base.suffix.lower() in (".html", ".pdf"):
        base = base.with_suffix("")
    return {fmt: base.with_name(f"{base.name}.{fmt}") for fmt in formats}


def check_report_paths(paths: Mapping[str, Path], *, inputs: Iterable = (), force: bool = False) -> None:
    """Validate every destination before any work (see :func:`actuator_design.outputs.check_output_path`)."""
    inputs = list(inputs)
    for path in paths.values():
        check_output_path(path, inputs=inputs, force=force)


def write_report(documents: Mapping[str, bytes], paths: Mapping[str, Path]) -> list[Path]:
    """Write all documents, renaming them into place only after every one is fully written.

    Parameters
    ----------
    documents : mapping
        ``{"html": bytes, ...}``.
    paths : mapping
        Destination per format.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    with contextlib.ExitStack() as stack:
        for fmt, data in documents.items():
            tmp = stack.enter_context(atomic_path(paths[fmt]))
            with open(tmp, "wb") as handle:
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
    return [paths[fmt] for fmt in documents]


__all__ = ["FORMATS", "check_report_paths", "library_versions", "output_paths", "parse_formats",
           "render_report", "report_date", "report_meta", "write_report"]
