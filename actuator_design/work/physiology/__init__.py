"""Muscle-physiology analyses of rig recordings: isometric timing, work loops, activation dynamics.

Public API::

    from actuator_design.work.physiology import isometric_timing
"""

from actuator_design.work.physiology.timing import isometric_timing

__all__ = ["isometric_timing"]
