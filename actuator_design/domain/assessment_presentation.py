"""What an :class:`~actuator_design.domain.assessment.Assessment` shows: the summary ``report`` prints
(verdict, score, key findings), then the fit's tables and the score's criteria."""

from __future__ import annotations

from actuator_design.domain.presentation import Line


def summary_items(assessment) -> tuple:
    """The lines ``actuator-design report`` prints: candidate, verdict, score and the key findings."""
    items = [Line(f"{assessment.candidate.name}: {assessment.verdict.upper()} "
                  f"(score {assessment.score.score:g} / 100)", assessment.verdict)]
    items += [Line(f"  - {f.status}: {f.text}", f.status if f.status != "pass" else None)
              for f in assessment.findings]
    return tuple(items)


def assessment_items(assessment) -> tuple:
    """The whole presentation: title, summary, the fit (when there is one) and every criterion."""
    items = [Line(assessment.title), *summary_items(assessment)]
    if assessment.fit is not None:
        items += assessment.fit.presentation()
    items += assessment.score.presentation()
    items += [Line(f"note: {n}", "note") for n in assessment.notes if n not in assessment.score.notes]
    return tuple(items)


def plot_assessment(assessment, ax=None, part: str = "force_length"):
    """The candidate's curve for ``part`` with its measured points and the envelope's band."""
    import numpy as np

    from actuator_design.domain import plotting
    from actuator_design.domain.candidate import SampledCurve

    points = [(p.x, p.f) for p in assessment.points_of(part)]
    xy = (np.concatenate([p[0] for p in points]), np.concatenate([p[1] for p in points])) if points else None
    envelope = assessment.envelope
    if part == "force_length":
        curve = assessment.candidate.force_length
        ax = plotting.force_length_axes(
            ax, k=None if curve is None or isinstance(curve, SampledCurve) else (curve.k1, curve.k2, curve.k3),
            valid=getattr(curve, "valid_range", None), points=xy, band=envelope.force_length_band)
    else:
        curve = assessment.candidate.force_velocity
        hill = None if curve is None or isinstance(curve, SampledCurve) else (curve.a_rel, curve.b_rel)
        ax = plotting.force_velocity_axes(
            ax, hill=hill, eccentric=getattr(curve, "eccentric_asymptote", None),
            valid=getattr(curve, "valid_range", None), points=xy,
            samples=assessment.candidate.force_velocity_samples, band=envelope.force_velocity_band)
    if isinstance(curve, SampledCurve):
        ax.plot(curve.x, curve.f, "C0-", lw=2, label="candidate (samples)")
    ax.set_title(f"{assessment.candidate.name}: {assessment.verdict.upper()} {assessment.score.score:.1f}/100")
    return ax


__all__ = ["assessment_items", "plot_assessment", "summary_items"]
