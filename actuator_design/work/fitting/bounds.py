"""Parameter bounds for the fits: none, a named envelope (eq 3) or an explicit ``{param: (lo, hi)}``.

The dimensionless parameters are those of Klute et al. (2002): ``k1, k2, k3`` of eq (1) and
``a_rel = a/FLo``, ``b_rel = b/VLo`` of eq (2). A named envelope contributes its eq (3) box
(erratum applied, see :mod:`actuator_design.domain.envelope`); each fit uses the keys it owns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from actuator_design.errors import ValidationError

FORCE_LENGTH_PARAMS = ("k1", "k2", "k3")
FORCE_VELOCITY_PARAMS = ("a_rel", "b_rel")
ALL_PARAMS = FORCE_LENGTH_PARAMS + FORCE_VELOCITY_PARAMS


@dataclass(frozen=True)
class ResolvedBounds:
    """Bounds a fit must honour.

    Attributes
    ----------
    name : str or None
        Envelope name (``"klute2002"``), ``"custom"`` for an explicit mapping, None for no bounds.
    limits : dict
        ``{param: (lo, hi)}`` [dimensionless]; an open side is ``-inf``/``inf``. Only the
        parameters of the fit in question.
    """

    name: str | None
    limits: dict

    def describe(self) -> str:
        """One-line description naming every bound, for error messages."""
        if not self.limits:
            return "no bounds"
        parts = [f"{p} in [{lo:g}, {hi:g}]" for p, (lo, hi) in self.limits.items()]
        label = f"bounds '{self.name}'" if self.name and self.name != "custom" else "bounds"
        return f"{label} ({', '.join(parts)})"

    def to_dict(self) -> dict | None:
        """``{"name": ..., "bounds": {param: [lo, hi]}}`` with None for an open side, or None."""
        if self.name is None and not self.limits:
            return None
        return {"name": self.name,
                "bounds": {p: [_json_side(lo), _json_side(hi)] for p, (lo, hi) in self.limits.items()}}


def _json_side(value: float) -> float | None:
    return None if math.isinf(value) else float(value)


def _side(value, param: str, default: float) -> float:
    if value is None:
        return default
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValidationError(f"bound of {param} must be a number or None, got {value!r}") from None
    if math.isnan(number):
        raise ValidationError(f"bound of {param} is NaN; give a number, None or +-inf")
    return number


def resolve_bounds(bounds, params: tuple[str, ...]) -> ResolvedBounds:
    """Turn the user's ``bounds`` argument into :class:`ResolvedBounds` for ``params``.

    Parameters
    ----------
    bounds : None, str or mapping
        None or ``"none"``: unbounded. A string: the name of an envelope (see
        :func:`actuator_design.domain.envelope.get_envelope`). A mapping ``{param: (lo, hi)}`` with
        params from ``k1, k2, k3, a_rel, b_rel``; None or +-inf leaves a side open.
    params : tuple of str
        The parameters of the fit asking; other keys of an envelope or mapping are ignored.

    Returns
    -------
    ResolvedBounds

    Raises
    ------
    ValidationError
        Unknown envelope or parameter name, non-numeric bound, ``lo > hi``.
    """
    if bounds is None or (isinstance(bounds, str) and bounds.strip().lower() == "none"):
        return ResolvedBounds(None, {})
    if isinstance(bounds, str):
        from actuator_design.domain.envelope import get_envelope

        envelope = get_envelope(bounds.strip())
        limits = {p: (float(lo), float(hi)) for p, (lo, hi) in envelope.bounds.items() if p in params}
        return ResolvedBounds(bounds.strip(), limits)
    if not isinstance(bounds, Mapping):
        raise ValidationError(f"bounds must be None, an envelope name or a mapping, got {type(bounds).__name__}")
    limits = {}
    for param, pair in bounds.items():
        if param not in ALL_PARAMS:
            raise ValidationError(f"unknown bound parameter {param!r}; use {', '.join(ALL_PARAMS)}")
        try:
            lo_raw, hi_raw = pair
        except (TypeError, ValueError):
            raise ValidationError(f"bound of {param} must be a (lo, hi) pair, got {pair!r}") from None
        lo = _side(lo_raw, param, -math.inf)
        hi = _side(hi_raw, param, math.inf)
        if lo > hi:
            raise ValidationError(f"bound of {param} has lo {lo:g} > hi {hi:g}; swap them")
        if param in params:
            limits[param] = (lo, hi)
    return ResolvedBounds("custom", limits)
