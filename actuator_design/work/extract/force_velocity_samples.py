"""Measured force-velocity points as a sampled curve, normalized the same way for every actuator.

Why samples and not only the Hill fit
-------------------------------------
Hill's law (Klute et al. 2002, eq 2) is convex. An actuator need not be: a fixed-orifice damper adds
``c_q v|v|`` (concave), a linear supply-line resistance a straight line. Fitting eq (2) to such data
either fails or returns constants that describe the fit, not the actuator, and scoring only what
fits would judge two actuators by different rules. The band and sanity criteria are therefore judged
on the *measured* points of every bench candidate, while the fitted constants (when the fit
converges) still face the eq (3d)-(3e) bounds.

Normalization (documented in data/README.md)
--------------------------------------------
One rule with the Hill fit (:mod:`actuator_design.work.fitting.normalization`):

- ``f = F / FL(L)``: each release's force divided by FL at the release's own length, from the
  force-length fit at the releases' activation level (eq 2 uses FL, the isometric force at the
  instantaneous length). The raw force stays on the point (``force_n``), FL(L) and ``f`` are added
  to its diagnostics (``fl_at_length_n``, ``force_over_fl``). F0 = FLo of that fit, the same quantity
  (active or total force) as the force-length points; the curve starts at ``(v, f) = (0, 1)``.
- ``v = V / VLo`` with VLo the V0 of the Hill fit at the maximal level (its linear limit's V0 when
  the data are concave), unless a target VLo (``v_lo``) is given: then every actuator is judged
  against that same target, and the velocities it does not reach are not assessed.
- Isotonic points are taken over a short window at the window's mean length, the length FL is
  evaluated at.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from actuator_design.domain.candidate import FORCE_VELOCITY, SampledCurve


@dataclass(frozen=True)
class ForceVelocitySamples:
    """Normalized measured force-velocity samples of one actuator and how they were normalized.

    Attributes
    ----------
    curve : SampledCurve or None
        ``(v, f)`` samples, the isometric point ``(0, 1)`` first; None when FL or VLo is unknown.
    f0_n : float or None
        F0 [N]: FLo of the force-length fit the releases were normalized by.
    v_lo_m_s : float or None
        VLo [m/s] used.
    v_lo_method : str
        ``"fitted Hill V0"`` or ``"given target"``.
    points : tuple of BenchPoint
        The releases, each with ``fl_at_length_n`` and ``force_over_fl`` in its diagnostics.
    notes : tuple of str
        How the samples were normalized, or why they were not built.
    """

    curve: SampledCurve | None
    f0_n: float | None
    v_lo_m_s: float | None
    v_lo_method: str
    points: tuple = ()
    notes: tuple[str, ...] = ()


def _releases(points) -> list:
    """Active isotonic points with a velocity above 0, at the highest activation present, slowest first."""
    releases = [p for p in points if p.protocol == "isotonic" and p.role == "active" and p.velocity_m_s > 0]
    if releases and all(p.activation is not None for p in releases):
        top = max(p.activation for p in releases)
        releases = [p for p in releases if p.activation >= 0.99 * top]
    return sorted(releases, key=lambda p: p.velocity_m_s)


def _level_fit(fit, releases):
    """The force-length fit of the level nearest the releases' activation (the maximal one without levels)."""
    activations = [p.activation for p in releases if p.activation is not None]
    levels = [lv for lv in fit.levels if lv.force_length is not None]
    if not levels or not activations:
        return fit.force_length
    target = float(np.median(activations))
    return min(levels, key=lambda lv: abs(lv.activation - target)).force_length


def force_quantity(points) -> str:
    """``"active"`` when every active isometric point had its passive force subtracted, else ``"total"``."""
    holds = [p for p in points if p.protocol == "isometric" and p.role == "active"]
    return "active" if holds and all(p.passive_force_n is not None for p in holds) else "total"


