"""Muscle-physiology analyses of rig recordings: isometric timing, work loops, activation dynamics,
efficiency.

Public API::

    from actuator_design.work.physiology import (
        isometric_timing, analyze_work_loops, summarize_work_loops, time_correct, fit_activation,
        pneumatic_input_energy, mechanical_efficiency)
"""

from actuator_design.work.physiology.activation_fit import fit_activation
from actuator_design.work.physiology.batch import summarize_work_loops, time_correct
from actuator_design.work.physiology.efficiency import mechanical_efficiency, pneumatic_input_energy
from actuator_design.work.physiology.timing import isometric_timing
from actuator_design.work.physiology.workloop import analyze_work_loops

__all__ = ["isometric_timing", "analyze_work_loops", "summarize_work_loops", "time_correct", "fit_activation",
           "pneumatic_input_energy", "mechanical_efficiency"]
