"""Render the report content as PDF with fpdf2 alone (no system libraries).

Figures are the same SVGs as in the HTML, embedded as vector graphics by fpdf2's SVG support; tables
are fpdf2 tables; the text font is DejaVu Sans as shipped inside matplotlib (Unicode: ≤, ², ·, –).
Given the same content and date the bytes are identical: the creation date is the report date, the
file id is derived from the content, and fpdf2 draws nothing from the clock. Text the fonts cannot
draw (control characters, CJK or emoji in a label, bytes of a non-UTF-8 file name) is drawn escaped
or as U+FFFD, with one warning naming the characters replaced.
"""

from __future__ import annotations

import io
import re
import warnings
from pathlib import Path

from actuator_design.report.content import ReportContent, Section, Table
from actuator_design.terminal import escape_controls

#: Drawn in place of a character the PDF font has no glyph for.
REPLACEMENT = "\ufffd"

FONT = "DejaVu Sans"
MONO = "DejaVu Sans Mono"
COLORS = {"pass": (26, 127, 55), "fail": (192, 20, 28), "na": (154, 103, 0)}
FILLS = {"pass": (218, 251, 225), "fail": (255, 235, 233), "na": (255, 248, 197)}
INK = (31, 35, 40)
MUTED = (89, 99, 110)
SHADE = (246, 248, 250)


def _status(text: str) -> str:
    return {"pass": "pass", "fail": "fail"}.get(text, "na")


def _font_files() -> dict[tuple[str, str], Path]:
    import matplotlib

    ttf = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    return {(FONT, ""): ttf / "DejaVuSans.ttf", (FONT, "B"): ttf / "DejaVuSans-Bold.ttf",
            (FONT, "I"): ttf / "DejaVuSans-Oblique.ttf", (MONO, ""): ttf / "DejaVuSansMono.ttf"}


def _document(content: ReportContent):
    from fpdf import FPDF

    class ReportPDF(FPDF):
        replaced: dict[str, None] = {}

        def normalize_text(self, text: str) -> str:
            """Every text drawn passes here: control characters from input shown escaped, characters
            the current font has no glyph for drawn as U+FFFD (recorded for one note)."""
            text = escape_controls(text, keep_lines=True)
            cmap = getattr(self.current_font, "cmap", None)
            if cmap:
                fallback = REPLACEMENT if ord(REPLACEMENT) in cmap else "?"
                missing = {ch for ch in set(text) if ord(ch) not in cmap and ch not in "\n\t"}
                for ch in sorted(missing):
                    self.replaced[ch] = None
                    text = text.replace(ch, fallback)
            return super().normalize_text(text)

        def footer(self):
            self.set_y(-12)
            self.set_font(FONT, "", 7.5)
            self.set_text_color(*MUTED)
            self.cell(0, 5, f"{content.title} — {content.meta.date.strftime('%Y-%m-%d')}", align="L")
            self.set_x(self.l_margin)
            self.cell(0, 5, f"page {self.page_no()} of {{nb}}", align="R")
            self.set_text_color(*INK)

    pdf = ReportPDF(orientation="portrait", unit="mm", format="A4")
    pdf.replaced = {}
    for (family, style), path in _font_files().items():
        pdf.add_font(family, style, str(path))
    pdf.set_margins(16, 15, 16)
    pdf.set_auto_page_break(True, margin=18)
    pdf.set_creation_date(content.meta.date)
    pdf.set_title(escape_controls(content.title))
    pdf.set_subject(escape_controls(content.subtitle))
    pdf.set_creator("actuator-design")
    pdf.set_producer("actuator-design (fpdf2)")
    pdf.set_lang("en")
    return pdf


def _heading(pdf, text: str, size: float = 13, level: int = 0) -> None:
    if pdf.get_y() > pdf.h - 45:
        pdf.add_page()
    pdf.start_section(text, level=level)
    pdf.ln(2)
    pdf.set_font(FONT, "B", size)
    pdf.multi_cell(0, size * 0.5, text, new_x="LMARGIN", new_y="NEXT")
    pdf.ln(1.5)
    pdf.set_font(FONT, "", 9.5)


