"""From raw rig time series to steady-state force-length and force-velocity points.

Trials are found from ``trial`` ids, the Aurora protocol array or the stim channel (explicit windows
override, :mod:`.trials`); each trial gives one point: isometric plateau force with passive
subtraction (:mod:`.isometric`), quick-release velocity over the constant-force phase
(:mod:`.isotonic`), or ramp force at a chosen length (:mod:`.isovelocity`).

Public API::

    from actuator_design.work.extract import points_from_rigs, points_from_table, ExtractSettings
"""

from actuator_design.domain.points import BenchPoint
from actuator_design.work.extract.points import (
    PROTOCOL_CHOICES,
    ExtractSettings,
    points_frame,
    points_from_rigs,
    points_from_table,
)

__all__ = ["BenchPoint", "ExtractSettings", "PROTOCOL_CHOICES", "points_frame", "points_from_rigs",
           "points_from_table"]
