"""Result objects of the muscle-physiology analyses: isometric timing, work loops, activation dynamics.

Each result reports itself: a short ``repr``, ``report()`` (text), ``_repr_html_()``, ``to_dict()`` (the
CLI's ``--json``, with ``schema_version``), ``to_frame()`` (a tidy DataFrame) and ``plot(ax=None)``.
"""

from actuator_design.domain.physiology.activation import (
    ActivationCriterion, ActivationFit, ActivationResult, load_activation_references, muscle_criteria,
)
from actuator_design.domain.physiology.timing import TimingPoint, TimingResult, TrialTiming
from actuator_design.domain.physiology.work_loops import CycleTrace, CycleWork, TrialWorkLoops, WorkLoopResult

__all__ = ["ActivationCriterion", "ActivationFit", "ActivationResult", "load_activation_references",
           "muscle_criteria", "TimingPoint", "TimingResult", "TrialTiming", "CycleTrace", "CycleWork", "TrialWorkLoops",
           "WorkLoopResult"]
