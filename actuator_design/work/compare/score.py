"""Score a candidate against an envelope: parameter, band, eccentric and sanity criteria.

Which criteria apply
--------------------
- Force-length criteria apply when the envelope covers force-length (it bounds k1–k3 or has
  Table 1 rows); force-velocity and eccentric criteria when it covers force-velocity. An envelope
  derived from Table 1 rows only (``--rows t1-…``) therefore checks force-length alone.
- A part the candidate lacks yields its criteria as *not assessed*; the verdict is then at best
  ``incomplete``, never ``pass``.
- A parametric part with a ``valid_range`` (a fit: the measured lengths or velocities) has its
  band and sanity criteria judged only over that range's intersection with the operating range,
  with its coverage reported and the ``min_coverage`` rule of sampled curves; its parameter
  criteria judge the constants as before. Without a valid range it is judged on the whole range.
- Parameter bounds apply to parametric parts. A sampled curve has no eq (1)/(2) constants; it is
  judged by the band and sanity criteria (fit it with ``actuator-design fit`` to check eq 3 too).
- A candidate with measured force-velocity samples (``Candidate.force_velocity_samples``, bench
  data) has its force-velocity band, sanity and eccentric criteria judged on those samples, and
  its fitted Hill constants, if any, on eq (3d)-(3e); when Hill's law could not be fitted, the
  parameter criteria are *not assessed* (the bounds cannot be checked), not left out.

Criteria, in this order: ``force_length.parameter.k1|k2|k3``, ``force_length.band.excursion``
(``.coverage`` for samples and valid ranges), ``force_length.sanity.non_negative``, ``force_length.sanity.peak``,
``force_velocity.parameter.a_rel|b_rel``, ``force_velocity.band.excursion`` (``.coverage``),
``force_velocity.sanity.non_negative``, ``force_velocity.sanity.decreasing``,
``eccentric.rise`` (samples), ``eccentric.asymptote``. Verdict and the 0–100 ranking score are
defined in :mod:`actuator_design.domain.score`.
"""

from __future__ import annotations

from actuator_design.domain.candidate import (
    FORCE_LENGTH, FORCE_VELOCITY, Candidate, ForceLengthParameters, ForceVelocityParameters,
)
from actuator_design.domain.literature import FORCE_LENGTH_PARAMETERS, FORCE_VELOCITY_PARAMETERS
from actuator_design.domain.score import Criterion, Score
from actuator_design.work.compare import sanity
from actuator_design.work.compare.band_criteria import band_criteria
from actuator_design.work.compare.curves import force_length_on_range, force_velocity_on_range
from actuator_design.work.compare.eccentric import eccentric_criteria
from actuator_design.work.compare.parameter_criteria import (
    linear_limit_parameter, not_assessed_parameter, parameter_criterion, parameter_names,
)
from actuator_design.work.compare.settings import CompareSettings


def covers_force_length(envelope) -> bool:
    """True when the envelope bounds k1–k3 or has Table 1 rows."""
    return any(p in envelope.bounds for p in FORCE_LENGTH_PARAMETERS) or bool(envelope.force_length_rows)


def covers_force_velocity(envelope) -> bool:
    """True when the envelope bounds a_rel/b_rel or has Table 2 rows."""
    return any(p in envelope.bounds for p in FORCE_VELOCITY_PARAMETERS) or bool(envelope.force_velocity_rows)


def _missing(part: str, envelope, names: tuple[str, ...], extra: tuple[str, ...]) -> list[Criterion]:
    reason = f"the candidate has no {part.replace('_', '-')} part"
    out = [not_assessed_parameter(p, envelope, reason) for p in names]
    for suffix in extra:
        out.append(Criterion(f"{part}.{suffix}", None, None, None, None, None,
                             f"not assessed ({reason})", part))
    return out


