"""Design mode: predict a McKibben muscle's curves from its construction, score them against the
envelope, and search a space of designs for the best-scoring one.

Entry points: :func:`~actuator_design.work.design.predict.predict_design` (one design file) and
:func:`~actuator_design.work.design.search.search_designs` (a SPACE.toml).
"""
