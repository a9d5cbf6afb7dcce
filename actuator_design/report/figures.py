"""The report's figures as deterministic vector SVG (matplotlib, no pyplot, no global state).

- :func:`force_length_figure`: in the manner of Klute et al. (2002) Fig. 2 — the Table 1 curves,
  each drawn only over the length range it is valid for (footnotes 1–4) and labelled; the band they
  form; the operating range; the candidate's measured points and curve, with the stretches outside
  the band and any parameter outside eq (3a)–(3c) marked in red. A fitted curve with a valid range
  (the lengths measured) is drawn solid there and thin and dashed outside it, where it is an
  extrapolation the comparator does not judge — as the Table 1 rows are.
- :func:`force_velocity_figure`: in the manner of Fig. 3 — concentric and eccentric sides, the
  Table 2 curves and their band, the literature range of eccentric asymptotes (1.2–1.8 FLo) and the
  envelope's 1.3; below it the power ``P = F·V`` with the peak power and the velocity it occurs at.
- :func:`extraction_figure`: small multiples, one panel per trial, with the window each point was
  taken over.

Every figure is rendered with ``svg.hashsalt`` fixed and no date in the metadata, so the same input
always gives the same bytes. Text stays SVG text (``svg.fonttype = "none"``), set in DejaVu Sans: the
PDF embeds that font and keeps the labels searchable, and fpdf2 converts text in a fraction of the
time it needs for thousands of glyph paths.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass

import numpy as np

from actuator_design.domain.assessment import Assessment
from actuator_design.domain.candidate import (
    ForceLengthParameters,
    ForceVelocityParameters,
    SampledCurve,
)
from actuator_design.models import force_length, force_velocity, hill_force_normalized

#: matplotlib settings of every report figure (applied with ``rc_context``, never globally).
RC = {
    "svg.hashsalt": "actuator-design-report",
    "svg.fonttype": "none",
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 7.5,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "path.simplify": False,
    "text.parse_math": False,  # labels from input ("$x_{1"), never mathtext
}

CANDIDATE = "#d95f02"
VIOLATION = "#c0141c"
BAND = "#9ecae1"
BAND_EDGE = "#3182bd"
LITERATURE = "#555555"
EXCLUDED = "#a0a0a0"
RANGE = "#f0f0f0"
POINTS = "#1b1b1b"


@dataclass(frozen=True)
class Figure:
    """One rendered figure.

    Attributes
    ----------
    id : str
        HTML id / anchor (``"fig-force-length"``).
    title : str
        Caption title.
    caption : str
        What the figure shows, in one or two sentences.
    alt : str
        Text alternative describing the content (for screen readers and the PDF's alt text).
    svg : bytes
        The SVG document.
    """

    id: str
    title: str
    caption: str
    alt: str
    svg: bytes


_METADATA = re.compile(rb"<metadata>.*?</metadata>\s*", re.S)


def _render(fig) -> bytes:
    """The figure as SVG bytes, without matplotlib's RDF metadata block (no date, nothing to parse)."""
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        # The SVG keeps text as text (svg.fonttype none): a browser draws any glyph with its own
        # fonts, and the PDF replaces and reports the ones its font lacks (report/pdf.py).
        warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from font", category=UserWarning)
        fig.savefig(buffer, format="svg", metadata={"Date": None})
    return _METADATA.sub(b"", buffer.getvalue(), count=1)


def _new_figure(width_in: float, height_in: float, rows: int = 1, cols: int = 1, layout="constrained", **kwargs):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(width_in, height_in), layout=layout)
    axes = fig.subplots(rows, cols, squeeze=False, **kwargs)
    return fig, axes


def _failed(assessment: Assessment, name: str) -> bool:
    return any(c.name == name and c.passed is False for c in assessment.score.criteria)


