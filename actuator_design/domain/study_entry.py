"""One recording of a study: its file and the labels that place it in the campaign."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class StudyEntry:
    """A recording of a batch study.

    Attributes
    ----------
    file : str
        Path of the rig file.
    actuator : str
        Actuator id (the unit whose curves are pooled).
    condition : str
        Test condition (a supply pressure, a drive voltage, ...); recordings of one actuator and one
        condition are fitted together.
    trial : str
        The recording's label within its group (a protocol and repeat, e.g. ``isometric-2``).
    line : int or None
        Line of the manifest the entry came from (for messages), None for directories and globs.
    lo_m : float or None
        The actuator's Lo [m] for this recording's group (the manifest's ``lo_mm``); None: the study's.
    """

    file: str
    actuator: str
    condition: str = ""
    trial: str = ""
    line: int | None = None
    lo_m: float | None = None

    @property
    def group(self) -> tuple[str, str]:
        """``(actuator, condition)``: the pooled group."""
        return self.actuator, self.condition

    def to_dict(self) -> dict:
        """The entry as plain values."""
        return asdict(self)


__all__ = ["StudyEntry"]
