"""Section 5's per-trial extraction diagnostics: small multiples with the windows used, and a table.

One figure per bench file: a panel per trial showing the recorded signal the point was taken from
(force for isometric holds, length for releases and ramps) with the window shaded and the value
drawn over it. The table lists every extracted point with its window, noise and drift.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.domain.assessment import Assessment
from actuator_design.formatting import activation_text, fmt
from actuator_design.report.content import Table
from actuator_design.report.figures import RC, Figure, _new_figure, _render

COLUMNS = 5
WINDOW = "#fdd49e"
TRACE = "#2b2b2b"
VALUE = "#d95f02"
PASSIVE = "#8c8c8c"


def _panel(ax, trace, point) -> None:
    t = np.asarray(trace.time_s)
    t0, t1 = trace.window_s
    ax.axvspan(t0, t1, color=WINDOW, lw=0, zorder=0)
    if trace.protocol == "isometric":
        ax.plot(t, trace.force_n, color=PASSIVE if point.role == "passive" else TRACE, lw=0.7)
        ax.plot([t0, t1], [point.total_force_n if point.total_force_n is not None else point.force_n] * 2,
                color=VALUE, lw=1.4)
        value = f"{point.force_n:.4g} N" + (" passive" if point.role == "passive" else "")
        ax.set_ylabel("N", fontsize=6, labelpad=1)
    else:
        ax.plot(t, trace.length_mm, color=TRACE, lw=0.7)
        inside = (t >= t0) & (t <= t1)
        if inside.sum() >= 2:
            mid = 0.5 * (t0 + t1)
            level = float(np.interp(mid, t, trace.length_mm))
            slope = -point.velocity_m_s * 1e3
            ax.plot([t0, t1], [level + slope * (t0 - mid), level + slope * (t1 - mid)], color=VALUE, lw=1.4)
        value = f"{point.velocity_m_s * 1e3:.4g} mm/s @ {point.force_n:.4g} N"
        ax.set_ylabel("mm", fontsize=6, labelpad=1)
    ax.set_title(f"trial {point.trial}: {value}", fontsize=6.2, pad=2)
    ax.tick_params(labelsize=5.5, length=2, pad=1)


def extraction_figures(assessment: Assessment) -> tuple[Figure, ...]:
    """Small multiples of the trials the points were extracted from, one figure per file.

    Returns
    -------
    tuple of Figure
        Empty when the inputs held no raw time series.
    """
    import matplotlib

    if not assessment.traces:
        return ()
    files: dict[str, list] = {}
    for trace in assessment.traces:
        files.setdefault(trace.source, []).append(trace)
    figures = []
    for number, (source, traces) in enumerate(files.items(), start=1):
        rows = math.ceil(len(traces) / COLUMNS)
        with matplotlib.rc_context(RC):
            height = 0.35 + 1.05 * rows
            # A fixed grid: constrained layout costs seconds on 20 panels and gains nothing here.
            fig, axes = _new_figure(6.4, height, rows=rows, cols=COLUMNS, layout=None)
            fig.subplots_adjust(left=0.06, right=0.995, top=1 - 0.22 / height, bottom=0.36 / height,
                                wspace=0.42, hspace=0.55)
            for i, ax in enumerate(axes.flat):
                if i >= len(traces):
                    ax.set_axis_off()
                    continue
                trace = traces[i]
                _panel(ax, trace, assessment.extraction[trace.point])
            for ax in axes[-1]:
                if ax.axison:
                    ax.set_xlabel("time [s]", fontsize=6, labelpad=1)
            svg = _render(fig)
        protocols = sorted({t.protocol for t in traces})
        alt = (f"{len(traces)} small plots, one per trial of {source} ({', '.join(protocols)}): the recorded "
               "force (isometric holds) or length (releases, ramps) against time, the window each point was "
               "taken over shaded, and the extracted value drawn over it.")
        figures.append(Figure(f"fig-trials-{number}", f"Figure {2 + number}. Trials of {source}",
                              "Shaded: the steady window the point was taken over; orange: the extracted value "
                              "(plateau force, or the constant-velocity slope of a release). Grey traces: "
                              "passive holds, subtracted from the active force at the same length.", alt, svg))
    return tuple(figures)


def extraction_table(assessment: Assessment) -> Table | None:
    """The extracted points with trial, protocol, window and diagnostics (None without extraction)."""
    from pathlib import PurePath

    if not assessment.extraction:
        return None
    rows = []
    for p in assessment.extraction:
        d = p.diagnostics or {}
        rows.append((f"{PurePath(p.source).stem} #{p.trial}", f"{p.protocol}, {p.role}",
                     f"{p.window_s[0]:.3f}–{p.window_s[1]:.3f}", fmt(p.length_m * 1e3, 5), fmt(p.force_n, 4),
                     fmt(p.velocity_m_s * 1e3, 4), activation_text(p.activation, p.activation_unit),
                     f"{fmt(d.get('force_noise_n'), 2)} / {fmt(d.get('force_drift_n'), 2)}"))
    return Table("table-extraction", "Extracted points, with the window each was taken over",
                 ("File #trial", "Protocol", "Window [s]", "Length [mm]", "Force [N]", "Velocity [mm/s]",
                  "Activation", "Noise / drift [N]"), tuple(rows),
                 widths=(2.2, 1.5, 1.3, 1.0, 0.9, 1.0, 1.0, 1.1),
                 note="Force: active force, with the passive force at the same length subtracted where a passive "
                      "hold was recorded, or the pre-stimulus baseline of a twitch or tetanus (whose force is "
                      "its plateau, or its peak when it reaches none). Velocity: shortening positive.")


def evidence_table(assessment: Assessment) -> Table | None:
    """How each trial's protocol was decided (the evidence) and its warnings (None without extraction)."""
    from pathlib import PurePath

    if not assessment.extraction:
        return None
    rows = [(f"{PurePath(p.source).stem} #{p.trial}", p.protocol, p.evidence or p.detection,
             "; ".join(p.warnings) or "—") for p in assessment.extraction]
    return Table("table-evidence", "How each trial's protocol was decided", ("File #trial", "Protocol", "Evidence",
                                                                            "Warnings"),
                 tuple(rows), widths=(1.6, 1.1, 4.0, 3.0),
                 note="Evidence, in order of precedence: the protocol given or the rig profile; the recording's "
                      "protocol metadata (the DMC protocol array, a protocol field in the file's header); the "
                      "signals. Twitches and tetani give their peak, or their plateau when they reach one, minus "
                      "the pre-stimulus baseline.")


__all__ = ["evidence_table", "extraction_figures", "extraction_table"]
