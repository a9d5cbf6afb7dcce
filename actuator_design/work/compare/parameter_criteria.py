"""Parameter criteria: each bounded constant of the candidate against the envelope's [min, max].

Margin
------
The signed margin is the distance to the nearest bound as a fraction of the bound width
``max - min``: ``min(value - min, max - value) / (max - min)``; >= 0 inside, < 0 outside.

Printed precision (setting ``precision="printed"``, the default)
----------------------------------------------------------------
A bound printed as "28.2" is met at the precision it was printed to: the value is rounded half away
from zero to that many decimals before it is compared, and the margin is computed from the rounded
value. So k2 = 28.23 rounds to 28.2 and meets "k2 ≤ 28.2" with margin 0; 28.25 rounds to 28.3 and
fails. Rounding is done in decimal arithmetic on the shortest repr of the float, so 8.95 rounds to
9.0 (not to the binary neighbour 8.9499…). With ``precision="exact"`` the float is compared as is.
"""

from __future__ import annotations

from decimal import ROUND_HALF_UP, Decimal

from actuator_design.domain.candidate import FORCE_LENGTH, FORCE_VELOCITY
from actuator_design.domain.literature import FORCE_LENGTH_PARAMETERS, FORCE_VELOCITY_PARAMETERS
from actuator_design.domain.score import Criterion, quality

#: Scale of parameter margins in the ranking score (fraction of the bound width).
MARGIN_SCALE = 0.25


def _decimal(text: str) -> Decimal:
    return Decimal(str(text).strip().replace("−", "-"))


def round_printed(value: float, decimals: int) -> Decimal:
    """Round ``value`` half away from zero to ``decimals`` decimals, in decimal arithmetic."""
    return Decimal(repr(float(value))).quantize(Decimal(1).scaleb(-decimals), rounding=ROUND_HALF_UP)


def printed_thresholds(printed: tuple[str, str]) -> tuple[float, bool, float, bool]:
    """The set of floats that round into a printed bound, as thresholds.

    A value ``v`` rounds (half away from zero, at ``d`` decimals, ``q = 10**-d``) to at least ``lo``
    iff ``v > lo - q/2``, or ``v >= lo - q/2`` when that threshold is positive (a positive half
    rounds up); and to at most ``hi`` iff ``v < hi + q/2``, or ``<=`` when that threshold is negative.

    Returns
    -------
    lo_threshold, lo_inclusive, hi_threshold, hi_inclusive : float, bool, float, bool
    """
    lo, hi = (_decimal(t) for t in printed)
    q_lo = Decimal(1).scaleb(lo.as_tuple().exponent) / 2
    q_hi = Decimal(1).scaleb(hi.as_tuple().exponent) / 2
    t_lo, t_hi = lo - q_lo, hi + q_hi
    return float(t_lo), t_lo > 0, float(t_hi), t_hi < 0


def parameter_criterion(param: str, value: float, envelope, precision: str) -> Criterion:
    """Compare one constant with its envelope bound.

    Parameters
    ----------
    param : str
        ``k1`` … ``b_rel``.
    value : float
        The candidate's value.
    envelope : Envelope
        Supplies ``bounds``, ``printed_bounds`` and the equation number.
    precision : {"printed", "exact"}
        See the module docstring.

    Returns
    -------
    Criterion
        ``force_length.parameter.<param>`` or ``force_velocity.parameter.<param>``.
    """
    lo, hi = envelope.bounds[param]
    width = hi - lo
    printed = envelope.printed_bounds.get(param, (repr(lo), repr(hi)))
    if precision == "printed":
        d_lo, d_hi = envelope.bound_decimals(param)
        r_lo, r_hi = round_printed(value, d_lo), round_printed(value, d_hi)
        below = float(r_lo - _decimal(printed[0]))
        above = float(_decimal(printed[1]) - r_hi)
        passed = below >= 0 and above >= 0
        compared = float(r_lo if below < above else r_hi)
    else:
        below, above = value - lo, hi - value
        passed = lo <= value <= hi
        compared = value
    margin = min(below, above) / width if width > 0 else (0.0 if passed else -abs(min(below, above)))
    part = FORCE_LENGTH if param in FORCE_LENGTH_PARAMETERS else FORCE_VELOCITY
    eq = envelope.equations.get(param)
    where = f"eq {eq}" if eq else "derived bound"
    bound_text = f"{printed[0]} ≤ {param} ≤ {printed[1]}"
    if passed:
        how = "" if compared == value else f" (as {compared:g} at printed precision)"
        message = f"{param} = {value:g} meets {bound_text}{how}, margin {margin:.3g} of the width"
    else:
        side = "below the minimum" if below < above else "above the maximum"
        message = f"{param} = {value:g} is {side}: {bound_text} ({where}), margin {margin:.3g} of the width"
    return Criterion(
        name=f"{part}.parameter.{param}", passed=passed, value=value, bound=(lo, hi), margin=margin,
        where=where, message=message, part=part, unit="bound width",
        quality=quality(passed, margin, MARGIN_SCALE),
        details={"printed_bound": list(printed), "compared_value": compared, "precision": precision})


def linear_limit_parameter(param: str, envelope, finding: str) -> Criterion:
    """A force-velocity parameter criterion failed because the fit is Hill's linear limit.

    The constants ran off towards infinity: no value and no margin is reported, the message is the
    finding (``"Hill's law does not apply: ..."``).
    """
    eq = envelope.equations.get(param)
    lo, hi = envelope.bounds[param]
    printed = envelope.printed_bounds.get(param, (repr(lo), repr(hi)))
    return Criterion(name=f"{FORCE_VELOCITY}.parameter.{param}", passed=False, value=None, bound=(lo, hi),
                     margin=None, where=f"eq {eq}" if eq else "derived bound",
                     message=f"{param} fails {printed[0]} ≤ {param} ≤ {printed[1]}: {finding}", part=FORCE_VELOCITY,
                     unit="bound width", quality=0.0, details={"linear_limit": True})


def not_assessed_parameter(param: str, envelope, reason: str) -> Criterion:
    """A parameter criterion that could not be assessed (the candidate lacks the part)."""
    part = FORCE_LENGTH if param in FORCE_LENGTH_PARAMETERS else FORCE_VELOCITY
    eq = envelope.equations.get(param)
    return Criterion(name=f"{part}.parameter.{param}", passed=None, value=None,
                     bound=tuple(envelope.bounds[param]), margin=None,
                     where=f"eq {eq}" if eq else "derived bound",
                     message=f"{param}: not assessed ({reason})", part=part, unit="bound width")


def parameter_names(envelope, part: str) -> tuple[str, ...]:
    """The parameters of ``part`` the envelope bounds, in ``k1 … b_rel`` order."""
    names = FORCE_LENGTH_PARAMETERS if part == FORCE_LENGTH else FORCE_VELOCITY_PARAMETERS
    return tuple(p for p in names if p in envelope.bounds)