def _parameter_violations(assessment: Assessment, part: str) -> list[str]:
    """Lines like ``k1 = -3.1 outside [-13.5, -4.5] (eq 3a)`` for the failed parameter criteria."""
    lines = []
    for c in assessment.score.group(f"{part}.parameter"):
        if c.passed is False and c.value is not None:
            printed = c.details.get("printed_bound") or [f"{b:g}" for b in c.bound]
            lines.append(f"{c.name.rsplit('.', 1)[1]} = {c.value:.4g} outside "
                         f"[{printed[0]}, {printed[1]}] ({c.where})")
    return lines


def _spread_labels(ys: list[float], gap: float) -> list[float]:
    """Move label heights apart by at least ``gap`` while keeping their order."""
    order = np.argsort(ys)
    placed = np.array(ys, dtype=float)[order]
    for i in range(1, len(placed)):
        placed[i] = max(placed[i], placed[i - 1] + gap)
    out = np.empty_like(placed)
    out[order] = placed
    return list(out)


def _violation_box(ax, lines: list[str], title: str, corner: str = "lower right") -> None:
    """A red box listing what lies outside the envelope, in a corner of the axes."""
    vertical, horizontal = corner.split()
    x, ha = (0.98, "right") if horizontal == "right" else (0.02, "left")
    y, va = (0.97, "top") if vertical == "upper" else (0.03, "bottom")
    ax.text(x, y, "\n".join([title, *lines]), transform=ax.transAxes, ha=ha, va=va, multialignment="left",
            color=VIOLATION, fontsize=7.5, zorder=10,
            bbox={"boxstyle": "round,pad=0.35", "facecolor": "white", "edgecolor": VIOLATION, "alpha": 0.92})


def _legend_below(fig, axes, ncols: int) -> None:
    """One legend under the axes for all labelled artists (duplicates by label dropped)."""
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=ncols, frameon=False)


def _outside_band(x: np.ndarray, f: np.ndarray, band) -> np.ndarray:
    """``f`` where the curve is outside the band (nan elsewhere), for a red overlay."""
    lo, hi = band.at(x)
    outside = np.isfinite(lo) & ((f < lo - 1e-9) | (f > hi + 1e-9))
    return np.where(outside, f, np.nan)


def _split_at_valid_range(x: np.ndarray, y: np.ndarray, valid, eccentric_inside: bool = False):
    """``(y inside, y outside)`` of a parametric curve with a ``valid`` range, nan elsewhere.

    Both keep the boundary points so the solid and dashed pieces join. Without a valid range
    everything is inside. With ``eccentric_inside`` (force-velocity), ``x < 0`` counts as inside
    when the valid range starts at ``v <= 0``: the valid range is concentric, the eccentric branch is
    judged by its asymptote.
    """
    if valid is None:
        return y, np.full_like(y, np.nan)
    lo, hi = valid
    inside = (x >= lo) & (x <= hi)
    if eccentric_inside and lo <= 0:
        inside |= x < 0
    outside = ~inside
    joined = outside | np.concatenate([outside[1:], [False]]) | np.concatenate([[False], outside[:-1]])
    return np.where(inside, y, np.nan), np.where(joined, y, np.nan)


def _plot_candidate(ax, x, y, valid, label: str, lw: float = 2.0, eccentric_inside: bool = False):
    """Draw a candidate curve: solid over its valid range, thin and dashed outside it.

    Returns the inside part (the stretch the comparator judged), for the red overlay.
    """
    y_in, y_out = _split_at_valid_range(x, y, valid, eccentric_inside)
    ax.plot(x, y_in, color=CANDIDATE, lw=lw, zorder=5, label=label)
    if np.isfinite(y_out).any():
        ax.plot(x, y_out, color=CANDIDATE, lw=0.9, ls="--", zorder=4,
                label="candidate outside its fitted range (extrapolated, not judged)" if label else None)
    return y_in


