"""actuator_design: does an artificial muscle behave like skeletal muscle?

Envelope checks, convex fits and design reports after Klute, Czerniecki & Hannaford (2002),
"Artificial Muscles: Actuators for Biorobotic Systems", Int. J. Robotics Research 21(4):295-309.

The Python API (:mod:`actuator_design.api`) is here at the top level, imported on first use so that
``import actuator_design`` and ``actuator-design --help`` stay fast::

    import actuator_design as ad
    fit = ad.fit("holds.csv", lo=0.3)          # SI: lengths in m, forces in N, velocities in m/s
    ad.check(fit).report()

The package is layered: :mod:`actuator_design.models` (pure curve functions), then
:mod:`actuator_design.domain` (literature database, envelopes, result objects), then
:mod:`actuator_design.work` (rig import, extraction, fitting, scoring, the pipeline), then the faces
(the CLI, the report and the Python API).
"""

__version__ = "0.1.0"

#: The public API: name -> (module, attribute), imported lazily.
_API = {name: ("actuator_design.api", name) for name in (
    "assess", "check", "envelope", "extract", "fit", "fit_force_length", "fit_force_velocity", "literature",
    "predict_design", "read_rig", "search_designs", "study", "write_report")}
_API.update({
    "isometric_timing": ("actuator_design.work.physiology", "isometric_timing"),
    "analyze_work_loops": ("actuator_design.work.physiology", "analyze_work_loops"),
    "fit_activation": ("actuator_design.work.physiology", "fit_activation"),
    "PipelineOptions": ("actuator_design.work.options", "PipelineOptions"),
})

__all__ = ["__version__", *sorted(_API)]


def __getattr__(name: str):
    """Import an API function on first use (PEP 562)."""
    if name not in _API:
        raise AttributeError(f"module 'actuator_design' has no attribute {name!r}")
    import importlib

    module, attribute = _API[name]
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))
