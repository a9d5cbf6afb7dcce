"""Domain objects: the literature database, envelopes and their bands, result objects.

Frozen dataclasses with ``to_dict()`` methods returning JSON-ready plain Python, used by both the
JSON output of the CLI and the report.
"""