def _candidate_fl(part, x: np.ndarray) -> np.ndarray:
    if isinstance(part, ForceLengthParameters):
        return force_length(x, part.k1, part.k2, part.k3)
    return part.interpolate(x)


def _y_limits(values: list[np.ndarray], low: float, high: float, floor: float, ceiling: float):
    finite = np.concatenate([v[np.isfinite(v)] for v in values if v.size] or [np.array([0.0])])
    lo = min(low, max(floor, float(finite.min()) - 0.05)) if finite.size else low
    hi = max(high, min(ceiling, float(finite.max()) + 0.08)) if finite.size else high
    return lo, hi


def _fl_literature(ax, rows, band_ids, envelope) -> tuple[list, list, list]:
    """Draw the Table 1 curves, each over its valid range; their label positions and texts."""
    label_x, label_y, label_text = [], [], []
    for row in rows:
        lo, hi = row.length_range or envelope.length_range
        x = np.linspace(lo, hi, 200)
        y = force_length(x, row.parameters["k1"], row.parameters["k2"], row.parameters["k3"])
        inside = row.id in band_ids
        ax.plot(x, y, color=LITERATURE if inside else EXCLUDED, lw=0.9,
                ls="-" if inside else "--", zorder=3)
        label_x.append(hi)
        label_y.append(float(y[-1]))
        label_text.append(row.printed_label + ("" if inside else " (not in envelope)"))
    return label_x, label_y, label_text


def _fl_candidate(ax, part, x_min: float, x_max: float, band) -> list:
    """Draw the candidate's force-length curve (red where outside the band); the values drawn."""
    if isinstance(part, ForceLengthParameters):
        x = np.linspace(x_min, x_max, 400)
        label = f"candidate, eq (1): k = ({part.k1:.3g}, {part.k2:.3g}, {part.k3:.3g})"
    else:
        x = np.linspace(part.x[0], part.x[-1], 400)
        label = f"candidate, sampled ({part.x.size} samples)"
    y = _candidate_fl(part, x)
    valid = part.valid_range if isinstance(part, ForceLengthParameters) else None
    if valid is not None:
        label += f", fitted over {valid[0]:.3g}–{valid[1]:.3g} L/Lo"
    judged = _plot_candidate(ax, x, y, valid, label)
    if isinstance(part, SampledCurve):
        ax.plot(part.x, part.f, "o", ms=3, color=CANDIDATE, zorder=6)
    if band is not None:
        red = _outside_band(x, judged, band)
        if np.isfinite(red).any():
            ax.plot(x, red, color=VIOLATION, lw=3.2, zorder=6, solid_capstyle="butt",
                    label="candidate outside the band")
    return [y]


def _fl_x_span(assessment: Assessment) -> tuple[float, float]:
    """The length axis: at least 0.5–1.5 L/Lo, widened to the data and sampled curves."""
    part = assessment.candidate.force_length
    xs = [np.asarray(p.x) for p in assessment.points_of("force_length")]
    if isinstance(part, SampledCurve):
        xs.append(part.x)
    return (min([0.5] + [float(x.min()) for x in xs if x.size]),
            max([1.5] + [float(x.max()) for x in xs if x.size]))


def _fl_decorate(ax, assessment, labels, curve_values, x_min, x_max) -> list[str]:
    """Limits, row labels, axis texts and the violation box; the parameter violations."""
    l0, l1 = assessment.envelope.length_range
    y_lo, y_hi = _y_limits(curve_values, -0.05, 1.25, -0.8, 2.0)
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlim(x_min, x_max + 0.12 * (x_max - x_min))
    gap = 0.045 * (y_hi - y_lo)
    label_x, label_y, label_text = labels
    for x, y, text in zip(label_x, _spread_labels(label_y, gap), label_text):
        ax.text(x + 0.01, min(max(y, y_lo + gap), y_hi - gap), text, fontsize=7, color=LITERATURE,
                va="center", ha="left", zorder=8)
    ax.text((l0 + l1) / 2, y_hi, f"operating range {l0:g}–{l1:g} L/Lo", ha="center", va="top",
            fontsize=7, color="#707070")
    ax.set_xlabel("normalized length L/Lo")
    ax.set_ylabel("normalized force F/FLo")
    ax.set_title("Force-length: candidate against Klute et al. (2002) Table 1")
    violations = _parameter_violations(assessment, "force_length")
    if violations:
        _violation_box(ax, violations, "Parameters outside eq (3):")
    if assessment.candidate.force_length is None:
        ax.text(0.5, 0.5, "no force-length part: not assessed", transform=ax.transAxes, ha="center",
                color=VIOLATION, fontsize=9)
    return violations


