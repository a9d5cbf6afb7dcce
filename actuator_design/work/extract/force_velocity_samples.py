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
- ``f = F / F0`` with ``F0`` the isometric force held just before each release at the release
  length (the point's diagnostic ``isometric_force_n``; their mean over the releases). It is read
  by the same load cell as the release force, so the load-cell offset and the passive force are
  counted alike in both; the curve starts at the isometric point ``(v, f) = (0, 1)``.
- ``v = V / VLo`` with VLo the *unloaded* shortening velocity, extrapolated from the data: the
  straight line through the two fastest releases (in ``(V, F)``), continued to ``F = 0``. This is
  the definition of VLo in eq (2) (maximal shortening velocity at Lo), estimated where the data
  end; it needs no model, so it does not favour curves of any shape. It is trusted only when the
  fastest release kept at most ``MAX_FASTEST_FORCE`` of F0 (the extrapolation then covers at most
  that fraction of the force axis); otherwise VLo is not determined and the samples are not built.
  A VLo stated by the experimenter (``v_lo``) replaces the estimate.
- Isotonic points are taken over a short window at the window's mean length, which for a fast
  release lies below the release length (a McKibben's force falls as it shortens, so such a point
  reads low against F0 at the release length). The points are kept as measured and the lengths
  they span are stated in the notes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.domain.candidate import FORCE_VELOCITY, SampledCurve

#: Largest F/F0 of the fastest release for which VLo is extrapolated from the data.
MAX_FASTEST_FORCE = 0.3


@dataclass(frozen=True)
class ForceVelocitySamples:
    """Normalized measured force-velocity samples of one actuator and how they were normalized.

    Attributes
    ----------
    curve : SampledCurve or None
        ``(v, f)`` samples, the isometric point ``(0, 1)`` first; None when VLo is not determined.
    f0_n : float
        F0 [N], the mean isometric force held before the releases.
    v_lo_m_s : float or None
        VLo [m/s] used.
    v_lo_method : str
        ``"extrapolated to F = 0 from the two fastest releases"`` or ``"given"``.
    notes : tuple of str
        Why the samples were not built, and points taken far from the release length.
    """

    curve: SampledCurve | None
    f0_n: float
    v_lo_m_s: float | None
    v_lo_method: str
    notes: tuple[str, ...] = ()


def unloaded_velocity(velocity, force) -> float | None:
    """VLo [m/s]: the line through the two fastest points ``(V, F)`` continued to ``F = 0``.

    Parameters
    ----------
    velocity, force : array_like
        Shortening velocities [m/s] (> 0) and forces [N] of the releases.

    Returns
    -------
    float or None
        None when fewer than two points or when force does not fall between them.
    """
    v = np.asarray(velocity, dtype=float)
    f = np.asarray(force, dtype=float)
    if v.size < 2:
        return None
    fast = np.argsort(v)[-2:]
    (v1, v2), (f1, f2) = v[fast], f[fast]
    if not (v2 > v1 and f2 < f1):
        return None
    return float(v2 + f2 * (v2 - v1) / (f1 - f2))


def force_velocity_samples(points, v_lo: float | None = None, source: str | None = None) -> ForceVelocitySamples | None:
    """The measured concentric force-velocity samples of the isotonic points (rules in the module doc).

    Parameters
    ----------
    points : sequence of BenchPoint
        Extracted points; only active isotonic points with a velocity above 0 and a recorded hold
        force (``diagnostics["isometric_force_n"]``) are used, at the highest activation present.
    v_lo : float, optional
        VLo [m/s] stated by the experimenter.
    source : str, optional
        Named on the sampled curve.

    Returns
    -------
    ForceVelocitySamples or None
        None when there are no such points.
    """
    releases = [p for p in points if p.protocol == "isotonic" and p.role == "active" and p.velocity_m_s > 0
                and (p.diagnostics or {}).get("isometric_force_n") is not None]
    if releases and all(p.activation is not None for p in releases):
        top = max(p.activation for p in releases)
        releases = [p for p in releases if p.activation >= 0.99 * top]
    if not releases:
        return None
    releases.sort(key=lambda p: p.velocity_m_s)
    velocity = np.array([p.velocity_m_s for p in releases])
    force = np.array([p.force_n for p in releases])
    f0 = float(np.mean([p.diagnostics["isometric_force_n"] for p in releases]))
    lengths = [p.length_m * 1e3 for p in releases]
    notes = [f"force-velocity samples: {len(releases)} releases, taken at {min(lengths):.1f}–"
             f"{max(lengths):.1f} mm, F0 = {f0:.4g} N (force held before the releases)"]
    if v_lo is not None:
        vlo, method = float(v_lo), "given"
    else:
        method = "extrapolated to F = 0 from the two fastest releases"
        vlo = unloaded_velocity(velocity, force)
        fastest = float(force[-1] / f0)
        if vlo is None or fastest > MAX_FASTEST_FORCE:
            why = ("force does not fall between the two fastest releases" if vlo is None else
                   f"the fastest release kept {fastest:.2f} F0 (> {MAX_FASTEST_FORCE:g})")
            notes.append(f"force-velocity samples not built: VLo cannot be extrapolated ({why}); "
                         "add releases against lighter loads or state VLo")
            return ForceVelocitySamples(None, f0, None, method, tuple(notes))
    notes.append(f"force-velocity samples: VLo = {vlo * 1e3:.4g} mm/s ({method}); the band and sanity "
                 "criteria judge these measured samples")
    x = np.concatenate([[0.0], velocity / vlo])
    f = np.concatenate([[1.0], force / f0])
    keep = np.concatenate([[True], np.diff(x) > 0])
    curve = SampledCurve(FORCE_VELOCITY, x[keep], f[keep], source=source,
                         scales={"f0_n": f0, "v0_mm_s": vlo * 1e3})
    return ForceVelocitySamples(curve, f0, vlo, method, tuple(notes))


__all__ = ["ForceVelocitySamples", "force_velocity_samples", "unloaded_velocity", "MAX_FASTEST_FORCE"]
