"""Mechanical efficiency of an actuator: net mechanical work out over the energy put in.

An efficiency above 1 means the output work exceeds the input energy: impossible, so it is flagged and
never reported as a result (``efficiency`` is None and ``flag`` says why).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Efficiency:
    """Net work [J], input energy [J], efficiency (None when flagged), and the mass-specific figures.

    Attributes
    ----------
    specific_work_j_kg, specific_power_w_kg : float or None
        Work and mean power per kilogram of actuator, when the mass (and the duration) are known.
    flag : str or None
        Why no efficiency is reported (output above input, or no input energy).
    """

    work_j: float
    input_energy_j: float
    efficiency: float | None
    flag: str | None
    specific_work_j_kg: float | None
    specific_power_w_kg: float | None

    def __repr__(self) -> str:
        value = f"{self.efficiency:.1%}" if self.efficiency is not None else f"FLAGGED ({self.flag})"
        return f"<Efficiency {value}>"

    def to_dict(self) -> dict:
        return {"work_j": self.work_j, "input_energy_j": self.input_energy_j, "efficiency": self.efficiency,
                "flag": self.flag, "specific_work_j_kg": self.specific_work_j_kg,
                "specific_power_w_kg": self.specific_power_w_kg}

    def report(self) -> str:
        """One line: the efficiency, or the flag instead of it, and the specific work and power."""
        head = (f"efficiency {self.efficiency:.1%} ({self.work_j:.4g} J out of {self.input_energy_j:.4g} J)"
                if self.efficiency is not None else f"no efficiency: {self.flag}")
        extra = [f"specific work {self.specific_work_j_kg:.4g} J/kg" if self.specific_work_j_kg is not None else "",
                 f"specific power {self.specific_power_w_kg:.4g} W/kg" if self.specific_power_w_kg is not None else ""]
        return "; ".join([head] + [e for e in extra if e])
