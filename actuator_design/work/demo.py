"""The bundled example campaign (``data/bench/``) as the ``demo`` command runs it.

The campaign's description, ``data/bench/truth.json`` (written by ``data/tools/generate_bench.py``), lists
one variant per actuator (the bare McKibben muscle and the same muscle with a parallel hydraulic
damper), the files recorded for each, and the normalization the campaign was designed with: Lo is
the tested length of maximal active isometric force at the maximal pressure. A McKibben muscle's
force rises monotonically with length, so Lo cannot be found at the vertex of a fitted parabola;
the demo states it, as an experimenter would.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from actuator_design.errors import InputFileError
from actuator_design.resources import data_file

DESCRIPTION = "truth.json"


@dataclass(frozen=True)
class DemoCampaign:
    """One actuator of the example campaign.

    Attributes
    ----------
    name : str
        Report base name (``demo-mckibben-bare``).
    label : str
        Candidate name (``McKibben muscle, bare``).
    title : str
    paths : tuple of pathlib.Path
        Its bench files.
    lo_m : float or None
        The stated optimal length Lo [m].
    display_names : dict
        Path -> ``data/bench/<file>`` for the report's provenance.
    """

    name: str
    label: str
    title: str
    paths: tuple[Path, ...]
    lo_m: float | None = None
    display_names: dict = field(default_factory=dict)


def demo_campaigns() -> tuple[DemoCampaign, ...]:
    """The variants of the bundled campaign, in the order the description lists them.

    Raises
    ------
    InputFileError
        The campaign files are missing or the description cannot be read.
    """
    bench = data_file("bench")
    description = bench / DESCRIPTION
    try:
        doc = json.loads(description.read_text("utf-8"))
        variants = doc["variants"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputFileError(f"the bundled example campaign cannot be read ({type(exc).__name__}); reinstall "
                             "the package", source=f"data/bench/{DESCRIPTION}") from None
    out = []
    for variant, spec in variants.items():
        paths, names = [], {}
        for file_name in spec["files"].values():
            path = Path(str(bench / file_name))
            if not path.is_file():
                raise InputFileError("bundled example file is missing; reinstall the package",
                                     source=f"data/bench/{file_name}")
            paths.append(path)
            names[str(path)] = f"data/bench/{file_name}"
        lo = (spec.get("normalization") or {}).get("lo_m")
        out.append(DemoCampaign(name=f"demo-mckibben-{variant}", label=f"McKibben muscle, {variant}",
                                title=f"Design report: McKibben muscle, {variant} (synthetic example campaign)",
                                paths=tuple(paths), lo_m=None if lo is None else float(lo), display_names=names))
    return tuple(out)


__all__ = ["DemoCampaign", "demo_campaigns"]
