"""Render the report content as one self-contained HTML5 file (Jinja2, autoescaped).

The file makes no network request: the CSS is inline, the figures are inline SVG (their text set in
DejaVu Sans with local fallbacks; no font is fetched), there are no scripts. Each SVG gets ``role="img"``, a ``<title>`` and an
``aria-labelledby``/``aria-describedby`` pair carrying the figure's text alternative; its ids are
prefixed with the figure id so several figures can share one document.
"""

from __future__ import annotations

import hashlib
import re
from functools import lru_cache
from importlib import resources

from markupsafe import Markup, escape

from actuator_design.report.content import ReportContent
from actuator_design.terminal import escape_controls

_PROLOG = re.compile(rb"^.*?(?=<svg\b)", re.S)
_METADATA = re.compile(r"<metadata>.*?</metadata>\s*", re.S)
_STYLE = re.compile(r"<style[^>]*>.*?</style>\s*", re.S)
_EMPTY_DEFS = re.compile(r"<defs>\s*</defs>\s*")
_ID = re.compile(r'\bid="([^"]+)"')
_REF = re.compile(r'(url\(#|href="#)([^)"]+)')
#: Figure text is SVG text in DejaVu Sans (as in the PDF); browsers without it use a close sans-serif.
FONT_STACK = "'DejaVu Sans', 'Bitstream Vera Sans', Verdana, 'Segoe UI', Arial, sans-serif"
_SIZE = re.compile(r'<svg\b([^>]*?)\swidth="[^"]*"\sheight="[^"]*"')


def inline_svg(svg: bytes, prefix: str, alt: str, title: str) -> Markup:
    """Make a matplotlib SVG document fit for inlining into HTML.

    Parameters
    ----------
    svg : bytes
        The SVG document.
    prefix : str
        Prefix for every id inside (the figure id).
    alt : str
        Text alternative (becomes ``<desc>``).
    title : str
        Short title (becomes ``<title>``).

    Returns
    -------
    markupsafe.Markup
        The ``<svg>`` element, responsive (no fixed width/height; the viewBox keeps the aspect).
    """
    text = _PROLOG.sub(b"", svg, count=1).decode("utf-8")
    text = _METADATA.sub("", text)
    text = _STYLE.sub("", text)
    text = _EMPTY_DEFS.sub("", text)
    text = _ID.sub(lambda m: f'id="{html_id(f"{prefix}-{m.group(1)}")}"', text)
    text = _REF.sub(lambda m: f"{m.group(1)}{html_id(f'{prefix}-{m.group(2)}')}", text)
    text = _SIZE.sub(r"<svg\1", text, count=1)
    text = text.replace("'DejaVu Sans'", FONT_STACK)
    head = (f'<svg role="img" aria-labelledby="{prefix}-title" aria-describedby="{prefix}-desc" '
            f'class="chart"')
    text = text.replace("<svg", head, 1)
    close = text.index(">", text.index("<svg")) + 1
    text = (text[:close] + f'<title id="{prefix}-title">{escape(title)}</title>'
            f'<desc id="{prefix}-desc">{escape(alt)}</desc>' + text[close:])
    return Markup(text.strip())


@lru_cache(maxsize=1)
def _environment():
    import jinja2

    template = resources.files("actuator_design.report").joinpath("templates", "report.html.j2")
    env = jinja2.Environment(
        loader=jinja2.DictLoader({"report.html.j2": template.read_text("utf-8")}),
        autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True)
    env.filters["status_class"] = lambda s: {"pass": "pass", "fail": "fail"}.get(str(s), "na")
    env.filters["html_id"] = html_id
    return env


_ID_UNSAFE = re.compile(r"[^A-Za-z0-9_-]")


def html_id(text) -> str:
    """An ``id`` (or fragment) for ``text`` in the safe alphabet ``A-Z a-z 0-9 _ -``, starting with a
    letter: ``"ref-javascript:x"`` becomes ``"ref-javascript-x-5b1f0c"``. Text outside the alphabet
    is replaced, with a short digest of the original appended so that distinct texts stay distinct."""
    text = str(text)
    safe = _ID_UNSAFE.sub("-", text)
    if safe != text or not safe[:1].isalpha():
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:6]
        safe = ("x-" if not safe[:1].isalpha() else "") + safe + "-" + digest
    return safe


def render_html(content: ReportContent) -> bytes:
    """The report as UTF-8 HTML bytes.

    Parameters
    ----------
    content : ReportContent

    Returns
    -------
    bytes
    """
    svgs = {f.id: inline_svg(f.svg, html_id(f.id), f.alt, f.title) for f in content.figures}
    html = _environment().get_template("report.html.j2").render(c=content, svgs=svgs)
    # Control characters and the bytes of non-UTF-8 file names (lone surrogates) from input, shown
    # escaped as on the terminal: HTML forbids the former and UTF-8 cannot hold the latter.
    return escape_controls(html, keep_lines=True).encode("utf-8")


__all__ = ["html_id", "render_html", "inline_svg"]