def force_length_figure(assessment: Assessment, *, literature_rows=None) -> Figure:
    """Force-length figure in the manner of Klute et al. (2002) Fig. 2.

    Parameters
    ----------
    assessment : Assessment
    literature_rows : sequence of LiteratureRow, optional
        Table 1 rows to draw; by default the envelope's rows (the band's rows). Rows outside the
        envelope are drawn dashed.

    Returns
    -------
    Figure
    """
    import matplotlib

    envelope = assessment.envelope
    band_rows = envelope.force_length_rows
    rows = list(literature_rows) if literature_rows is not None else list(band_rows)
    part = assessment.candidate.force_length
    l0, l1 = envelope.length_range
    x_min, x_max = _fl_x_span(assessment)

    with matplotlib.rc_context(RC):
        fig, axes = _new_figure(6.4, 4.8)
        ax = axes[0, 0]
        ax.axvspan(l0, l1, color=RANGE, zorder=0, lw=0)
        for edge in (l0, l1):
            ax.axvline(edge, color="#b0b0b0", lw=0.8, ls=":", zorder=1)
        band = envelope.force_length_band
        if band is not None:
            ax.fill_between(band.x, band.lower, band.upper, color=BAND, alpha=0.55, lw=0, zorder=2,
                            label="literature band (rows valid at each length)")
        labels = _fl_literature(ax, rows, {r.id for r in band_rows}, envelope)
        curve_values = _fl_candidate(ax, part, x_min, x_max, band) if part is not None else []
        for p in assessment.points_of("force_length"):
            ax.plot(p.x, p.f, "o", ms=3.5, mfc="white", mec=POINTS, mew=0.9, zorder=7, label=p.label)
            curve_values.append(np.asarray(p.f))
        violations = _fl_decorate(ax, assessment, labels, curve_values, x_min, x_max)
        _legend_below(fig, [ax], ncols=2)
        svg = _render(fig)

    status = assessment.score.group_status("force_length.band")
    alt = (f"Force-length plot of normalized force against normalized length from {x_min:g} to "
           f"{x_max:g} L/Lo. It shows {len(rows)} literature curves of Table 1, each over its valid range, "
           f"the literature band over the operating range {l0:g}–{l1:g} L/Lo, "
           + (f"and the candidate's curve; band criterion: {status}." if part is not None
              else "and no candidate curve (not assessed).")
           + (" Parameters outside eq (3): " + "; ".join(violations) + "." if violations else ""))
    return Figure("fig-force-length", "Figure 1. Force-length",
                  "Candidate (orange, red where outside the band) against the Table 1 curves of Klute "
                  "et al. (2002), each drawn only over the lengths its source covers; blue: the band "
                  "those curves form; grey: the operating range.", alt, svg)


def _candidate_fv(part, v: np.ndarray, asymptote: float | None) -> np.ndarray:
    if isinstance(part, ForceVelocityParameters):
        if asymptote is None:
            with np.errstate(divide="ignore", invalid="ignore"):
                f = hill_force_normalized(v, part.a_rel, part.b_rel)
            return np.where(v >= 0, f, np.nan)
        return force_velocity(v, part.a_rel, part.b_rel, asymptote)
    return part.interpolate(v)


