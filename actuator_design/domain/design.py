"""Design spec of a McKibben artificial muscle, read from TOML and validated field by field.

A design file names what an engineer chooses when building the actuator: the braided muscle
(rest length, diameter, braid angle — or thread length and turns), the drive (supply pressure and the
valve's ISO 6358 sonic conductance and critical pressure ratio), the friction of braid and bladder
and an optional parallel damper. Keys carry their unit (``rest_length_mm``, ``max_pressure_kpa``); :class:`Design` converts to SI.

Example (``data/designs/bare_mckibben.toml`` and ``damped_mckibben.toml`` ship with the package)::

    name = "bare-mckibben"
    [muscle]
    rest_length_mm = 300.0
    diameter_mm = 14.0            # rest diameter D = 2 r0
    braid_angle_deg = 22.0        # rest braid angle alpha0, thread to muscle axis
    [drive]
    max_pressure_kpa = 500.0      # supply pressure (gauge)
    sonic_conductance_dm3_s_bar = 0.5   # the valve (ISO 6358)
    critical_pressure_ratio = 0.3
    [damper]
    type = "orifice"
    piston_area_mm2 = 314.0
    orifice_area_mm2 = 4.0

Braid geometry. Give either ``braid_angle_deg`` and ``diameter_mm``, or ``thread_length_mm`` and
``turns`` (all four when they agree to 0.5 %); the rest follows from the braid's inextensible
threads (Chou & Hannaford 1996): ``B = L0 / cos(alpha0)`` and ``N = B sin(alpha0) / (pi D)``.
The rest braid angle must lie below :data:`MAX_BRAID_ANGLE_DEG` = 54.60°: at 54.74° (``3 cos^2 alpha0
= 1``) the muscle exerts no force at rest, and just below it the rest force FLo is a vanishing
fraction of the pressure force on the end area, ``FLo / (pi r0^2 P) = 2 cot^2 alpha0 - 1``. A design
whose FLo is below :data:`MIN_REST_FORCE_RATIO` (1 %) of ``pi r0^2 P`` is refused like one that
pushes: that ratio falls by 0.074 per degree near 54.7°, so 1 % is what a 0.14° braid-angle error
changes it by — the sign of such a muscle's force is not known from its construction, and curves
normalized by it (k1 = 9.16 at 54.7356°) say nothing.

Errors are :class:`~actuator_design.errors.ValidationError` naming the file and the field, e.g.
``design.toml: field 'muscle.braid_angle_deg': must be between 0 and 90 degrees, exclusive (got 95)``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated, Any, Literal, Mapping

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from actuator_design.errors import InputFileError, ValidationError
from actuator_design.inputs import load_toml, read_input_bytes
from actuator_design.models.damping import orifice_damper_coefficient
from actuator_design.models.mckibben import rest_force_ratio
from actuator_design.toml_text import toml_value

#: Braid angle [deg] at which an ideal McKibben muscle exerts no force (3 cos^2 = 1).
ZERO_FORCE_BRAID_ANGLE_DEG = math.degrees(math.acos(1.0 / math.sqrt(3.0)))
#: Smallest rest force FLo accepted, as a fraction of the pressure force on the end area pi r0^2 P.
MIN_REST_FORCE_RATIO = 0.01
#: Largest rest braid angle [deg] accepted: where ``2 cot^2 alpha0 - 1`` = :data:`MIN_REST_FORCE_RATIO`.
MAX_BRAID_ANGLE_DEG = math.degrees(math.atan(math.sqrt(2.0 / (1.0 + MIN_REST_FORCE_RATIO))))
#: Highest supply pressure accepted, gauge [kPa]: 16 bar, the top pressure rating of common pneumatic
#: valves, fittings and regulators. The drive model is for air (polytropic chamber, ISO 6358 valve); a
#: hydraulic muscle at several MPa is outside it.
MAX_SUPPLY_PRESSURE_KPA = 1600.0
#: Smallest rest braid angle accepted [deg]: contracting to the zero-force angle, a braid widens by
#: sin(54.74°)/sin(alpha0), 4.7 times at 10°; a woven sleeve widens only a few times its rest
#: diameter (at 0.001° it would have to widen 47,000 times).
MIN_BRAID_ANGLE_DEG = 10.0
#: Largest valve sonic conductance accepted [dm³/(s bar)]: several times the largest common pneumatic
#: valves; the quasi-steady fast path has no other bound on the speed it predicts.
MAX_SONIC_CONDUCTANCE_DM3_S_BAR = 100.0
#: One dm³/(s bar), the catalogue unit of a valve's sonic conductance, in m³/(s Pa).
DM3_S_BAR = 1e-8
#: Relative disagreement tolerated when a file gives both braid-geometry pairs.
GEOMETRY_TOLERANCE = 5e-3

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]


def estimated_muscle_mass_kg(diameter_m, rest_length_m, wall_m, bladder_density, braid_areal_density,
                             fittings_kg):
    """Mass estimate of a McKibben muscle [kg]: bladder tube + braided sleeve + end fittings.

    ``m = pi D L0 (t rho_b + sigma_braid) + m_fittings`` (thin-walled tube of wall ``t``; sleeve of
    areal density ``sigma_braid``). Vectorized over numpy arrays.

    Parameters
    ----------
    diameter_m, rest_length_m, wall_m : array_like
        Rest diameter D, rest length L0 and bladder wall t [m].
    bladder_density : array_like
        Bladder material density [kg/m³].
    braid_areal_density : array_like
        Braided sleeve mass per area [kg/m²].
    fittings_kg : array_like
        Both end fittings [kg].
    """
    area = np.pi * np.asarray(diameter_m, dtype=float) * np.asarray(rest_length_m, dtype=float)
    return area * (np.asarray(wall_m, dtype=float) * bladder_density + braid_areal_density) + fittings_kg


def _rule(field: str, message: str) -> PydanticCustomError:
    """A cross-field error attached to ``field`` of the model that raises it."""
    return PydanticCustomError("design_rule", "{message}", {"field": field, "message": message})


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class MuscleSpec(_Spec):
    """The braided muscle: geometry, bladder and Tondu & Lopez's correction factor.

    Attributes
    ----------
    rest_length_mm : float
        Rest length L0 [mm]: the longest working length, at which the braid angle is alpha0.
    diameter_mm : float or None
        Rest diameter D = 2 r0 [mm].
    braid_angle_deg : float or None
        Rest braid angle alpha0 [deg], strictly between 0 and 90, and below
        :data:`MAX_BRAID_ANGLE_DEG` (54.60) to pull with a usable force.
    thread_length_mm : float or None
        Length B of one braid thread [mm] (> L0).
    turns : float or None
        Turns N a thread makes around the muscle.
    correction_factor : float
        Tondu & Lopez (2000) k >= 1 for end effects (1: ideal cylinder = Chou & Hannaford).
    threshold_pressure_kpa : float
        Pressure to stretch the bladder before the braid carries load [kPa] (simple threshold term,
        :func:`~actuator_design.models.mckibben.effective_pressure`).
    bladder_wall_mm, bladder_density_kg_m3, braid_areal_density_kg_m2, fittings_mass_g : float
        For the mass estimate (:attr:`Design.mass_kg`): bladder tube wall, its density (1100:
        silicone), the braided sleeve's mass per area (0.12 kg/m²: PET sleeve), both end fittings.
    mass_g : float or None
        Measured mass of the muscle [g]; replaces the estimate when given.
    bladder_stiffness_n_per_m : float
        Stiffness of the stretched bladder [N/m]: the passive force ``k_b max(L - L_s, 0)``
        (:func:`~actuator_design.models.mckibben.bladder_force`; 0: none).
    bladder_slack_length_mm : float or None
        Length L_s below which the bladder carries no tension [mm]; required with a stiffness.
    """

    rest_length_mm: Positive
    diameter_mm: Positive | None = None
    braid_angle_deg: float | None = None
    thread_length_mm: Positive | None = None
    turns: Positive | None = None
    correction_factor: Annotated[float, Field(ge=1, le=3, allow_inf_nan=False)] = 1.0
    threshold_pressure_kpa: NonNegative = 0.0
    bladder_wall_mm: NonNegative = 1.6
    bladder_density_kg_m3: Positive = 1100.0
    braid_areal_density_kg_m2: NonNegative = 0.12
    fittings_mass_g: NonNegative = 40.0
    mass_g: Positive | None = None
    bladder_stiffness_n_per_m: NonNegative = 0.0
    bladder_slack_length_mm: Positive | None = None

    @field_validator("braid_angle_deg")
    @classmethod
    def _angle_open_interval(cls, value):
        if value is None:
            return value
        if not math.isfinite(value) or not 0.0 < value < 90.0:
            raise PydanticCustomError("braid_angle", "must be between 0 and 90 degrees, exclusive "
                                      "(got {value})", {"value": _show(value)})
        return value

    @model_validator(mode="after")
    def _bladder(self):
        if self.bladder_stiffness_n_per_m > 0 and self.bladder_slack_length_mm is None:
            raise _rule("bladder_slack_length_mm", "is required with bladder_stiffness_n_per_m (the length "
                        "below which the bladder carries no tension, mm)")
        return self

    @model_validator(mode="after")
    def _geometry(self):
        pair_angle = self.braid_angle_deg is not None and self.diameter_mm is not None
        pair_thread = self.thread_length_mm is not None and self.turns is not None
        if not (pair_angle or pair_thread):
            given = [k for k in ("braid_angle_deg", "diameter_mm", "thread_length_mm", "turns")
                     if getattr(self, k) is not None]
            raise _rule("braid_angle_deg" if "diameter_mm" in given else "diameter_mm",
                        "the braid geometry is incomplete (given: " + (", ".join(given) or "none")
                        + "); give braid_angle_deg and diameter_mm, or thread_length_mm and turns")
        if pair_thread:
            if self.thread_length_mm <= self.rest_length_mm:
                raise _rule("thread_length_mm", f"must exceed rest_length_mm = {_show(self.rest_length_mm)} "
                            f"(got {_show(self.thread_length_mm)}): a thread runs helically along the muscle")
            angle = math.degrees(math.acos(self.rest_length_mm / self.thread_length_mm))
            diameter = self.thread_length_mm * math.sin(math.radians(angle)) / (math.pi * self.turns)
            if pair_angle:
                for name, given, derived in (("braid_angle_deg", self.braid_angle_deg, angle),
                                             ("diameter_mm", self.diameter_mm, diameter)):
                    if abs(given - derived) > GEOMETRY_TOLERANCE * derived:
                        raise _rule(name, f"{_show(given)} disagrees with {_show(derived)} from "
                                    "thread_length_mm and turns; give one pair only")
        else:
            angle = self.braid_angle_deg
        if angle < MIN_BRAID_ANGLE_DEG:
            widen = math.sin(math.radians(ZERO_FORCE_BRAID_ANGLE_DEG)) / math.sin(math.radians(angle))
            raise _rule("braid_angle_deg" if pair_angle else "thread_length_mm",
                        f"the rest braid angle {angle:.6g}° is below {MIN_BRAID_ANGLE_DEG:g}°: contracting, the "
                        f"braid would widen {widen:.3g} times its rest diameter (a woven sleeve widens a few "
                        "times); use a steeper braid")
        ratio = float(rest_force_ratio(math.radians(angle)))
        if not ratio >= MIN_REST_FORCE_RATIO:
            field = "braid_angle_deg" if pair_angle else "thread_length_mm"
            effect = ("the muscle would not pull" if angle >= ZERO_FORCE_BRAID_ANGLE_DEG else
                      f"its rest force would be {ratio:.2g} x pi r0^2 P, below {MIN_REST_FORCE_RATIO:g}")
            raise _rule(field, f"the rest braid angle {angle:.6g}° is not below {MAX_BRAID_ANGLE_DEG:.2f}° "
                        f"(zero force at {ZERO_FORCE_BRAID_ANGLE_DEG:.2f}°, 3 cos² = 1): {effect}; "
                        "use a flatter braid (smaller angle)")
        return self

    @model_validator(mode="after")
    def _lumen(self):
        if self.bladder_wall_mm * 2e-3 >= self.diameter_m:
            raise _rule("bladder_wall_mm", f"{_show(self.bladder_wall_mm)} mm leaves no chamber in a "
                        f"{_show(self.diameter_m * 1e3)} mm muscle (the wall must be thinner than the radius)")
        return self

    @property
    def braid_angle_rad(self) -> float:
        """Rest braid angle alpha0 [rad], from either geometry pair."""
        if self.braid_angle_deg is not None:
            return math.radians(self.braid_angle_deg)
        return math.acos(self.rest_length_mm / self.thread_length_mm)

    @property
    def diameter_m(self) -> float:
        """Rest diameter D = 2 r0 [m]."""
        if self.diameter_mm is not None:
            return self.diameter_mm * 1e-3
        return self.thread_length_m * math.sin(self.braid_angle_rad) / (math.pi * self.turns)

    @property
    def thread_length_m(self) -> float:
        """Thread length ``B = L0 / cos(alpha0)`` [m]."""
        if self.thread_length_mm is not None:
            return self.thread_length_mm * 1e-3
        return self.rest_length_mm * 1e-3 / math.cos(self.braid_angle_rad)

    @property
    def turn_count(self) -> float:
        """Turns ``N = B sin(alpha0) / (pi D)``."""
        if self.turns is not None:
            return float(self.turns)
        return self.thread_length_m * math.sin(self.braid_angle_rad) / (math.pi * self.diameter_m)


class DriveSpec(_Spec):
    """The pneumatic drive: supply pressure and the valve that fills the muscle (ISO 6358).

    The muscle's speed is not a parameter: it follows from how fast air flows in through the valve
    while the chamber grows (:mod:`actuator_design.models.pneumatic`).

    Attributes
    ----------
    max_pressure_kpa : float
        Regulated supply pressure, gauge [kPa]: the maximal activation the envelope applies at, and
        the muscle's pressure at rest; at most :data:`MAX_SUPPLY_PRESSURE_KPA`.
    sonic_conductance_dm3_s_bar : float or None
        Valve sonic conductance C in the catalogue unit [dm³/(s bar)] (ISO 6358-1).
    sonic_conductance_m3_s_pa : float or None
        The same in SI [m³/(s Pa)] (1 dm³/(s bar) = 1e-8 m³/(s Pa)); give exactly one of the two.
    critical_pressure_ratio : float
        Valve critical pressure ratio b in [0, 1) (ISO 6358-1; 0.528 for an ideal nozzle, 0.2–0.5 for
        real valves): the flow is choked below ``p_down/p_up = b``.
    dead_volume_cm3 : float
        Volume of the fittings and the line between valve and muscle [cm³] (filled with the muscle;
        slows its step response, not its steady speed).
    polytropic_index : float
        Of the air in the chamber, between 1 (isothermal) and 1.4 (adiabatic) (Richer & Hurmuzlu
        2000); it shapes the step response only.
    """

    max_pressure_kpa: Positive
    sonic_conductance_dm3_s_bar: Positive | None = None
    sonic_conductance_m3_s_pa: Positive | None = None
    critical_pressure_ratio: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)]
    dead_volume_cm3: NonNegative = 0.0
    polytropic_index: Annotated[float, Field(ge=1, le=1.4, allow_inf_nan=False)] = 1.0

    @field_validator("max_pressure_kpa")
    @classmethod
    def _pneumatic_supply(cls, value):
        if value > MAX_SUPPLY_PRESSURE_KPA:
            raise PydanticCustomError(
                "supply_pressure", "must be at most {limit} kPa (16 bar, the top rating of common pneumatic "
                "valves and fittings; the drive model is for air), not {value} kPa",
                {"limit": _show(MAX_SUPPLY_PRESSURE_KPA), "value": _show(value)})
        return value

    @model_validator(mode="after")
    def _one_conductance(self):
        keys = ("sonic_conductance_dm3_s_bar", "sonic_conductance_m3_s_pa")
        given = [k for k in keys if getattr(self, k) is not None]
        if len(given) != 1:
            raise _rule("sonic_conductance_dm3_s_bar",
                        "give exactly one of sonic_conductance_dm3_s_bar (catalogue unit) and "
                        f"sonic_conductance_m3_s_pa (SI) (given: {', '.join(given) or 'none'})")
        if self.sonic_conductance > MAX_SONIC_CONDUCTANCE_DM3_S_BAR * DM3_S_BAR:
            raise _rule(given[0], f"{_show(getattr(self, given[0]))} is beyond a pneumatic valve: at most "
                        f"{MAX_SONIC_CONDUCTANCE_DM3_S_BAR:g} dm³/(s bar) ({MAX_SONIC_CONDUCTANCE_DM3_S_BAR * DM3_S_BAR:g} "
                        "m³/(s Pa)), several times the largest common valves")
        return self

    @property
    def sonic_conductance(self) -> float:
        """Valve sonic conductance C [m³/(s Pa)]."""
        if self.sonic_conductance_m3_s_pa is not None:
            return float(self.sonic_conductance_m3_s_pa)
        return float(self.sonic_conductance_dm3_s_bar) * DM3_S_BAR


class FrictionSpec(_Spec):
    """Braid-on-bladder Coulomb friction, proportional to the static force.

    Attributes
    ----------
    coefficient : float
        Coulomb friction as a fraction of the static force at the rest length at the current pressure,
        ``F_c = coefficient x F_TL(L0, P_eff)`` — proportional to the effective pressure (Tondu &
        Lopez 2000 report hysteresis growing with pressure), in [0, 1).
    smoothing_velocity_mm_s : float
        Velocity over which friction changes sign [mm/s] (:func:`~actuator_design.models.damping.coulomb_friction`).
    viscous_n_s_per_m : float
        Viscous braid friction ``c_v v`` [N s/m] (0: none).
    """

    coefficient: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)] = 0.0
    smoothing_velocity_mm_s: Positive = 5.0
    viscous_n_s_per_m: NonNegative = 0.0


class DamperSpec(_Spec):
    """Optional parallel damper: none, linear (viscous), fixed-orifice hydraulic (Klute et al. 2002) or
    degressive (an orifice with a relief valve, whose force levels off).

    Attributes
    ----------
    type : {"none", "linear", "orifice", "degressive"}
    coefficient_n_s_per_m : float
        Linear damper: ``F = c v`` [N s/m].
    coefficient_n_s2_per_m2 : float
        Orifice (or degressive) damper given directly: ``F = c_q v |v|`` [N s²/m²].
    piston_area_mm2, orifice_area_mm2 : float
        Orifice (or degressive) damper from its geometry (instead of ``coefficient_n_s2_per_m2``)
        [mm²]; ``c_q = rho A_p^3 / (2 C_d^2 A_o^2)``.
    fluid_density_kg_m3 : float
        Hydraulic fluid density [kg/m³] (870: mineral oil).
    discharge_coefficient : float
        Orifice discharge coefficient C_d in (0, 1] (0.61: sharp-edged).
    cracking_force_n : float
        Degressive damper: the force at which its relief valve opens, ``F_c`` [N]
        (:func:`~actuator_design.models.damping.degressive_damper`).
    relief_slope_n_s_per_m : float
        Degressive damper: the slope ``c_r`` once the relief valve is open [N s/m] (default 0).
    mass_g : float
        Mass of the damper [g], added to the design's mass.
    """

    type: Literal["none", "linear", "orifice", "degressive"] = "none"
    coefficient_n_s_per_m: Positive | None = None
    coefficient_n_s2_per_m2: Positive | None = None
    piston_area_mm2: Positive | None = None
    orifice_area_mm2: Positive | None = None
    fluid_density_kg_m3: Positive | None = None
    discharge_coefficient: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] | None = None
    cracking_force_n: Positive | None = None
    relief_slope_n_s_per_m: NonNegative | None = None
    mass_g: NonNegative = 0.0

    @model_validator(mode="after")
    def _by_type(self):
        orifice_keys = ("coefficient_n_s2_per_m2", "piston_area_mm2", "orifice_area_mm2",
                        "fluid_density_kg_m3", "discharge_coefficient")
        relief_keys = ("cracking_force_n", "relief_slope_n_s_per_m")
        allowed = {"none": (), "linear": ("coefficient_n_s_per_m",), "orifice": orifice_keys,
                   "degressive": orifice_keys + relief_keys}[self.type]
        for key in ("coefficient_n_s_per_m",) + orifice_keys + relief_keys:
            if getattr(self, key) is not None and key not in allowed:
                raise _rule(key, f"does not apply to a damper of type '{self.type}'; remove it or "
                            "change type")
        if self.type == "linear" and self.coefficient_n_s_per_m is None:
            raise _rule("coefficient_n_s_per_m", "is required for a linear damper (F = c v, N s/m)")
        if self.type == "degressive" and self.cracking_force_n is None:
            raise _rule("cracking_force_n", "is required for a degressive damper (the force at which its "
                        "relief valve opens, N)")
        if self.type in ("orifice", "degressive"):
            self._orifice_geometry()
        return self

    def _orifice_geometry(self):
        geometry = self.piston_area_mm2 is not None or self.orifice_area_mm2 is not None
        if self.coefficient_n_s2_per_m2 is not None and geometry:
            raise _rule("coefficient_n_s2_per_m2", "give either the coefficient or "
                        "piston_area_mm2 and orifice_area_mm2, not both")
        if self.coefficient_n_s2_per_m2 is None:
            for key in ("piston_area_mm2", "orifice_area_mm2"):
                if getattr(self, key) is None:
                    raise _rule(key, f"is required for {'an' if self.type[0] in 'aeiou' else 'a'} {self.type} damper (or give "
                                "coefficient_n_s2_per_m2)")
            if self.orifice_area_mm2 >= self.piston_area_mm2:
                raise _rule("orifice_area_mm2", f"must be smaller than piston_area_mm2 = "
                            f"{_show(self.piston_area_mm2)} (got {_show(self.orifice_area_mm2)})")

    @property
    def linear_coefficient(self) -> float:
        """Linear damping coefficient c [N s/m] (0 unless ``type = "linear"``)."""
        return float(self.coefficient_n_s_per_m) if self.type == "linear" else 0.0

    @property
    def orifice_coefficient(self) -> float:
        """Quadratic coefficient c_q [N s²/m²] (0 unless ``type`` is ``"orifice"`` or ``"degressive"``)."""
        if self.type not in ("orifice", "degressive"):
            return 0.0
        if self.coefficient_n_s2_per_m2 is not None:
            return float(self.coefficient_n_s2_per_m2)
        return float(orifice_damper_coefficient(self.piston_area_mm2 * 1e-6, self.orifice_area_mm2 * 1e-6,
                                                self.fluid_density_kg_m3 or 870.0,
                                                self.discharge_coefficient or 0.61))


class Design(_Spec):
    """A McKibben artificial muscle design (see the module docstring for the file format).

    Attributes
    ----------
    name : str
    description : str
    muscle : MuscleSpec
    drive : DriveSpec
    friction : FrictionSpec
    damper : DamperSpec
    """

    name: Annotated[str, Field(min_length=1)] = "design"
    description: str = ""
    muscle: MuscleSpec
    drive: DriveSpec
    friction: FrictionSpec = FrictionSpec()
    damper: DamperSpec = DamperSpec()

    @model_validator(mode="after")
    def _pressurized(self):
        if self.muscle.threshold_pressure_kpa >= self.drive.max_pressure_kpa:
            raise _rule("muscle.threshold_pressure_kpa",
                        f"is {self.muscle.threshold_pressure_kpa:g} kPa, not below the supply "
                        f"drive.max_pressure_kpa = {self.drive.max_pressure_kpa:g} kPa: the bladder never "
                        "opens and the muscle never pulls; lower the threshold or raise the supply")
        return self

    @property
    def rest_length_m(self) -> float:
        """L0 [m]."""
        return self.muscle.rest_length_mm * 1e-3

    @property
    def mass_kg(self) -> float:
        """Mass [kg]: the measured ``muscle.mass_g`` or the estimate bladder tube + braided sleeve +
        fittings (``pi D L0`` times wall x density, and times the sleeve's areal density), plus the
        damper's ``mass_g``."""
        m = self.muscle
        if m.mass_g is not None:
            muscle = m.mass_g * 1e-3
        else:
            muscle = float(estimated_muscle_mass_kg(m.diameter_m, self.rest_length_m, m.bladder_wall_mm * 1e-3,
                                                    m.bladder_density_kg_m3, m.braid_areal_density_kg_m2,
                                                    m.fittings_mass_g * 1e-3))
        return muscle + self.damper.mass_g * 1e-3

    def derived(self) -> dict:
        """Derived geometry and damping in the file's units (JSON-ready)."""
        m = self.muscle
        return {"braid_angle_deg": math.degrees(m.braid_angle_rad), "diameter_mm": m.diameter_m * 1e3,
                "thread_length_mm": m.thread_length_m * 1e3, "turns": m.turn_count,
                "linear_damping_n_s_per_m": self.damper.linear_coefficient,
                "orifice_damping_n_s2_per_m2": self.damper.orifice_coefficient,
                "mass_g": self.mass_kg * 1e3}

    def to_dict(self) -> dict:
        """The spec as given (None fields left out), JSON-ready."""
        return self.model_dump(mode="json", exclude_none=True)


# -- loading --------------------------------------------------------------------------------------

def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


def _loc(error: Mapping) -> str:
    parts = [str(p) for p in error.get("loc", ()) if not isinstance(p, int)]
    ctx = error.get("ctx") or {}
    if error.get("type") == "design_rule":
        parts.append(ctx["field"])
    return ".".join(parts) or "(top level)"


def _message(error: Mapping) -> str:
    kind, ctx, value = error.get("type"), error.get("ctx") or {}, error.get("input")
    got = f" (got {_show(value)})"
    if kind == "extra_forbidden" and _loc(error) == "drive.max_velocity_mm_s":
        return ("is no longer a design input: the speed follows from the valve; give "
                "sonic_conductance_dm3_s_bar (or sonic_conductance_m3_s_pa) and critical_pressure_ratio")
    if kind == "extra_forbidden":
        return "unknown key; check its spelling against the design file format (data/README.md)"
    if kind == "missing":
        return "is required"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[kind]
        bound = next(iter(v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")))
        return f"must be {op} {_show(bound)}{got}"
    if kind in ("float_parsing", "float_type", "int_parsing", "int_type"):
        return f"must be a number{got}"
    if kind == "finite_number":
        return f"must be a finite number{got}"
    if kind in ("string_type", "string_too_short"):
        return f"must be a non-empty string{got}"
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected')}{got}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a table (a [section] of keys){got}"
    return error.get("msg", "is invalid")


def design_from_mapping(data: Mapping, *, source=None, name: str | None = None) -> Design:
    """Validate a parsed design (e.g. from TOML) and return the :class:`Design`.

    Parameters
    ----------
    data : Mapping
        The file's tables.
    source : str or path-like, optional
        File named in error messages.
    name : str, optional
        Default ``name`` when the data gives none (the file stem).

    Raises
    ------
    ValidationError
        One line naming the first offending field, the problem and the value.
    """
    payload = dict(data)
    if name is not None:
        payload.setdefault("name", name)
    try:
        return Design.model_validate(payload)
    except pydantic.ValidationError as exc:
        errors = exc.errors(include_url=False)
        # a file of the old format: its speed limit names the keys that replace it
        first = next((e for e in errors if _loc(e) == "drive.max_velocity_mm_s"), errors[0])
        more = f" ({len(errors) - 1} more problem(s) in the file)" if len(errors) > 1 else ""
        raise ValidationError(_message(first) + more, source=source,
                              where=f"field '{_loc(first)}'") from None


def load_design(path: os.PathLike | str) -> Design:
    """Read and validate a design TOML file.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    Design

    Raises
    ------
    InputFileError
        Missing or unreadable file, or invalid TOML.
    ValidationError
        A field is missing, unknown or out of range (the message names it).
    """
    p = Path(path)
    return design_from_mapping(read_toml_file(p, "design"), source=p, name=p.stem)


def read_toml_file(path: Path, kind: str) -> dict:
    """Read a design-mode TOML file (UTF-8, with or without BOM) into a dict.

    Parameters
    ----------
    path : pathlib.Path
    kind : str
        ``"design"`` or ``"space"``, named in the messages.

    Raises
    ------
    InputFileError
        Missing, not a regular file, too large, unreadable, not UTF-8, not valid TOML or nested too
        deeply (:mod:`actuator_design.inputs`).
    """
    try:
        text = read_input_bytes(path, kind).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputFileError(f"is not UTF-8 text; a {kind} file is TOML", source=path) from None
    return load_toml(text, path)


# -- writing --------------------------------------------------------------------------------------

def design_to_toml(design: Design, header: str = "") -> str:
    """A design as TOML text that :func:`load_design` reads back to an equal :class:`Design`.

    Parameters
    ----------
    design : Design
    header : str
        Comment lines put on top (without the leading ``#``).
    """
    data = design.to_dict()
    from actuator_design.terminal import escape_controls

    # A space or file name from the input may hold control characters: a TOML comment cannot (the
    # file would not read back) and a terminal must not receive them.
    lines = [f"# {escape_controls(line)}".rstrip() for line in header.splitlines()]
    for key in ("name", "description"):
        if data.get(key):
            lines.append(f"{key} = {toml_value(data[key])}")
    for section in ("muscle", "drive", "friction", "damper"):
        lines += ["", f"[{section}]"]
        lines += [f"{k} = {toml_value(v)}" for k, v in data[section].items()]
    return "\n".join(lines) + "\n"


__all__ = ["Design", "MuscleSpec", "DriveSpec", "FrictionSpec", "DamperSpec", "load_design",
           "design_from_mapping", "design_to_toml", "estimated_muscle_mass_kg",
           "ZERO_FORCE_BRAID_ANGLE_DEG", "MAX_BRAID_ANGLE_DEG", "MIN_REST_FORCE_RATIO"]