def _force_length(candidate: Candidate, envelope, settings: CompareSettings, notes: list) -> list[Criterion]:
    names = parameter_names(envelope, FORCE_LENGTH)
    band = envelope.force_length_band
    part = candidate.force_length
    extra = (("band.excursion",) if band else ()) + ("sanity.non_negative", "sanity.peak")
    if part is None:
        return _missing(FORCE_LENGTH, envelope, names, extra)
    out = []
    if isinstance(part, ForceLengthParameters):
        out += [parameter_criterion(p, getattr(part, p), envelope, settings.precision) for p in names]
    elif names:
        notes.append("force-length: eq (3a)-(3c) bounds apply to eq (1) constants, not to sampled "
                     "curves; fit the samples (actuator-design fit) to check them")
    curve = force_length_on_range(part, envelope.length_range, band.x if band else None)
    if band:
        out += band_criteria(FORCE_LENGTH, curve, band, settings.tolerance, settings.min_coverage)
    out.append(sanity.non_negative(FORCE_LENGTH, curve, settings.tolerance))
    out.append(sanity.peak(part, curve, envelope.length_range, settings.peak_margin))
    return out


def _force_velocity(candidate: Candidate, envelope, settings: CompareSettings, notes: list) -> list[Criterion]:
    names = parameter_names(envelope, FORCE_VELOCITY)
    band = envelope.force_velocity_band
    part = candidate.force_velocity
    judged = candidate.force_velocity_curve
    extra = (("band.excursion",) if band else ()) + ("sanity.non_negative", "sanity.decreasing")
    if judged is None:
        return _missing(FORCE_VELOCITY, envelope, names, extra)
    out = []
    if isinstance(part, ForceVelocityParameters) and part.linear_limit:
        out += [linear_limit_parameter(p, envelope, part.linear_limit) for p in names]
    elif isinstance(part, ForceVelocityParameters):
        out += [parameter_criterion(p, getattr(part, p), envelope, settings.precision) for p in names]
    elif part is None:
        out += [not_assessed_parameter(p, envelope, "Hill's law (eq 2) was not fitted to the measured samples")
                for p in names]
    elif names:
        notes.append("force-velocity: eq (3d)-(3e) bounds apply to Hill constants, not to sampled "
                     "curves; fit the samples (actuator-design fit) to check them")
    if candidate.force_velocity_samples is not None:
        notes.append("force-velocity: band, sanity and eccentric criteria judged on the measured samples"
                     + (", eq (3d)-(3e) on the fitted Hill constants" if isinstance(part, ForceVelocityParameters)
                        else ""))
    curve = force_velocity_on_range(judged, envelope.velocity_abs_max, band.x if band else None)
    if band:
        out += band_criteria(FORCE_VELOCITY, curve, band, settings.tolerance, settings.min_coverage)
    out.append(sanity.non_negative(FORCE_VELOCITY, curve, settings.tolerance))
    out.append(sanity.decreasing(curve, settings.tolerance))
    return out


def _eccentric_part(candidate: Candidate):
    """The part the eccentric criteria judge: measured samples when they reach ``v < 0``, else the
    force-velocity part (whose stated asymptote, if any, applies), else the samples."""
    samples, part = candidate.force_velocity_samples, candidate.force_velocity
    if samples is not None and ((samples.x < 0).sum() >= 2 or part is None):
        return samples
    return part


def score_candidate(candidate: Candidate, envelope, settings: CompareSettings | None = None) -> Score:
    """Compare ``candidate`` with ``envelope``.

    Parameters
    ----------
    candidate : Candidate
    envelope : Envelope
        E.g. :func:`~actuator_design.domain.envelope.get_envelope` ``("klute2002")``.
    settings : CompareSettings, optional
        Precision rule and tolerances; the documented defaults when omitted.

    Returns
    -------
    Score
        Criteria in the order given in the module docstring, verdict and ranking score.
    """
    settings = settings or CompareSettings()
    notes: list[str] = []
    criteria: list[Criterion] = []
    if covers_force_length(envelope):
        criteria += _force_length(candidate, envelope, settings, notes)
    if covers_force_velocity(envelope):
        criteria += _force_velocity(candidate, envelope, settings, notes)
        criteria += eccentric_criteria(_eccentric_part(candidate), settings.eccentric_bounds(envelope),
                                       settings.tolerance)
    return Score(candidate=candidate.name, envelope=envelope.name, criteria=tuple(criteria),
                 settings=settings.to_dict(), notes=tuple(notes), sources=candidate.sources)


__all__ = ["score_candidate", "covers_force_length", "covers_force_velocity"]