def _fv_backdrop(ax, axp, envelope) -> None:
    """The operating range, the literature's eccentric asymptotes, the envelope's asymptote and the band."""
    vmax = envelope.velocity_abs_max
    e_lo, e_hi = envelope.eccentric_range
    ax.axvspan(-vmax, vmax, color=RANGE, zorder=0, lw=0)
    ax.axvline(0.0, color="#b0b0b0", lw=0.8, zorder=1)
    ax.fill_between([-vmax, 0.0], [e_lo, e_lo], [e_hi, e_hi], color="#c7e9c0", alpha=0.6, lw=0,
                    zorder=1, label=f"eccentric asymptotes in the literature, {e_lo:g}–{e_hi:g} FLo")
    ax.plot([-vmax, 0.0], [envelope.eccentric_asymptote] * 2, color="#238b45", lw=1.2, ls=(0, (6, 3)), zorder=2,
            label=f"envelope asymptote {envelope.eccentric_asymptote:g} FLo")
    band = envelope.force_velocity_band
    if band is not None:
        ax.fill_between(band.x, band.lower, band.upper, color=BAND, alpha=0.55, lw=0, zorder=2,
                        label="literature band (concentric)")
        axp.fill_between(band.x, band.lower * band.x, band.upper * band.x, color=BAND, alpha=0.55,
                         lw=0, zorder=2)


def _fv_literature(ax, axp, rows, band_ids, vmax: float) -> tuple[list, list]:
    """Draw the Table 2 Hill curves and their power; their label heights and texts."""
    v = np.linspace(0.0, vmax, 300)
    label_y, label_text = [], []
    for row in rows:
        f = hill_force_normalized(v, row.parameters["a_rel"], row.parameters["b_rel"])
        inside = row.id in band_ids
        style = {"color": LITERATURE if inside else EXCLUDED, "lw": 0.9, "ls": "-" if inside else "--",
                 "zorder": 3}
        ax.plot(v, f, **style)
        axp.plot(v, f * v, **{**style, "lw": 0.7})
        label_y.append(float(f[-1]))
        label_text.append(row.printed_label + ("" if inside else " (not in envelope)"))
    return label_y, label_text


def _fv_label(assessment, part, hill_reference, asymptote) -> str:
    """The legend text of the candidate's force-velocity curve."""
    if isinstance(part, ForceVelocityParameters):
        ecc = "" if asymptote is None else f", eccentric asymptote {asymptote:.3g}"
        label = f"candidate, eq (2): a/FLo = {part.a_rel:.3g}, b/VLo = {part.b_rel:.3g}{ecc}"
    elif hill_reference is not None or assessment.candidate.force_velocity_samples is part:
        label = f"candidate, measured ({part.x.size} samples, scored)"
    else:
        label = f"candidate, sampled ({part.x.size} samples)"
    valid = part.valid_range if isinstance(part, ForceVelocityParameters) else None
    return label + (f", fitted over {valid[0]:.3g}–{valid[1]:.3g} VLo" if valid is not None else "")


def _fv_hill_reference(ax, hill_reference, vmax: float) -> None:
    """A Hill fit beside measured samples, thin and dashed, for reference."""
    v_fit = np.linspace(0.0, vmax, 300)
    with np.errstate(all="ignore"):
        f_fit = hill_force_normalized(v_fit, hill_reference.a_rel, hill_reference.b_rel)
    ax.plot(v_fit, f_fit, color=CANDIDATE, lw=1.0, ls=(0, (4, 2)), zorder=4,
            label=f"Hill fit, eq (2): a/FLo = {hill_reference.a_rel:.3g}, "
                  f"b/VLo = {hill_reference.b_rel:.3g} (VLo of the fit)")


