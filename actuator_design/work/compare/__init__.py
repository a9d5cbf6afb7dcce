"""Comparator: score candidate actuators against an envelope (parameter bounds, curve bands,
eccentric branch, physical sanity), one candidate at a time or many parameter sets at once.

Entry points: :func:`~actuator_design.work.compare.score.score_candidate` and
:func:`~actuator_design.work.compare.vectorized.score_parameter_sets`.
"""

from actuator_design.work.compare.settings import CompareSettings

__all__ = ["CompareSettings"]
