"""Candidate actuators: the curves an engineer brings to be compared with the muscle envelope.

A :class:`Candidate` has up to two parts, each either *parametric* or *sampled*:

- force-length: eq (1) constants :class:`ForceLengthParameters` (``k1, k2, k3``), or a
  :class:`SampledCurve` of normalized points ``(l, f)`` (``l = L/Lo``, ``f = F/FLo``);
- force-velocity: Hill constants :class:`ForceVelocityParameters` (``a_rel = a/FLo``,
  ``b_rel = b/VLo``, optionally an eccentric asymptote), or a :class:`SampledCurve` of ``(v, f)``
  with shortening positive (``v = V/VLo``); samples with ``v < 0`` form its eccentric branch.

A part the candidate lacks is ``None`` and is reported "not assessed" by the comparator.

A parametric part may carry a ``valid_range``: the abscissae (``l`` or ``v``) over which its
constants rest on data, e.g. the lengths a fit was made over. Like a Table 1 row's footnoted range,
it limits where the comparator judges the curve; None (hand-written constants) means unrestricted.

A bench candidate may carry both: its fitted Hill constants as ``force_velocity`` (checked against
the eq 3d/3e bounds) and its *measured* force-velocity points as ``force_velocity_samples`` (a
sampled curve on which the band, sanity and eccentric criteria are judged), so an actuator whose
force-velocity curve is not hyperbolic is judged on what it does, not on what the fit makes of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from actuator_design.errors import ValidationError

FORCE_LENGTH = "force_length"
FORCE_VELOCITY = "force_velocity"
_ABSCISSA = {FORCE_LENGTH: "l", FORCE_VELOCITY: "v"}


def _finite(name: str, value: float, source) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValidationError(f"parameter {name} = {value!r} is not a number; give a decimal number",
                              source=source) from None
    if not math.isfinite(number):
        raise ValidationError(f"parameter {name} = {value!r} is not finite; give a finite number",
                              source=source)
    return number


def _valid_range(value, name: str, positive: bool) -> tuple[float, float] | None:
    """A ``(low, high)`` pair of finite numbers with ``low < high`` (``low > 0`` if ``positive``), or None."""
    if value is None:
        return None
    try:
        low, high = value
    except (TypeError, ValueError):
        raise ValidationError(f"valid_range = {value!r} is not a pair; give [min, max] {name}") from None
    low, high = _finite("valid_range min", low, None), _finite("valid_range max", high, None)
    if not low < high:
        raise ValidationError(f"valid_range [{low:g}, {high:g}] is empty; give [min, max] {name} with min < max")
    if positive and low <= 0:
        raise ValidationError(f"valid_range [{low:g}, {high:g}] starts at a non-positive length; give "
                              f"normalized lengths {name} > 0")
    return low, high


def _range_dict(value) -> list | None:
    return None if value is None else list(value)


@dataclass(frozen=True)
class ForceLengthParameters:
    """Constants of the isometric force-length law, Klute et al. (2002) eq (1).

    Attributes
    ----------
    k1, k2, k3 : float
        ``f = k1 l**2 + k2 l + k3`` with ``l = L/Lo`` and ``f = F/FLo`` [dimensionless].
    valid_range : tuple of float or None
        ``(l_min, l_max)`` [L/Lo] the constants rest on (a fit's measured lengths); None means
        unrestricted. The comparator judges the curve only there.
    """

    k1: float
    k2: float
    k3: float
    valid_range: tuple[float, float] | None = None

    def __post_init__(self):
        for name in ("k1", "k2", "k3"):
            object.__setattr__(self, name, _finite(name, getattr(self, name), None))
        object.__setattr__(self, "valid_range", _valid_range(self.valid_range, "L/Lo", positive=True))

    def to_dict(self) -> dict:
        """``{"kind": "parametric", "k1": …, "k2": …, "k3": …, "valid_range": [l_min, l_max] or None}``."""
        return {"kind": "parametric", "k1": self.k1, "k2": self.k2, "k3": self.k3,
                "valid_range": _range_dict(self.valid_range)}


@dataclass(frozen=True)
class ForceVelocityParameters:
    """Constants of the normalized Hill law, Klute et al. (2002) eq (2), and its eccentric branch.

    Attributes
    ----------
    a_rel : float
        ``a/FLo`` [dimensionless] (eq 3d).
    b_rel : float
        ``b/VLo`` [dimensionless] (eq 3e).
    eccentric_asymptote : float or None
        Force the lengthening branch tends to [F/FLo]; None when the candidate does not state one
        (the eccentric criterion is then not assessed).
    valid_range : tuple of float or None
        ``(v_min, v_max)`` [V/VLo] of the concentric curve the constants rest on (a fit's measured
        velocities, from ``v = 0`` where ``f = 1`` by normalization); None means unrestricted.
    linear_limit : str or None
        Set (to the finding that says so) when the constants are a fit's *linear limit*: ``a_rel`` and
        ``b_rel`` then only represent the line ``f = 1 - (a_rel/b_rel) v`` (their ratio is the slope),
        and the criteria on them fail with this text instead of a margin.
    """

    a_rel: float
    b_rel: float
    eccentric_asymptote: float | None = None
    valid_range: tuple[float, float] | None = None
    linear_limit: str | None = None

    def __post_init__(self):
        for name in ("a_rel", "b_rel"):
            object.__setattr__(self, name, _finite(name, getattr(self, name), None))
        if self.eccentric_asymptote is not None:
            object.__setattr__(self, "eccentric_asymptote",
                               _finite("eccentric_asymptote", self.eccentric_asymptote, None))
        object.__setattr__(self, "valid_range", _valid_range(self.valid_range, "V/VLo", positive=False))

    def to_dict(self) -> dict:
        """``{"kind": "parametric", "a_rel": …, "b_rel": …, "eccentric_asymptote": … or None,
        "valid_range": [v_min, v_max] or None}``."""
        if self.linear_limit:
            return {"kind": "parametric", "a_rel": None, "b_rel": None, "linear_limit": self.linear_limit,
                    "slope": self.a_rel / self.b_rel, "eccentric_asymptote": self.eccentric_asymptote,
                    "valid_range": _range_dict(self.valid_range)}
        return {"kind": "parametric", "a_rel": self.a_rel, "b_rel": self.b_rel,
                "eccentric_asymptote": self.eccentric_asymptote,
                "valid_range": _range_dict(self.valid_range)}


@dataclass(frozen=True, eq=False)
class SampledCurve:
    """A curve given by samples, normalized: ``(l, f)`` or ``(v, f)``.

    Attributes
    ----------
    kind : str
        ``"force_length"`` (abscissa ``l = L/Lo``) or ``"force_velocity"`` (abscissa ``v = V/VLo``,
        shortening positive, lengthening negative).
    x : numpy.ndarray
        Strictly increasing, finite abscissae (at least two).
    f : numpy.ndarray
        Finite normalized forces ``F/FLo``, same length as ``x``.
    source : str or None
        File the samples came from (named in error messages).
    scales : Mapping[str, float]
        Dimensional scales used to normalize, when the file was dimensional
        (``lo_mm``, ``f0_n``, ``v0_mm_s``).

    Raises
    ------
    ValidationError
        Fewer than two samples, NaN or infinite values, or abscissae that are not strictly
        increasing (duplicates or out of order).
    """

    kind: str
    x: np.ndarray
    f: np.ndarray
    source: str | None = None
    scales: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in _ABSCISSA:
            raise ValueError(f"kind must be {FORCE_LENGTH!r} or {FORCE_VELOCITY!r}, not {self.kind!r}")
        name = _ABSCISSA[self.kind]
        x = np.asarray(self.x, dtype=float).ravel()
        f = np.asarray(self.f, dtype=float).ravel()
        if x.shape != f.shape:
            raise ValidationError(f"{x.size} {name} values but {f.size} f values; give one f per {name}",
                                  source=self.source)
        if x.size < 2:
            raise ValidationError(f"only {x.size} sample(s); a curve needs at least two points",
                                  source=self.source)
        for label, values in ((name, x), ("f", f)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise ValidationError(f"{label} is {values[bad[0]]} at sample {bad[0] + 1}; remove or "
                                      "fill missing values", source=self.source)
        steps = np.diff(x)
        if (steps <= 0).any():
            i = int(np.flatnonzero(steps <= 0)[0])
            what = "duplicate" if steps[i] == 0 else "decreasing"
            raise ValidationError(f"{what} {name} at samples {i + 1} and {i + 2} ({name} = {x[i]:g}, "
                                  f"{x[i + 1]:g}); abscissae must be strictly increasing: sort the "
                                  "file and average repeated points", source=self.source)
        x.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "f", f)
        object.__setattr__(self, "scales", dict(self.scales))

    def interpolate(self, x) -> np.ndarray:
        """Linear interpolation of the samples; ``nan`` outside ``[x[0], x[-1]]`` (never extrapolated)."""
        return np.interp(np.asarray(x, dtype=float), self.x, self.f, left=np.nan, right=np.nan)

    def to_dict(self) -> dict:
        """JSON-ready summary (the samples themselves are listed as ``[x, f]`` pairs)."""
        return {"kind": "sampled", "curve": self.kind, "n": int(self.x.size),
                "range": [float(self.x[0]), float(self.x[-1])], "source": self.source,
                "scales": dict(self.scales),
                "samples": [[float(a), float(b)] for a, b in zip(self.x, self.f)]}


def linear_limit_parameters(v0, v_lo, findings, eccentric_asymptote, valid_range) -> "ForceVelocityParameters":
    """The force-velocity part of a fit whose Hill solution is its linear limit ``f = 1 - (VLo/V0) v``.

    Represented by ``b_rel = LINEAR_LIMIT_REPRESENTATION`` and ``a_rel = b_rel VLo/V0`` (the ratio is
    the slope), with the fit's finding as ``linear_limit``. ``v0`` and ``v_lo`` in one unit (``v_lo``
    None: VLo is V0).
    """
    from actuator_design.domain.fit_parts import LINEAR_LIMIT_REPRESENTATION

    slope = 1.0 if v_lo is None else float(v_lo) / float(v0)
    text = next(iter(findings or ()), "Hill's law does not apply: the fit is its linear limit")
    return ForceVelocityParameters(LINEAR_LIMIT_REPRESENTATION * slope, LINEAR_LIMIT_REPRESENTATION,
                                   eccentric_asymptote=eccentric_asymptote, valid_range=valid_range,
                                   linear_limit=text)


def _finite_range(value) -> tuple[float, float] | None:
    """``value`` as an increasing pair of finite floats, or None."""
    if value is None:
        return None
    low, high = (float(v) for v in value)
    return (low, high) if math.isfinite(low) and math.isfinite(high) and low < high else None


def _set_scale(scales: dict, key: str, value, factor: float) -> None:
    """Record ``value * factor`` under ``key`` unless the key is set or the value is not finite."""
    if value is not None and math.isfinite(value) and key not in scales:
        scales[key] = float(value) * factor


ForceLengthPart = ForceLengthParameters | SampledCurve
ForceVelocityPart = ForceVelocityParameters | SampledCurve


@dataclass(frozen=True)
class Candidate:
    """A candidate actuator: a force-length part and/or a force-velocity part.

    Attributes
    ----------
    name : str
        Shown in tables and reports (by default the file stem).
    force_length : ForceLengthParameters or SampledCurve or None
    force_velocity : ForceVelocityParameters or SampledCurve or None
    sources : tuple of str
        Files the candidate was read from.
    scales : Mapping[str, float]
        Dimensional scales stated by the source (``lo_mm``, ``f0_n``, ``v0_mm_s``), for reports.
    force_velocity_samples : SampledCurve or None
        Measured force-velocity samples ``(v, f)``; when present the comparator judges the
        force-velocity band, sanity and eccentric criteria on them (and the eq 3d/3e bounds on
        ``force_velocity`` if that is parametric).
    """

    name: str
    force_length: ForceLengthPart | None = None
    force_velocity: ForceVelocityPart | None = None
    sources: tuple[str, ...] = ()
    scales: Mapping[str, float] = field(default_factory=dict)
    force_velocity_samples: SampledCurve | None = None

    def __post_init__(self):
        if self.force_length is None and self.force_velocity is None and self.force_velocity_samples is None:
            where = self.sources[0] if self.sources else None
            raise ValidationError("the candidate has neither a force-length nor a force-velocity part; "
                                  "give k1, k2, k3 and/or a_rel, b_rel, or l,f / v,f samples",
                                  source=where)
        if isinstance(self.force_length, SampledCurve) and self.force_length.kind != FORCE_LENGTH:
            raise ValueError("force_length samples must have kind 'force_length'")
        if isinstance(self.force_velocity, SampledCurve) and self.force_velocity.kind != FORCE_VELOCITY:
            raise ValueError("force_velocity samples must have kind 'force_velocity'")
        samples = self.force_velocity_samples
        if samples is not None and (not isinstance(samples, SampledCurve) or samples.kind != FORCE_VELOCITY):
            raise ValueError("force_velocity_samples must be a SampledCurve of kind 'force_velocity'")
        object.__setattr__(self, "scales", dict(self.scales))

    @property
    def parameters(self) -> dict[str, float]:
        """The parametric constants the candidate has (``k1 … b_rel``), as a flat dict."""
        out: dict[str, float] = {}
        if isinstance(self.force_length, ForceLengthParameters):
            out.update(k1=self.force_length.k1, k2=self.force_length.k2, k3=self.force_length.k3)
        if isinstance(self.force_velocity, ForceVelocityParameters):
            out.update(a_rel=self.force_velocity.a_rel, b_rel=self.force_velocity.b_rel)
        return out

    @property
    def force_velocity_curve(self) -> ForceVelocityPart | None:
        """The force-velocity curve the band criteria judge: the measured samples, else the part."""
        return self.force_velocity_samples if self.force_velocity_samples is not None else self.force_velocity

    @classmethod
    def from_fit(cls, report, *, name: str, sources=()) -> "Candidate":
        """The candidate a fit describes: its parameters, the ranges they rest on, its measured samples.

        Parameters
        ----------
        report : FitReport
            A fit (:class:`~actuator_design.domain.fit_result.FitReport`); its maximal-level parts become
            the candidate's parts. The force-length part is valid over the measured lengths
            ``[L_min/Lo, L_max/Lo]``; the force-velocity part over ``[0, V_max/VLo]`` (``v = 0`` is
            anchored by the normalization ``f(0) = 1``), with the eccentric asymptote when one was fitted.
            The fit's measured force-velocity samples, when it has them, are what the comparator scores.
        name : str
            Candidate name.
        sources : sequence of str
            The files the fit was made from.
        """
        fl, fv = report.force_length, report.force_velocity
        parts, scales = {}, {}
        if fl is not None:
            valid = _finite_range(fl.length_range)
            parts["force_length"] = ForceLengthParameters(
                fl.k1, fl.k2, fl.k3, valid_range=valid if valid is not None and valid[0] > 0 else None)
            _set_scale(scales, "lo_mm", fl.lo_m, 1e3)
            _set_scale(scales, "f0_n", fl.f0_n, 1.0)
        if fv is not None:
            measured = _finite_range(fv.velocity_range)
            asymptote = None if fv.eccentric is None else fv.eccentric.asymptote
            valid = (0.0, measured[1]) if measured is not None and measured[1] > 0 else None
            parts["force_velocity"] = (
                linear_limit_parameters(fv.refined.v0_m_s, fv.v_lo_m_s, fv.findings, asymptote, valid)
                if fv.linear_limit else
                ForceVelocityParameters(fv.a_rel, fv.b_rel, eccentric_asymptote=asymptote, valid_range=valid))
            _set_scale(scales, "f0_n", fv.refined.f0_n, 1.0)
            _set_scale(scales, "v0_mm_s", fv.refined.v0_m_s, 1e3)
        return cls(name=name, sources=tuple(str(s) for s in sources), scales=scales,
                   force_velocity_samples=report.force_velocity_samples, **parts)

    def combined(self, other: "Candidate", name: str | None = None) -> "Candidate":
        """Join two candidates' parts; a part given by both is an error."""
        for part in (FORCE_LENGTH, FORCE_VELOCITY, "force_velocity_samples"):
            if getattr(self, part) is not None and getattr(other, part) is not None:
                raise ValidationError(f"both {self.name!r} and {other.name!r} give a {part.replace('_', '-')} "
                                      "part; combine files that give different parts",
                                      source=" + ".join(self.sources + other.sources))
        return Candidate(name=name or f"{self.name}+{other.name}",
                         force_length=self.force_length or other.force_length,
                         force_velocity=self.force_velocity or other.force_velocity,
                         sources=self.sources + other.sources,
                         scales={**self.scales, **other.scales},
                         force_velocity_samples=self.force_velocity_samples or other.force_velocity_samples)

    def to_dict(self) -> dict:
        """JSON-ready dict; missing parts are None (``force_velocity_samples`` only when present)."""
        out = {"name": self.name, "sources": list(self.sources), "scales": dict(self.scales),
               "force_length": self.force_length.to_dict() if self.force_length else None,
               "force_velocity": self.force_velocity.to_dict() if self.force_velocity else None}
        if self.force_velocity_samples is not None:
            out["force_velocity_samples"] = self.force_velocity_samples.to_dict()
        return out


__all__ = ["Candidate", "ForceLengthParameters", "ForceVelocityParameters", "SampledCurve",
           "FORCE_LENGTH", "FORCE_VELOCITY"]
