"""Quick-look plots for the results' ``plot(ax=None)`` methods: data, fitted curve, literature band.

Matplotlib is imported only when a plot is drawn. The design reports have their own, fuller figures;
these are for a notebook: one Axes, normalized axes (L/Lo or V/VLo against F/FLo), the envelope's
band shaded, the curve dashed outside the range it rests on.
"""

from __future__ import annotations

import numpy as np

from actuator_design.models import eccentric_force, force_length, hill_force_normalized


def axes(ax=None):
    """``ax``, or the Axes of a new figure."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6, 4), layout="constrained")[1]


def draw_band(ax, band, label: str = "literature band"):
    """Shade a :class:`~actuator_design.domain.band.CurveBand` (skipping where no row is valid)."""
    if band is None:
        return
    ok = np.isfinite(band.lower) & np.isfinite(band.upper)
    ax.fill_between(band.x[ok], band.lower[ok], band.upper[ok], color="0.8", alpha=0.7, label=label, lw=0)


def _split(ax, x, y, valid, label: str) -> None:
    """Draw ``y(x)`` solid inside ``valid`` and dashed outside it."""
    if valid is None:
        ax.plot(x, y, "C0-", lw=2, label=label)
        return
    inside = (x >= valid[0]) & (x <= valid[1])
    ax.plot(np.where(inside, x, np.nan), y, "C0-", lw=2, label=label)
    ax.plot(np.where(inside, np.nan, x), y, "C0--", lw=1, label=f"{label} (extrapolated)")


def force_length_axes(ax, *, k=None, valid=None, points=None, band=None, label="fit, eq (1)"):
    """Force-length: ``points`` ``(l, f)``, eq (1) with constants ``k`` and the ``band``."""
    ax = axes(ax)
    draw_band(ax, band)
    if k is not None and all(np.isfinite(k)):
        x = np.linspace(0.6, 1.35, 300)
        _split(ax, x, force_length(x, *k), valid, label)
    if points is not None and len(points[0]):
        ax.plot(points[0], points[1], "k.", ms=4, label="data")
    ax.set_xlabel("L/Lo")
    ax.set_ylabel("F/FLo")
    ax.set_title("Force-length")
    ax.legend(loc="best", fontsize="small")
    return ax


def force_velocity_axes(ax, *, hill=None, eccentric=None, valid=None, points=None, samples=None, band=None,
                        label="fit, Hill eq (2)"):
    """Force-velocity: ``points`` and measured ``samples`` ``(v, f)``, Hill's law ``hill = (a_rel,
    b_rel)`` with its eccentric branch (``eccentric``: asymptote) and the ``band``."""
    ax = axes(ax)
    draw_band(ax, band)
    if hill is not None and all(np.isfinite(hill)) and hill[0] > 0 and hill[1] > 0:
        v = np.linspace(0.0, 1.0, 200)
        _split(ax, v, hill_force_normalized(v, *hill), valid, label)
        if eccentric is not None:
            ve = np.linspace(-1.0, 0.0, 100)
            ax.plot(ve, eccentric_force(ve, hill[0], hill[1], eccentric), "C0:", lw=1.5, label="eccentric branch")
    if samples is not None:
        ax.plot(samples.x, samples.f, "C1o-", ms=4, lw=1, label="measured (scored)")
    if points is not None and len(points[0]):
        ax.plot(points[0], points[1], "k.", ms=4, label="data")
    ax.set_xlabel("V/VLo (shortening positive)")
    ax.set_ylabel("F/F0")
    ax.set_title("Force-velocity")
    ax.legend(loc="upper right", fontsize="small")
    return ax


def _fit_points(report, part):
    """The active points of ``report`` at its maximal activation level (within 5 %), normalized for
    ``part`` (None when that part is not fitted)."""
    top = report.maximal_activation
    active = [p for p in report.points or () if p.role == "active"
              and (top is None or p.activation is None or abs(p.activation - top) <= 0.05 * abs(top))]
    fl, fv = report.force_length, report.force_velocity
    if part == "force_length":
        iso = [p for p in active if p.protocol == "isometric"]
        return None if fl is None else ([p.length_m / fl.lo_m for p in iso], [p.force_n / fl.f0_n for p in iso])
    if fv is None:
        return None
    moving = [p for p in active if p.protocol != "isometric"]
    v_ref = fv.v_lo_m_s if fv.v_lo_m_s is not None else fv.refined.v0_m_s
    return [p.velocity_m_s / v_ref for p in moving], [p.force_n / fv.refined.f0_n for p in moving]


def plot_fit(report, ax=None, *, part=None, envelope=None):
    """:meth:`FitReport.plot <actuator_design.domain.fit_result.FitReport.plot>`: one part's fit, data, band."""
    from actuator_design.domain.envelope import get_envelope

    envelope = envelope or get_envelope("klute2002")
    part = part or ("force_length" if report.force_length is not None else "force_velocity")
    fl, fv = report.force_length, report.force_velocity
    if part == "force_length":
        return force_length_axes(ax, k=None if fl is None else (fl.k1, fl.k2, fl.k3),
                                 valid=None if fl is None else fl.length_range, points=_fit_points(report, part),
                                 band=envelope.force_length_band)
    return force_velocity_axes(
        ax, hill=None if fv is None else (fv.a_rel, fv.b_rel),
        eccentric=None if fv is None or fv.eccentric is None else fv.eccentric.asymptote,
        valid=None if fv is None else fv.velocity_range, points=_fit_points(report, part),
        samples=report.force_velocity_samples, band=envelope.force_velocity_band)


__all__ = ["axes", "draw_band", "force_length_axes", "force_velocity_axes", "plot_fit"]
