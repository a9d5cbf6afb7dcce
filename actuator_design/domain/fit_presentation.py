"""What a :class:`~actuator_design.domain.fit_result.FitReport` shows: the tables ``fit`` prints,
``report()`` returns and ``_repr_html_()`` renders (see :mod:`actuator_design.domain.presentation`)."""

from __future__ import annotations

from actuator_design.domain.presentation import Line, Table
from actuator_design.formatting import activation_text, fmt


def _level(fit: dict, unit: str | None) -> str:
    return "" if fit.get("activation") is None else f" at activation {activation_text(fit['activation'], unit)}"


def _extras(fit: dict) -> list[Line]:
    out = []
    if fit["active_bounds"]:
        active = ", ".join(f"{b['param']} {b['side']} {fmt(b['bound'])}" for b in fit["active_bounds"])
        out.append(Line(f"active bounds: {active}"))
    if fit["ci95"]:
        out.append(Line("95% intervals: " + ", ".join(f"{p} [{fmt(lo)}, {fmt(hi)}]"
                                                     for p, (lo, hi) in fit["ci95"].items())))
    out.extend(Line(w, "warning") for w in fit["warnings"])
    out.extend(Line(f"finding: {f}", "fail") for f in fit.get("findings") or ())
    out.extend(Line(f"note: {n}", "note") for n in fit["notes"])
    return out


def _levels_line(levels: list, unit: str | None) -> str:
    """``Activation levels (3): 200 kPa (force-length n 5; force-velocity not fitted), ...``."""
    parts = []
    for level in levels:
        fits = [f"{name} n {level[key]['n']}" if level[key] is not None else f"{name} not fitted"
                for key, name in (("force_length", "force-length"), ("force_velocity", "force-velocity"))]
        parts.append(f"{activation_text(level['activation'], unit)} ({'; '.join(fits)})")
    return f"Activation levels ({len(levels)}): " + ", ".join(parts)


def _force_length(fl: dict, unit) -> list:
    table = Table("Force-length, eq (1)" + _level(fl, unit),
                  ("k1", "k2", "k3", "Lo [mm]", "FLo [N]", "RMS [N]", "R²", "n", "status"),
                  ((fmt(fl["k1"]), fmt(fl["k2"]), fmt(fl["k3"]), f"{fmt(fl['lo_mm'])} ({fl['lo_source']})",
                    f"{fmt(fl['f0_n'])} ({fl['f0_source']})", fmt(fl["rms_n"]), fmt(fl["r2"], 6), str(fl["n"]),
                    fl["status"]),))
    return [table, *_extras(fl)]


def _force_velocity(fv: dict, unit) -> list:
    rows = tuple((name, fmt(fv[name]["a_rel"]), fmt(fv[name]["b_rel"]), fmt(fv[name]["f0_n"]),
                  fmt(fv[name]["v0_mm_s"]), fmt(fv[name]["b_mm_s"]), fmt(fv[name]["rms_n"]))
                 for name in ("algebraic", "refined"))
    out = [Table("Force-velocity, Hill eq (2)" + _level(fv, unit),
                 ("solution", "a_rel", "b_rel", "F0 [N]", "V0 [mm/s]", "b [mm/s]", "RMS [N]"), rows),
           Line(f"R² {fmt(fv['r2'], 6)}, n {fv['n']}, b_rel against "
                f"{'the given VLo' if fv['b_rel_reference'] == 'v_lo' else 'V0 (equals a_rel by construction)'}")]
    if fv["eccentric"] is not None:
        e = fv["eccentric"]
        out.append(Line(f"Eccentric asymptote {fmt(e['asymptote'])} F0 (95% {fmt(e['ci95'][0])}–"
                        f"{fmt(e['ci95'][1])}, n {e['n']}, slope ratio {fmt(e['slope_ratio'])} held fixed)"))
    return out + _extras(fv)


def normalization_lines(normalization: dict | None) -> tuple[str, ...]:
    """The fit's normalization rule as short lines (none when the fit states none)."""
    if not normalization:
        return ()
    f0 = "" if normalization.get("f0_n") is None else f" = {fmt(normalization['f0_n'])} N"
    v_lo = ("VLo not determined" if normalization.get("v_lo_mm_s") is None
            else f"VLo = {fmt(normalization['v_lo_mm_s'])} mm/s ({normalization['v_lo_source']})")
    force = normalization["force"]
    quantity = (f"{force} force, as in the force-length fit" if force in ("active", "total")
                else "forces as in the table")
    return ("Normalization: each force-velocity point divided by FL at its own length (eq 2), from the "
            "force-length fit at its level",
            f"F0 = FLo{f0} ({quantity}); {v_lo}",
            f"Passive force: {normalization['passive_subtraction']}")


def fit_items(report) -> tuple:
    """The presentation items of a fit report (tables per law, levels, notes, points)."""
    doc = report.to_dict()
    fl, fv = doc["force_length"], doc["force_velocity"]
    unit = None if doc["activation"] is None else doc["activation"]["unit"]
    items: list = []
    if fl is not None:
        items += _force_length(fl, unit)
    if fv is not None:
        items += _force_velocity(fv, unit)
    if doc["activation"] is not None:
        items.append(Line(_levels_line(doc["activation"]["levels"], unit)))
    items.extend(Line(text) for text in normalization_lines(doc.get("normalization")))
    items.extend(Line(f"note: {n}", "note") for n in doc["notes"])
    if doc.get("points") is not None:
        items.append(Line(f"{len(doc['points'])} extracted points fitted (listed with --json or in -o FIT.json)"))
    return tuple(items)


def _frame_values(fit) -> dict:
    """Parameter -> (value, unit) of one fit (empty for None)."""
    from actuator_design.domain.fit_result import ForceLengthFit

    if fit is None:
        return {}
    if isinstance(fit, ForceLengthFit):
        return {"k1": (fit.k1, ""), "k2": (fit.k2, ""), "k3": (fit.k3, ""), "lo": (fit.lo_m, "m"),
                "f_lo": (fit.f0_n, "N"), "rms": (fit.quality.rms_n, "N"), "n": (fit.quality.n, "")}
    r = fit.refined
    return {"a_rel": (r.a_rel, ""), "b_rel": (r.b_rel, ""), "f0": (r.f0_n, "N"), "v0": (r.v0_m_s, "m/s"),
            "v_lo": (fit.v_lo_m_s, "m/s"), "rms": (fit.quality.rms_n, "N"), "n": (fit.quality.n, "")}


def fit_frame(report):
    """A tidy DataFrame of a fit report: one row per activation level, law and parameter (SI units)."""
    import math

    import pandas as pd

    from actuator_design.domain.fit_result import LevelFit

    levels = report.levels or (LevelFit(math.nan, report.force_length, report.force_velocity),)
    rows = []
    for level in levels:
        for fit, law in ((level.force_length, "force_length"), (level.force_velocity, "force_velocity")):
            for name, (value, unit) in _frame_values(fit).items():
                rows.append({"activation": None if math.isnan(level.activation) else level.activation,
                             "activation_unit": report.activation_unit, "law": law, "parameter": name,
                             "value": value, "unit": unit})
    return pd.DataFrame(rows, columns=["activation", "activation_unit", "law", "parameter", "value", "unit"])


__all__ = ["fit_frame", "fit_items"]