def _paragraph(pdf, text: str, size: float = 9.5, color=INK, style: str = "") -> None:
    pdf.set_font(FONT, style, size)
    pdf.set_text_color(*color)
    pdf.multi_cell(0, size * 0.5, text, new_x="LMARGIN", new_y="NEXT")
    pdf.set_text_color(*INK)
    pdf.ln(1.5)


def _verdict(pdf, content: ReportContent) -> None:
    key = _status(content.verdict)
    x, y, w = pdf.l_margin, pdf.get_y(), pdf.epw
    pdf.set_fill_color(*FILLS[key])
    pdf.set_draw_color(*COLORS[key])
    pdf.set_line_width(0.6)
    pdf.rect(x, y, w, 17, style="DF")
    pdf.set_xy(x + 4, y + 2.5)
    pdf.set_font(FONT, "B", 17)
    pdf.set_text_color(*COLORS[key])
    pdf.cell(48, 8, content.verdict.upper())
    pdf.set_font(FONT, "B", 11)
    pdf.set_text_color(*INK)
    pdf.cell(0, 8, f"score {content.score:g} / 100")
    pdf.set_xy(x + 4, y + 10)
    pdf.set_font(FONT, "", 9)
    pdf.cell(w - 8, 5, content.verdict_text)
    pdf.set_xy(x, y + 20)
    pdf.set_line_width(0.2)
    pdf.set_draw_color(0, 0, 0)
    pdf.set_fill_color(255, 255, 255)


def _findings(pdf, content: ReportContent) -> None:
    pdf.set_font(FONT, "B", 10.5)
    pdf.cell(0, 6, "Key findings", new_x="LMARGIN", new_y="NEXT")
    for n, finding in enumerate(content.findings, start=1):
        key = _status(finding.status)
        pdf.set_font(FONT, "B", 8)
        pdf.set_text_color(*COLORS[key])
        pdf.cell(24, 5, f"{n}. {finding.status.upper()}")
        pdf.set_text_color(*INK)
        pdf.set_font(FONT, "", 9.5)
        pdf.multi_cell(0, 5, finding.text, new_x="LMARGIN", new_y="NEXT")
        pdf.ln(0.8)
    pdf.ln(1.5)


def _table(pdf, table: Table, header_key: str | None = None) -> None:
    from fpdf.fonts import FontFace

    if pdf.get_y() > pdf.h - 50:
        pdf.add_page()
    pdf.set_font(FONT, "B", 9.5)
    pdf.multi_cell(0, 5, table.title, new_x="LMARGIN", new_y="NEXT")
    size = 7.5 if len(table.columns) >= 5 else 8.5
    pdf.set_font(FONT, "", size)
    widths = table.widths or tuple(1.0 for _ in table.columns)
    heading = FontFace(emphasis="BOLD", fill_color=SHADE)
    with pdf.table(col_widths=widths, headings_style=heading, line_height=size * 0.5 + 0.6,
                   text_align="LEFT", borders_layout="HORIZONTAL_LINES", padding=0.8,
                   repeat_headings=1) as out:
        head = out.row()
        for col in table.columns:
            head.cell(col)
        for values in table.rows:
            row = out.row()
            for i, cell in enumerate(values):
                if i == table.status_column:
                    row.cell(cell, style=FontFace(emphasis="BOLD", color=COLORS[_status(cell)]))
                elif table.columns[i] == "SHA-256":
                    row.cell(cell, style=FontFace(family=MONO, size_pt=6.2))
                else:
                    row.cell(cell)
    if table.note:
        pdf.ln(0.5)
        _paragraph(pdf, table.note, size=7.5, color=MUTED)
    pdf.ln(2.5)


def _svg_size(svg: bytes) -> tuple[float, float]:
    """Width and height of an SVG from its viewBox (matplotlib always writes one)."""
    match = re.search(rb'viewBox="\s*[-\d.]+[\s,]+[-\d.]+[\s,]+([\d.]+)[\s,]+([\d.]+)\s*"', svg)
    if match is None:
        raise ValueError("figure SVG has no viewBox")
    return float(match.group(1)), float(match.group(2))


