"""Input energy of a pneumatic muscle and the actuator's mechanical efficiency.

The energy supplied as air is ``∫P dV`` of the supplied volume (trapezoidal over the samples), from a
pressure and a volume channel, or ``∫P Q dt`` from pressure and volume flow. Efficiency is net mechanical
work / input energy; above 1 it is flagged (:class:`actuator_design.domain.physiology.efficiency.Efficiency`).
"""

from __future__ import annotations

import numpy as np

from actuator_design.domain.physiology.efficiency import Efficiency
from actuator_design.errors import ValidationError


def pneumatic_input_energy(pressure_pa, *, volume_m3=None, flow_m3_s=None, time_s=None) -> float:
    """``∫P dV`` [J] from gauge pressure [Pa] and supplied volume [m³], or ``∫P Q dt`` from flow [m³/s].

    Raises
    ------
    ValidationError
        Neither or both of volume and flow, flow without time, or arrays of different lengths.
    """
    p = np.asarray(pressure_pa, dtype=float)
    if (volume_m3 is None) == (flow_m3_s is None):
        raise ValidationError("give either the supplied volume (volume_m3) or the volume flow (flow_m3_s)")
    if volume_m3 is not None:
        v = np.asarray(volume_m3, dtype=float)
        if v.shape != p.shape:
            raise ValidationError("pressure and volume have different lengths; give one value per sample")
        return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v)))
    if time_s is None:
        raise ValidationError("a volume flow needs the time of each sample (time_s)")
    q, t = np.asarray(flow_m3_s, dtype=float), np.asarray(time_s, dtype=float)
    if not p.shape == q.shape == t.shape:
        raise ValidationError("pressure, flow and time have different lengths; give one value per sample")
    power = p * q
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


def mechanical_efficiency(work_j: float, input_energy_j: float, *, mass_kg: float | None = None,
                          duration_s: float | None = None) -> Efficiency:
    """Net work out / energy in, flagged (and not reported) when above 1 or without input energy.

    Parameters
    ----------
    work_j : float
        Net mechanical work out [J] (e.g. the sum of a work loop's cycles).
    input_energy_j : float
        Energy supplied [J] (e.g. :func:`pneumatic_input_energy`).
    mass_kg : float, optional
        Actuator mass [kg], for the specific work [J/kg] (and, with ``duration_s`` [s], power [W/kg]).
    """
    if mass_kg is not None and not mass_kg > 0:
        raise ValidationError(f"mass {mass_kg!r} kg is not positive; give the actuator's mass in kg")
    flag = None
    if not input_energy_j > 0:
        flag = f"no input energy ({input_energy_j:.4g} J): check the pressure and volume channels and their signs"
    elif work_j > input_energy_j:
        flag = (f"output work {work_j:.4g} J exceeds the input energy {input_energy_j:.4g} J (efficiency "
                f"{work_j / input_energy_j:.3g} > 1 is impossible): check channels, units, signs and gear ratio")
    specific_work = work_j / mass_kg if mass_kg else None
    specific_power = specific_work / duration_s if specific_work is not None and duration_s else None
    return Efficiency(work_j=float(work_j), input_energy_j=float(input_energy_j),
                      efficiency=None if flag else float(work_j / input_energy_j), flag=flag,
                      specific_work_j_kg=specific_work, specific_power_w_kg=specific_power)
