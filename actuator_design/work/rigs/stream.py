"""A rig file opened once, for callers that decide from its columns how to read it.

The pipeline (:mod:`actuator_design.work.bench_fit`) streams a table of points chunk by chunk into the
fits and reads a recording whole for extraction, both from one parse of the file.
"""

from __future__ import annotations

import copy
from typing import Iterator

import numpy as np

from actuator_design.work.rigs import tidy
from actuator_design.work.rigs.bench import DEFAULT_CHUNKSIZE, _stream_arrays, output_columns, prepare


class BenchStream:
    """A rig file opened once: its tidy columns and full metadata now, its rows as they are read.

    Attributes
    ----------
    columns : list of str
        The tidy columns the chunks carry, in canonical order.
    metadata : dict
        The metadata :func:`read_bench` stores in ``attrs["actuator_design"]``.
    chunks : iterator of TidyChunk
        The validated rows in SI, read lazily (once).
    """

    def __init__(self, columns: list[str], metadata: dict, chunks: Iterator[tidy.TidyChunk]):
        self.columns = columns
        self.metadata = metadata
        self.chunks = chunks

    def table(self):
        """The remaining rows as one pandas DataFrame with the metadata in ``attrs`` (as :func:`read_bench`)."""
        import pandas as pd

        frames = [pd.DataFrame(chunk.data, columns=self.columns, copy=False) for chunk in self.chunks]
        if not frames:
            frames = [pd.DataFrame({c: np.empty(0) for c in self.columns})]
        table = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
        table.attrs = {tidy.ATTRS_KEY: copy.deepcopy(self.metadata)}
        return table


def open_bench(path, *, chunksize: int = DEFAULT_CHUNKSIZE, format=None, mapping=None,
               profile=None) -> BenchStream:
    """Open a rig file (or several, as trials) once, for a caller that decides from its columns.

    The pipeline streams a table of points chunk by chunk into the fits and reads a recording (a
    ``time`` column) whole for extraction; both from one parse. The rows, values, checks and messages
    are those of :func:`read_bench`.

    Parameters
    ----------
    path : path-like or sequence of path-like
    chunksize : int
        Rows per chunk.
    format, mapping, profile
        See :func:`read_bench`.
    Returns
    -------
    BenchStream
    """
    prepared, metadata = prepare(path, format=format, mapping=mapping, profile=profile)
    attrs = {tidy.ATTRS_KEY: {"activation_unit": metadata.get("activation_unit")}}
    chunks = (tidy.TidyChunk(data, attrs) for data, _ in _stream_arrays(prepared, chunksize))
    return BenchStream(output_columns(prepared), metadata, chunks)


__all__ = ["BenchStream", "open_bench"]
