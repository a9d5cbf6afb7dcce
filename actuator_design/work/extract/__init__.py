"""From raw rig time series to steady-state force-length and force-velocity points.

Trials are found from ``trial`` ids, the Aurora protocol array or the stim channel (explicit windows
override, :mod:`.trials`); each trial's protocol is decided from evidence (:mod:`.points`) and each
gives one point: isometric plateau force with passive subtraction (:mod:`.isometric`), the plateau or
peak of a twitch or tetanus minus its baseline (:mod:`.stimulated`), quick-release velocity over the
constant-force phase (:mod:`.isotonic`), or ramp force at a chosen length (:mod:`.isovelocity`).
Work loops are recognized and skipped (:mod:`.motion`).

Public API::

    from actuator_design.work.extract import extract_rigs, points_from_rigs, points_from_table, ExtractSettings
"""

from actuator_design.domain.points import BenchPoint, Extraction, SkippedTrial
from actuator_design.work.extract.points import (
    PROTOCOL_CHOICES,
    ExtractSettings,
    diagnostics_frame,
    extract_rigs,
    extract_table,
    points_frame,
    points_from_rigs,
    points_from_table,
)

__all__ = ["BenchPoint", "Extraction", "ExtractSettings", "PROTOCOL_CHOICES", "SkippedTrial", "diagnostics_frame",
           "extract_rigs",
           "extract_table", "points_frame", "points_from_rigs", "points_from_table"]
