"""Design reports: one assessment rendered as a self-contained HTML file and a PDF.

:func:`actuator_design.report.render.render_report` builds both documents in memory from an
:class:`~actuator_design.domain.assessment.Assessment`; the CLI writes them atomically.
"""