def _drawable_svg(pdf, svg: bytes) -> bytes:
    """The figure's SVG with every character its text font has no glyph for as U+FFFD (recorded in
    ``pdf.replaced``); only text content holds non-ASCII characters, so markup is untouched."""
    text = svg.decode("utf-8")
    if text.isascii():
        return svg
    pdf.set_font(FONT, "", 8.5)
    cmap = pdf.current_font.cmap
    missing = sorted({ch for ch in set(text) if not ch.isascii() and ord(ch) not in cmap})
    for ch in missing:
        pdf.replaced[ch] = None
        text = text.replace(ch, REPLACEMENT)
    return text.encode("utf-8")


def _figure(pdf, figure, width_mm: float) -> None:
    width_pt, height_pt = _svg_size(figure.svg)
    height_mm = width_mm * height_pt / width_pt
    if pdf.get_y() + height_mm + 14 > pdf.h - pdf.b_margin:
        pdf.add_page()
    x = pdf.l_margin + (pdf.epw - width_mm) / 2
    # SVG elements without an explicit paint (matplotlib's black text) take the PDF's current colours.
    pdf.set_fill_color(0, 0, 0)
    pdf.set_draw_color(0, 0, 0)
    pdf.set_text_color(0, 0, 0)
    pdf.image(io.BytesIO(_drawable_svg(pdf, figure.svg)), x=x, y=pdf.get_y(), w=width_mm, h=height_mm,
              alt_text=escape_controls(figure.alt), title=escape_controls(figure.title))
    pdf.set_fill_color(255, 255, 255)
    pdf.set_text_color(*INK)
    pdf.set_y(pdf.get_y() + height_mm + 1.5)
    pdf.set_font(FONT, "B", 8.5)
    pdf.multi_cell(0, 4.3, f"{figure.title}. ", new_x="LMARGIN", new_y="NEXT")
    _paragraph(pdf, figure.caption, size=8.5, color=MUTED)
    pdf.ln(1)


def _section(pdf, content: ReportContent, section: Section) -> None:
    _heading(pdf, section.title)
    if section.id == "summary":
        _verdict(pdf, content)
        _findings(pdf, content)
    for text in section.paragraphs:
        _paragraph(pdf, text)
    if section.id == "summary" and content.statuses:
        _table(pdf, Table("table-status", "Status per group of criteria", ("Group", "Status"),
                          content.statuses, status_column=1, widths=(3.0, 1.0)))
    for figure in section.figures:
        small = figure.id.startswith("fig-trial")
        _figure(pdf, figure, 150 if small else 165)
    for table in section.tables:
        _table(pdf, table)
    if section.id == "references":
        for ref in content.references:
            pdf.set_font(FONT, "", 8.5)
            pdf.cell(8, 4.5, f"[{ref.label}]")
            pdf.multi_cell(0, 4.5, ref.text, new_x="LMARGIN", new_y="NEXT")
            pdf.ln(0.8)
    for item in section.items:
        pdf.set_font(MONO, "", 7)
        pdf.multi_cell(0, 3.8, item, new_x="LMARGIN", new_y="NEXT", wrapmode="CHAR")
        pdf.ln(0.6)


def render_pdf(content: ReportContent) -> bytes:
    """The report as PDF bytes.

    Parameters
    ----------
    content : ReportContent

    Returns
    -------
    bytes
    """
    pdf = _document(content)
    pdf.add_page()
    pdf.set_font(FONT, "B", 18)
    pdf.multi_cell(0, 8, content.title, new_x="LMARGIN", new_y="NEXT")
    _paragraph(pdf, content.subtitle, size=10, color=MUTED)
    for section in content.sections:
        if section.id in ("force-length", "force-velocity", "tables", "references"):
            pdf.add_page()
        _section(pdf, content, section)
    data = bytes(pdf.output())
    if pdf.replaced:
        shown = ", ".join(f"U+{ord(ch):04X}" for ch in list(pdf.replaced)[:8])
        more = f" and {len(pdf.replaced) - 8} more" if len(pdf.replaced) > 8 else ""
        warnings.warn(f"the PDF's fonts have no glyph for {len(pdf.replaced)} character(s) of the input "
                      f"({shown}{more}); the PDF shows them as {REPLACEMENT}, the HTML report as written",
                      UserWarning, stacklevel=2)
    return data


__all__ = ["render_pdf"]
