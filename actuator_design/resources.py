"""Locate the data files the package ships (the ``data/`` folder of the repository).

In a wheel and in an editable install, ``data/`` is the resource package ``actuator_design.data``
(see ``[tool.setuptools] package-dir`` in pyproject.toml) and is found through
:mod:`importlib.resources`. When the package is imported straight from a clone without installing,
that package does not exist and the folder beside the package directory is used.
"""

from __future__ import annotations

import importlib.resources
from importlib.resources.abc import Traversable
from pathlib import Path


def data_root() -> Traversable:
    """Return the root of the shipped data files.

    Returns
    -------
    importlib.resources.abc.Traversable
        The ``data/`` folder: ``literature/``, ``bench/``.
    """
    try:
        return importlib.resources.files("actuator_design.data")
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / "data"


def data_file(*parts: str) -> Traversable:
    """Return one shipped data file, e.g. ``data_file("literature", "references.bib")``."""
    node = data_root()
    for part in parts:
        node = node / part
    return node
