"""pandas DataFrames from a notebook read as rig files are: the same mapping, units and checks.

A DataFrame becomes a :class:`~actuator_design.work.rigs.source.RigSource` whose channels are its
columns, so the rig mapping (:mod:`.mapping`: default names such as ``pressure`` for activation,
``--map`` items, rig profiles) and the unit conversion (pint, once) are exactly those of a CSV with
the same header. Units come from the column labels (``length [mm]``, ``force (N)``,
``velocity / mm/s``); a table :func:`~actuator_design.work.rigs.read_bench` made is already tidy and
in SI and is used as it is. A measured column without a unit is refused unless the caller states
``units="SI"``: millimetres are never silently read as metres.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from actuator_design.errors import UnitError, ValidationError
from actuator_design.work.rigs import textparse, tidy
from actuator_design.work.rigs.source import Channel, FileProbe, RawChunk, RigSource, row_locator

READER = "dataframe"
READER_VERSION = "1"
CHUNK_ROWS = 1 << 16


@dataclass(frozen=True)
class FrameProbe(FileProbe):
    """The facts of a DataFrame input: its name, in-memory size and a SHA-256 of its contents."""

    digest: str = ""

    @property
    def sha256(self) -> str:
        """SHA-256 of the frame's values (pandas' row hashes), for provenance."""
        return self.digest


def is_tidy(frame) -> bool:
    """True for a table :func:`~actuator_design.work.rigs.read_bench` made (tidy, SI, metadata in attrs)."""
    meta = frame.attrs.get(tidy.ATTRS_KEY) if hasattr(frame, "attrs") else None
    return isinstance(meta, dict) and "units" in meta and "reader" in meta


def _channels(frame, units: str | None) -> tuple[list[Channel], dict]:
    """Channels of the columns (``units="SI"`` gives unit-less tidy columns their SI unit) and name -> column."""
    import pandas as pd

    channels, columns = [], {}
    for position, label in enumerate(frame.columns, start=1):
        name, unit = textparse.split_label(str(label))
        if unit is None and units == "SI" and name.strip().lower() in tidy.SI_UNITS:
            unit = tidy.SI_UNITS[name.strip().lower()]
        numeric = pd.api.types.is_numeric_dtype(frame[label])
        channels.append(Channel(name=name, unit=unit, label=str(label), position=position,
                                kind="input" if numeric else "other"))
        columns[name] = label
    return channels, columns


def frame_source(frame, *, name: str = "DataFrame", units: str | None = None) -> RigSource:
    """A DataFrame as a rig source (channels = columns, read in chunks of :data:`CHUNK_ROWS`)."""
    import pandas as pd

    channels, columns = _channels(frame, units)

    def read_chunks(names: list[str], chunksize: int):
        for start in range(0, len(frame), chunksize):
            block = frame.iloc[start:start + chunksize]
            data = {n: np.asarray(pd.to_numeric(block[columns[n]], errors="coerce"), dtype=float) for n in names}
            yield RawChunk(data=data, start_row=start, locate=row_locator(start))

    digest = hashlib.sha256(pd.util.hash_pandas_object(frame, index=False).to_numpy().tobytes()).hexdigest()
    probe = FrameProbe(path=Path(name), size=int(frame.memory_usage(index=False, deep=False).sum()), head=b"",
                       encoding=None, digest=digest)
    return RigSource(probe=probe, format=READER, reader_version=READER_VERSION, channels=channels,
                     header={"rows": len(frame)}, read_chunks=read_chunks)


def tidy_frame(frame, *, units: str | None = None, mapping=None, profile=None, source: str = "DataFrame"):
    """A DataFrame as a tidy table in SI with its metadata, mapped as a rig file with that header is.

    Parameters
    ----------
    frame : pandas.DataFrame
        Columns with their units in the labels (``length [mm]``, ``force [N]``, ``pressure [kPa]``).
    units : {None, "SI"}
        ``"SI"`` states that tidy-named columns without a unit (``length``, ``force``, ``velocity``,
        ``time``) are in SI.
    mapping, profile
        As for :func:`~actuator_design.work.rigs.read_bench`.
    source : str
        The name messages and provenance give the table.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    UnitError
        A measured column without a unit (and no ``units="SI"``), an unknown or wrong-dimension unit.
    ValidationError
        No length or force channel, or a missing or infinite value.
    """
    from actuator_design.work.rigs import mapping as mapping_mod
    from actuator_design.work.rigs.bench import DEFAULT_CHUNKSIZE, _prepare_source, _stream_arrays
    from actuator_design.work.rigs.stream import BenchStream

    if is_tidy(frame):
        return frame
    if units not in (None, "SI"):
        raise ValidationError(f"units={units!r} is not understood; give units=\"SI\" or label the columns with "
                              "their units", source=source)
    rig = frame_source(frame, name=source, units=units)
    profile_obj = mapping_mod.coerce_profile(profile)
    try:
        plan = mapping_mod.resolve(rig, mapping=mapping, profile=profile_obj)
    except UnitError as exc:
        raise UnitError(f"{exc.message}; for a DataFrame whose values are SI, pass units=\"SI\"",
                        source=exc.source, where=exc.where) from None
    prepared = _prepare_source(rig, plan, None)
    chunks = (tidy.TidyChunk(data, {}) for data, _ in _stream_arrays([prepared], DEFAULT_CHUNKSIZE))
    return BenchStream(plan.tidy_columns(), prepared.metadata, chunks).table()


__all__ = ["FrameProbe", "frame_source", "is_tidy", "tidy_frame"]
