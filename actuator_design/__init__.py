"""actuator_design: does an artificial muscle behave like skeletal muscle?

Envelope checks, convex fits and design reports after Klute, Czerniecki & Hannaford (2002),
"Artificial Muscles: Actuators for Biorobotic Systems", Int. J. Robotics Research 21(4):295-309.

The package is layered: :mod:`actuator_design.models` (pure curve functions), then
:mod:`actuator_design.domain` (literature database, envelopes, result objects), then
:mod:`actuator_design.work` (rig import, fitting, scoring), then the faces (CLI and report).
Heavy modules are imported lazily so that ``actuator-design --help`` starts instantly.
"""

__version__ = "0.1.0"