def _fv_peak(axp, peak, vmax: float) -> None:
    """Mark and annotate the peak power."""
    axp.plot([peak.v_rel], [peak.p_rel], "o", ms=6, mfc=CANDIDATE, mec="black", zorder=7)
    dims = ""
    if peak.power_w is not None and peak.velocity_mm_s is not None:
        dims = f"\n= {peak.power_w:.3g} W at {peak.velocity_mm_s:.3g} mm/s"
    axp.annotate(f"peak {peak.p_rel:.3f} FLo·VLo\nat V = {peak.v_rel:.3f} VLo{dims}",
                 xy=(peak.v_rel, peak.p_rel), xytext=(-0.95 * vmax, peak.p_rel * 0.9),
                 fontsize=7.5, va="top", arrowprops={"arrowstyle": "->", "color": "#444444", "lw": 0.8})


def _fv_candidate(ax, axp, assessment, part, hill_reference, asymptote) -> list:
    """Draw the judged force-velocity curve, its power and peak (red where outside the band); values drawn."""
    envelope = assessment.envelope
    vmax = envelope.velocity_abs_max
    x = np.linspace(-vmax, vmax, 601) if isinstance(part, ForceVelocityParameters) \
        else np.linspace(part.x[0], part.x[-1], 400)
    y = _candidate_fv(part, x, asymptote)
    valid = part.valid_range if isinstance(part, ForceVelocityParameters) else None
    if hill_reference is not None:
        _fv_hill_reference(ax, hill_reference, vmax)
    judged = _plot_candidate(ax, x, y, valid, _fv_label(assessment, part, hill_reference, asymptote),
                             eccentric_inside=True)
    if isinstance(part, SampledCurve):
        ax.plot(part.x, part.f, "o", ms=3, color=CANDIDATE, zorder=6)
    band = envelope.force_velocity_band
    if band is not None:
        red = _outside_band(x, judged, band)
        if np.isfinite(red).any():
            ax.plot(x, red, color=VIOLATION, lw=3.2, zorder=6, solid_capstyle="butt",
                    label="candidate outside the band")
    conc = x >= 0
    _plot_candidate(axp, x[conc], (y * x)[conc], valid, "candidate power P = F·V")
    if assessment.peak_power is not None:
        _fv_peak(axp, assessment.peak_power, vmax)
    return [y]


def _fv_decorate(ax, axp, assessment, labels, curve_values, asymptote) -> list[str]:
    """Limits, row labels, axis texts and the violation box; what lies outside the envelope."""
    envelope = assessment.envelope
    vmax = envelope.velocity_abs_max
    e_lo, e_hi = envelope.eccentric_range
    y_lo, y_hi = _y_limits(curve_values, -0.05, max(1.95, e_hi + 0.15), -0.5, 2.5)
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlim(-vmax * 1.02, vmax * 1.22)
    gap = 0.04 * (y_hi - y_lo)
    for y, text in zip(_spread_labels(labels[0], gap), labels[1]):
        ax.text(vmax + 0.015, y, text, fontsize=7, color=LITERATURE, va="center", ha="left", zorder=8)
    ax.text(-vmax / 2, 0.4, "eccentric (lengthening)", ha="center", fontsize=7.5, color="#707070")
    ax.text(vmax / 2, 1.15, "concentric (shortening)", ha="center", fontsize=7.5, color="#707070")
    ax.set_ylabel("normalized force F/FLo")
    ax.set_title("Force-velocity: candidate against Klute et al. (2002) Table 2")
    violations = _parameter_violations(assessment, "force_velocity")
    if _failed(assessment, "eccentric.asymptote") and asymptote is not None:
        violations.append(f"eccentric asymptote {asymptote:.3g} outside {e_lo:g}–{e_hi:g} FLo")
    if violations:
        _violation_box(ax, violations, "Outside the envelope:", "upper right")
    if assessment.candidate.force_velocity_curve is None:
        ax.text(0.5, 0.5, "no force-velocity part: not assessed", transform=ax.transAxes, ha="center",
                color=VIOLATION, fontsize=9)
    axp.axvline(0.0, color="#b0b0b0", lw=0.8)
    axp.set_xlabel("normalized shortening velocity V/VLo (lengthening negative)")
    axp.set_ylabel("power P/(FLo·VLo)")
    axp.set_ylim(bottom=0.0)
    return violations


