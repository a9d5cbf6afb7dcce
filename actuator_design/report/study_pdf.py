"""The study summary as PDF: the same ranking, failures and pooled curves as ``study.html``.

The content is built as a :class:`~actuator_design.report.content.ReportContent` and laid out by the
design report's PDF writer (:func:`actuator_design.report.pdf.render_pdf`, fpdf2, no system
libraries), so the study PDF has the report's fonts, escaping of input text and reproducible bytes
(its date is the report date: ``SOURCE_DATE_EPOCH`` when set). The ranking table is the result's own
presentation table (:meth:`~actuator_design.domain.study.StudyResult.presentation`), the figure the
summary page's (:func:`actuator_design.report.study_summary.curves_figure`).
"""

from __future__ import annotations

from actuator_design.domain.presentation import Line, Table as ItemTable
from actuator_design.domain.score import FAIL, PASS
from actuator_design.report.content import ReportContent, Section, Table
from actuator_design.report.figures import Figure
from actuator_design.report.references import format_references

#: Relative widths of the ranking table's columns (rank, actuator, condition, files, verdict, score, note).
RANKING_WIDTHS = (0.6, 1.6, 1.2, 0.6, 0.9, 0.7, 2.4)
#: Relative widths of the fitted-constants table (rank, actuator, condition, Lo, FLo, k1-k3, a, b, V0, points).
CONSTANT_WIDTHS = (0.5, 1.4, 1.0, 0.7, 0.7, 0.7, 0.7, 0.7, 0.6, 0.6, 0.8, 0.9)


def _ranking(result) -> tuple[tuple[Table, ...], tuple[str, ...]]:
    """The ranking and the fitted constants as report tables, and the failure lines of the result's
    presentation."""
    items = result.presentation()
    tables = [item for item in items if isinstance(item, ItemTable)]
    ids, widths = ("table-study-ranking", "table-study-constants"), (RANKING_WIDTHS, CONSTANT_WIDTHS)
    out = tuple(Table(ids[i], t.title, tuple(t.columns), tuple(map(tuple, t.rows)), status_column=t.status_column,
                      widths=widths[i], note=t.caption) for i, t in enumerate(tables))
    failures = tuple(item.text for item in items if isinstance(item, Line))
    return out, failures


def study_content(result, envelope, meta) -> ReportContent:
    """The study summary as report content.

    Parameters
    ----------
    result : StudyResult
    envelope : Envelope
        The envelope the groups were scored against (its bands are drawn).
    meta : ReportMeta
        Command, date and versions (:func:`actuator_design.report.render.report_meta`).
    """
    from actuator_design.report.study_summary import curves_figure

    tables, failures = _ranking(result)
    passed = sum(1 for g in result.groups if g.score is not None and g.score.verdict == PASS)
    verdict = PASS if result.groups and passed == len(result.groups) and not result.failed else FAIL
    figure = Figure("fig-study", "Pooled curves against the band",
                    "Each group's pooled eq (1) and eq (2) fits over their measured ranges; grey: the literature "
                    "band of the envelope.",
                    "Pooled force-length and force-velocity curves of every actuator and condition over their "
                    "measured ranges, on the literature band.", curves_figure(result, envelope))
    ranking = Section("ranking", "Ranking",
                      ("Each actuator at each condition is fitted from all its recordings pooled (Klute, "
                       "Czerniecki & Hannaford 2002, eq 1 and 2), scored against the envelope and ranked by "
                       f"score. {passed} of {len(result.groups)} groups pass.",),
                      figures=(figure,), tables=tables)
    sections = [ranking]
    if failures:
        sections.append(Section("failures", "Recordings that failed", items=failures))
    sections.append(Section("references", "References"))
    best = max((float(g.score.score) for g in result.groups if g.score is not None), default=0.0)
    return ReportContent(
        title=f"Study against {result.envelope}",
        subtitle=f"{len(result.records)} recordings, {len(result.groups)} groups, {len(result.failed)} failed",
        verdict=verdict, verdict_text="", score=best, findings=(), statuses=(), sections=tuple(sections),
        references=format_references(["klute2002"]), meta=meta, figures=(figure,))


def study_pdf(result, envelope, meta) -> bytes:
    """The study summary (module doc) as PDF bytes."""
    from actuator_design.report.pdf import render_pdf

    return render_pdf(study_content(result, envelope, meta))


__all__ = ["study_content", "study_pdf"]