def _velocity_scale(fit, v_lo):
    """``(VLo, method)``: the target when given, else the maximal-level Hill V0 (None when not fitted)."""
    if v_lo is not None:
        return float(v_lo), "given target"
    fv = fit.force_velocity
    v0 = None if fv is None else fv.refined.v0_m_s
    return (float(v0), "fitted Hill V0") if v0 is not None and np.isfinite(v0) and v0 > 0 else (None, "fitted Hill V0")


def force_velocity_samples(points, fit, v_lo: float | None = None, source: str | None = None
                           ) -> ForceVelocitySamples | None:
    """The measured concentric force-velocity samples of the isotonic points (rules in the module doc).

    Parameters
    ----------
    points : sequence of BenchPoint
        Extracted points; active isotonic points with a velocity above 0 at the highest activation
        present are used.
    fit : FitReport
        The fit of the same points: the force-length fit of the releases' level gives FL(L), the
        maximal-level Hill fit V0.
    v_lo : float, optional
        A target VLo [m/s], replacing the fitted V0.
    source : str, optional
        Named on the sampled curve.

    Returns
    -------
    ForceVelocitySamples or None
        None when there are no releases.
    """
    from actuator_design.work.fitting.normalization import RULE, fl_at_length

    releases = _releases(points)
    if not releases:
        return None
    fl = _level_fit(fit, releases)
    vlo, method = _velocity_scale(fit, v_lo)
    lengths = [p.length_m * 1e3 for p in releases]
    every = sum(p.protocol == "isotonic" and p.role == "active" and p.velocity_m_s > 0 for p in points)
    level = "" if every == len(releases) else f" at the highest activation (of {every})"
    notes = [f"force-velocity samples: {len(releases)} releases{level} taken at {min(lengths):.1f}–"
             f"{max(lengths):.1f} mm"]
    if fl is None or vlo is None:
        why = ("no force-length fit at the releases' level, so FL at their lengths is unknown" if fl is None
               else "Hill's law was not fitted, so V0 is unknown; state a target VLo")
        notes.append(f"force-velocity samples not built: {why}")
        return ForceVelocitySamples(None, None if fl is None else fl.f0_n, vlo, method, tuple(releases), tuple(notes))
    length = np.array([p.length_m for p in releases])
    fl_n = fl_at_length(fl, length)
    annotated = tuple(replace(p, diagnostics={**(p.diagnostics or {}), "fl_at_length_n": _num(q),
                                              "force_over_fl": _num(p.force_n / q)})
                      for p, q in zip(releases, fl_n))
    kept = np.isfinite(fl_n)
    if not kept.all():
        notes.append(f"force-velocity samples: {int((~kept).sum())} releases left out: the force-length fit "
                     "does not rest on data at their length")
    quantity = force_quantity(points)
    notes.append(f"force-velocity samples: {RULE}; F0 = FLo = {fl.f0_n:.4g} N ({quantity} force), "
                 f"FL(L) = {np.nanmin(fl_n[kept], initial=np.inf) / fl.f0_n:.3g}–"
                 f"{np.nanmax(fl_n[kept], initial=-np.inf) / fl.f0_n:.3g} FLo; VLo = {vlo * 1e3:.4g} mm/s "
                 f"({method}); the band and sanity criteria judge these measured samples")
    velocity = np.array([p.velocity_m_s for p in releases])[kept]
    x = np.concatenate([[0.0], velocity / vlo])
    f = np.concatenate([[1.0], np.array([p.force_n for p in releases])[kept] / fl_n[kept]])
    keep = np.concatenate([[True], np.diff(x) > 0])
    curve = SampledCurve(FORCE_VELOCITY, x[keep], f[keep], source=source,
                         scales={"f0_n": fl.f0_n, "v0_mm_s": vlo * 1e3})
    return ForceVelocitySamples(curve, fl.f0_n, vlo, method, annotated, tuple(notes))


def _num(value) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None


__all__ = ["ForceVelocitySamples", "force_quantity", "force_velocity_samples"]