def force_velocity_figure(assessment: Assessment, *, literature_rows=None) -> Figure:
    """Force-velocity and power figure in the manner of Klute et al. (2002) Fig. 3.

    Parameters
    ----------
    assessment : Assessment
    literature_rows : sequence of LiteratureRow, optional
        Table 2 rows to draw; by default the envelope's rows. Rows outside the envelope are dashed.

    Returns
    -------
    Figure
    """
    import matplotlib

    envelope = assessment.envelope
    band_rows = envelope.force_velocity_rows
    rows = list(literature_rows) if literature_rows is not None else list(band_rows)
    fitted = assessment.candidate.force_velocity
    # The curve the band criteria judged: the measured samples of a bench candidate, else its part;
    # a Hill fit beside measured samples is drawn thin and dashed for reference.
    part = assessment.candidate.force_velocity_curve
    hill_reference = fitted if part is not fitted and isinstance(fitted, ForceVelocityParameters) else None
    vmax = envelope.velocity_abs_max
    e_lo, e_hi = envelope.eccentric_range
    asymptote = fitted.eccentric_asymptote if isinstance(fitted, ForceVelocityParameters) else None
    peak = assessment.peak_power

    with matplotlib.rc_context(RC):
        fig, axes = _new_figure(6.4, 6.6, rows=2, cols=1, sharex=True,
                                gridspec_kw={"height_ratios": [2.2, 1.0]})
        ax, axp = axes[0, 0], axes[1, 0]
        _fv_backdrop(ax, axp, envelope)
        labels = _fv_literature(ax, axp, rows, {r.id for r in band_rows}, vmax)
        curve_values = _fv_candidate(ax, axp, assessment, part, hill_reference, asymptote) if part is not None else []
        for p in assessment.points_of("force_velocity"):
            ax.plot(p.x, p.f, "o", ms=3.5, mfc="white", mec=POINTS, mew=0.9, zorder=7, label=p.label)
            xp, fp = np.asarray(p.x), np.asarray(p.f)
            conc = xp >= 0
            axp.plot(xp[conc], (xp * fp)[conc], "o", ms=3, mfc="white", mec=POINTS, mew=0.8, zorder=7)
            curve_values.append(fp)
        violations = _fv_decorate(ax, axp, assessment, labels, curve_values, asymptote)
        _legend_below(fig, [ax, axp], ncols=2)
        svg = _render(fig)

    status = assessment.score.group_status("force_velocity.band")
    alt = (f"Force-velocity plot of normalized force against normalized velocity from {-vmax:g} to {vmax:g} "
           f"VLo, with {len(rows)} literature curves of Table 2 on the concentric side, their band, and the "
           f"literature range of eccentric asymptotes {e_lo:g}–{e_hi:g} FLo; "
           + (f"the candidate's curve (band criterion: {status})" if part is not None else "no candidate curve")
           + ". Below: the power P = F·V"
           + (f", peaking at {peak.p_rel:.3f} FLo·VLo at {peak.v_rel:.3f} VLo." if peak else ".")
           + (" Outside the envelope: " + "; ".join(violations) + "." if violations else ""))
    return Figure("fig-force-velocity", "Figure 2. Force-velocity and power",
                  "Top: candidate (orange, red where outside the band) against the Table 2 Hill curves; "
                  "green: the literature's eccentric asymptotes. Bottom: power P = F·V with its peak.",
                  alt, svg)


__all__ = ["Figure", "force_length_figure", "force_velocity_figure", "RC"]
