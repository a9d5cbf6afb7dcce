"""The report's content, built once from an assessment and rendered by both the HTML and PDF writers.

Everything either format shows is decided here — section texts, table rows as formatted strings,
figures, references — so the two formats cannot drift apart. The writers only lay it out.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime

from actuator_design.domain.assessment import Assessment
from actuator_design.domain.fit_presentation import normalization_lines
from actuator_design.domain.fit_result import FitQuality
from actuator_design.domain.score import FAIL, INCOMPLETE, PASS
from actuator_design.formatting import activation_text, fmt
from actuator_design.report.figures import Figure
from actuator_design.report.references import Reference, format_references

VERDICT_TEXT = {
    PASS: "The candidate meets every criterion of the envelope.",
    FAIL: "The candidate does not behave like skeletal muscle under this envelope.",
    INCOMPLETE: "Nothing failed, but some criteria could not be assessed: not a pass.",
}

GROUP_TITLES = {
    "force_length.parameter": "Force-length parameters (eq 3a–3c)",
    "force_length.band": "Force-length band",
    "force_length.sanity": "Force-length sanity",
    "force_velocity.parameter": "Force-velocity parameters (eq 3d–3e)",
    "force_velocity.band": "Force-velocity band",
    "force_velocity.sanity": "Force-velocity sanity",
    "eccentric": "Eccentric branch",
}


@dataclass(frozen=True)
class Table:
    """A table as formatted strings.

    Attributes
    ----------
    id : str
        Anchor.
    title : str
    columns : tuple of str
    rows : tuple of tuple of str
    status_column : int or None
        Column holding ``pass``/``fail``/``not assessed`` (styled in both formats).
    widths : tuple of float
        Relative column widths (PDF).
    note : str or None
        A sentence under the table.
    """

    id: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    status_column: int | None = None
    widths: tuple[float, ...] = ()
    note: str | None = None


@dataclass(frozen=True)
class Section:
    """One numbered section: paragraphs, figures and tables in that order of appearance."""

    id: str
    title: str
    paragraphs: tuple[str, ...] = ()
    figures: tuple[Figure, ...] = ()
    tables: tuple[Table, ...] = ()
    items: tuple[str, ...] = ()


@dataclass(frozen=True)
class ReportMeta:
    """Facts about the run that made the report (section 7).

    Attributes
    ----------
    command : str
        The command line, canonical form.
    date : datetime
        Report date (from ``SOURCE_DATE_EPOCH`` when set).
    date_source : str
        ``"SOURCE_DATE_EPOCH"`` or ``"clock"``.
    versions : tuple of (str, str)
        Tool and library versions.
    """

    command: str
    date: datetime
    date_source: str
    versions: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class ReportContent:
    """Everything both formats render."""

    title: str
    subtitle: str
    verdict: str
    verdict_text: str
    score: float
    findings: tuple
    statuses: tuple[tuple[str, str], ...]
    sections: tuple[Section, ...]
    references: tuple[Reference, ...]
    meta: ReportMeta
    figures: tuple[Figure, ...] = field(default=())


def _criterion_label(name: str) -> str:
    parts = name.split(".")
    return " · ".join(p.replace("_", " ") for p in parts)


def parameter_table(assessment: Assessment) -> Table:
    """Parameters against bounds with signed margins (fraction of the bound width)."""
    rows = []
    for c in assessment.score.criteria:
        if ".parameter." not in c.name:
            continue
        param = c.name.rsplit(".", 1)[1]
        printed = c.details.get("printed_bound") if c.details else None
        bound = f"[{printed[0]}, {printed[1]}]" if printed else fmt(c.bound)
        rows.append((param, fmt(c.value, 5), bound, c.where or "—",
                     "—" if c.margin is None else f"{c.margin:+.3f}", c.status))
    return Table("table-parameters", "Parameters against the envelope's bounds",
                 ("Parameter", "Value", "Bound [min, max]", "Source", "Signed margin", "Result"),
                 tuple(rows), status_column=5, widths=(1.1, 1.1, 1.5, 1.4, 1.2, 1.1),
                 note="Margin: distance to the nearer bound as a fraction of the bound's width; "
                      "negative outside. Bounds are met at the precision they were printed to "
                      f"(setting: {assessment.score.settings.get('precision', 'printed')}).")


def criteria_table(assessment: Assessment) -> Table:
    """Every criterion with value, bound, margin, where and result."""
    rows = []
    for c in assessment.score.criteria:
        margin = "—" if c.margin is None else f"{c.margin:+.3g} {c.unit}".strip()
        rows.append((_criterion_label(c.name), fmt(c.value), fmt(c.bound), margin, c.where or "—", c.status))
    return Table("table-criteria", "Every criterion",
                 ("Criterion", "Value", "Bound", "Margin", "Where", "Result"), tuple(rows),
                 status_column=5, widths=(2.3, 0.9, 1.3, 1.5, 1.6, 1.0),
                 note="Value and margin units: parameters in bound widths, band excursions in FLo, "
                      "the peak location in L/Lo.")


def _quality_rows(q: FitQuality) -> list[tuple[str, str]]:
    rows = [("samples n (dof)", f"{q.n} ({q.dof})"), ("residual RMS [F/FLo]", fmt(q.rms)),
            ("residual RMS [N]", fmt(q.rms_n)), ("R²", fmt(q.r2, 5))]
    for param, (lo, hi) in q.ci95.items():
        rows.append((f"95 % interval of {param}", f"[{fmt(lo)}, {fmt(hi)}]"))
    for warning in q.warnings:
        rows.append(("warning", warning))
    return rows


def _bounds_text(active) -> str:
    return ", ".join(f"{b.param} at its {b.side} bound {fmt(b.bound)}" for b in active) or "none"


def fit_tables(assessment: Assessment) -> tuple[Table, ...]:
    """Fit quality of each law: RMS, R², intervals, active bounds, warnings."""
    report = assessment.fit
    if report is None:
        return ()
    tables = []
    if report.force_length is not None:
        fl = report.force_length
        rows = [("k1, k2, k3", f"{fmt(fl.k1, 5)}, {fmt(fl.k2, 5)}, {fmt(fl.k3, 5)}"),
                ("Lo [mm]", f"{fmt(fl.lo_m * 1e3)} ({fl.lo_source})"),
                ("FLo [N]", f"{fmt(fl.f0_n)} ({fl.f0_source})"),
                ("status (solver)", f"{fl.status} ({fl.solver})"),
                ("active bounds", _bounds_text(fl.active_bounds)), *_quality_rows(fl.quality)]
        rows += [("note", n) for n in fl.notes]
        tables.append(Table("table-fit-force-length", "Force-length fit, eq (1)",
                            ("Quantity", "Value"), tuple(rows), widths=(1.2, 3.0)))
    if report.force_velocity is not None:
        fv = report.force_velocity
        r, alg = fv.refined, fv.algebraic
        rows = [("a/FLo, b/VLo", _hill_constants(fv, 5)
                 + (" (b/VLo = a/FLo by construction: VLo taken as V0)"
                    if fv.b_rel_equals_a_rel and not fv.linear_limit else "")),
                ("a [N], b [mm/s]", "— (a, b → ∞)" if fv.linear_limit else f"{fmt(r.a_n)}, {fmt(r.b_m_s * 1e3)}"),
                ("F0 [N]", f"{fmt(r.f0_n)} ({fv.f0_source})"),
                ("V0 = b·F0/a [mm/s]", fmt(r.v0_m_s * 1e3)),
                ("status", fv.status),
                ("active bounds", _bounds_text(r.active_bounds)),
                ("force-residual RMS: algebraic → refined [N]", f"{fmt(alg.rms_n)} → {fmt(r.rms_n)}"),
                *_quality_rows(fv.quality)]
        if fv.eccentric is not None:
            e = fv.eccentric
            rows.append(("eccentric asymptote [F/FLo]",
                         f"{fmt(e.asymptote)} (95 %: [{fmt(e.ci95[0])}, {fmt(e.ci95[1])}], n = {e.n})"))
        rows += [("finding", n) for n in fv.findings]
        rows += [("note", n) for n in fv.notes]
        tables.append(Table("table-fit-force-velocity", "Force-velocity fit, eq (2)",
                            ("Quantity", "Value"), tuple(rows), widths=(1.2, 3.0)))
    if report.levels:
        rows = []
        for level in report.levels:
            fl, fv = level.force_length, level.force_velocity
            rows.append((activation_text(level.activation, report.activation_unit),
                         "—" if fl is None else f"{fmt(fl.k1, 4)}, {fmt(fl.k2, 4)}, {fmt(fl.k3, 4)}",
                         "—" if fl is None else fmt(fl.f0_n),
                         "—" if fv is None else _hill_constants(fv, 3),
                         "maximal" if level.activation == report.maximal_activation else ""))
        tables.append(Table("table-fit-levels", "Fits per activation level",
                            ("Activation", "k1, k2, k3", "FLo [N]", "a/FLo, b/VLo", ""), tuple(rows),
                            widths=(1.2, 1.8, 0.9, 1.3, 0.8)))
    return tuple(tables)


def provenance_table(assessment: Assessment) -> Table:
    rows = tuple((f.name, f.role, f.reader or "—", f"{f.size:,}", f.sha256) for f in assessment.inputs)
    return Table("table-provenance", "Input files", ("File", "Role", "Reader", "Bytes", "SHA-256"),
                 rows, widths=(1.6, 0.7, 1.0, 0.7, 4.0))


def units_table(assessment: Assessment) -> Table | None:
    rows = tuple((f.name, column, unit) for f in assessment.inputs for column, unit in f.units.items())
    if not rows:
        return None
    return Table("table-units", "Units each column came in (converted to SI on import)",
                 ("File", "Column", "Unit in the file"), rows, widths=(2.0, 1.0, 1.0))


def metadata_table(assessment: Assessment) -> Table | None:
    rows = []
    for f in assessment.inputs:
        header = [f"{k[len('header: '):]} = {fmt(v)}" for k, v in f.metadata.items() if k.startswith("header: ")]
        rows += [(f.name, key, fmt(value)) for key, value in f.metadata.items() if not key.startswith("header: ")]
        if header:
            rows.append((f.name, "file header", "; ".join(header)))
    rows = tuple(rows)
    if not rows:
        return None
    return Table("table-rig-metadata", "Rig metadata", ("File", "Field", "Value"), rows,
                 widths=(1.4, 1.0, 3.6))


def _summary_paragraphs(assessment: Assessment) -> tuple[str, ...]:
    s = assessment.score
    n = len(s.criteria)
    counts = (f"{n - len(s.failures) - len(s.not_assessed)} of {n} criteria pass, {len(s.failures)} fail, "
              f"{len(s.not_assessed)} not assessed.")
    out = [f"Candidate '{assessment.candidate.name}' checked against the envelope "
           f"'{assessment.envelope.name}' ({assessment.envelope.title}). " + counts,
           f"Ranking score {s.score:g} / 100: the mean quality of the criteria (1 pass, 0 not assessed, "
           "exp(margin/scale) for a failure), so a near miss costs less than a gross one."]
    return tuple(out)


def _numbered(sections: tuple[Section, ...]) -> tuple[Section, ...]:
    """Number the tables in order of appearance ("Table 1. …")."""
    from dataclasses import replace

    out, n = [], 0
    for section in sections:
        tables = []
        for table in section.tables:
            n += 1
            tables.append(replace(table, title=f"Table {n}. {table.title}"))
        out.append(replace(section, tables=tuple(tables)))
    return tuple(out)


def _hill_constants(fv, digits: int) -> str:
    """``a/FLo, b/VLo`` as text; a linear limit (constants run off to infinity) in words, never its numbers."""
    if fv.linear_limit:
        return "linear limit (Hill's law does not apply)"
    return f"{fmt(fv.a_rel, digits)}, {fmt(fv.b_rel, digits)}"


def build_content(assessment: Assessment, figures: tuple[Figure, ...], extraction_figures: tuple[Figure, ...],
                  extraction_tables: tuple[Table, ...], meta: ReportMeta) -> ReportContent:
    """Assemble the seven sections of the report.

    Parameters
    ----------
    assessment : Assessment
    figures : tuple of Figure
        The force-length and force-velocity figures.
    extraction_figures : tuple of Figure
        Per-trial small multiples (may be empty).
    extraction_tables : tuple of Table
        The extracted points with their windows and diagnostics, and the evidence of each trial's
        protocol (empty without extraction).
    meta : ReportMeta

    Returns
    -------
    ReportContent
    """
    s = assessment.score
    env = assessment.envelope
    fl_fig, fv_fig = figures
    peak = assessment.peak_power
    fv_paragraphs = []
    stated = () if assessment.fit is None else normalization_lines(assessment.fit.normalization)
    if stated:
        fv_paragraphs.append(". ".join(stated) + ".")
    if peak is not None:
        dims = ""
        if peak.power_w is not None and peak.velocity_mm_s is not None:
            dims = f", i.e. {peak.power_w:.4g} W at {peak.velocity_mm_s:.4g} mm/s"
        fv_paragraphs.append(f"Peak concentric power {peak.p_rel:.4f} FLo·VLo at V = {peak.v_rel:.4f} VLo{dims} "
                             f"({peak.method}).")
    fv_paragraphs.append(f"Eccentric side: the envelope's asymptote is {env.eccentric_asymptote:g} FLo; the "
                         f"literature spans {env.eccentric_range[0]:g}–{env.eccentric_range[1]:g} FLo.")
    tables = (parameter_table(assessment), criteria_table(assessment), *fit_tables(assessment))
    fit_note = () if assessment.fit is not None else (
        "The candidate was given as parameters or sampled curves: no fit was made, so there is no fit quality.",)
    data_tables = [t for t in (*extraction_tables, provenance_table(assessment), units_table(assessment),
                               metadata_table(assessment)) if t is not None]
    data_paragraphs = []
    if not assessment.extraction:
        data_paragraphs.append("No raw time series among the inputs: there are no per-trial extraction "
                               "diagnostics.")
    n_points = sum(len(p.x) for p in assessment.points)
    if n_points:
        data_paragraphs.append(f"{n_points} measured points are drawn in Figures 1 and 2, normalized by the "
                               "fitted Lo, FLo and VLo.")
    data_paragraphs += list(assessment.notes)
    ref_paragraphs = [f"Erratum: {env.erratum}"] if env.erratum else []
    ref_paragraphs += list(env.notes)
    references = format_references(assessment.citation_keys())
    repro_items = (f"Command: {meta.command}",
                   f"Date: {meta.date.strftime('%Y-%m-%d %H:%M:%S UTC')} ({meta.date_source})",
                   *(f"{name} {version}" for name, version in meta.versions),
                   *(f"SHA-256 {f.sha256}  {f.name}" for f in assessment.inputs),
                   "Comparator settings: " + ", ".join(f"{k} = {fmt(v)}" for k, v in s.settings.items()))
    sections = (
        Section("summary", "1. Summary", _summary_paragraphs(assessment)),
        Section("force-length", "2. Force-length", (), (fl_fig,)),
        Section("force-velocity", "3. Force-velocity and power", tuple(fv_paragraphs), (fv_fig,)),
        Section("tables", "4. Tables", fit_note, (), tables),
        Section("data", "5. Data and provenance", tuple(data_paragraphs), extraction_figures, tuple(data_tables)),
        Section("references", "6. References", tuple(ref_paragraphs)),
        Section("reproducibility", "7. Reproducibility",
                ("Rerun the command below with the same inputs (same hashes) and the same "
                 "SOURCE_DATE_EPOCH to get byte-identical files.",), items=repro_items),
    )
    sections = _numbered(sections)
    statuses = tuple((GROUP_TITLES.get(k, k), v) for k, v in s.parts.items())
    return ReportContent(
        title=assessment.title,
        subtitle=f"{assessment.candidate.name} against {env.title}",
        verdict=s.verdict, verdict_text=VERDICT_TEXT[s.verdict], score=s.score,
        findings=assessment.findings, statuses=statuses, sections=sections, references=references,
        meta=meta, figures=(fl_fig, fv_fig, *extraction_figures))


__all__ = ["ReportContent", "ReportMeta", "Section", "Table", "build_content", "fmt"]
