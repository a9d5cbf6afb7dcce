"""A rig file opened once, for callers that decide from its columns how to read it.

The pipeline (:mod:`actuator_design.work.bench_fit`) streams a table of points chunk by chunk into the
fits and reads a recording whole for extraction, both from one parse of the file.
"""

from __future__ import annotations

from functools import lru_cache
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

        chunks = list(self.chunks)
        if len(chunks) == 1:
            table = _frame(chunks[0].data, self.columns)
        else:
            frames = [pd.DataFrame(chunk.data, columns=self.columns, copy=False) for chunk in chunks]
            if not frames:
                frames = [pd.DataFrame({c: np.empty(0) for c in self.columns})]
            table = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
        table.attrs = {tidy.ATTRS_KEY: tidy.copy_metadata(self.metadata)}
        return table


@lru_cache(maxsize=64)
def _column_index(columns: tuple[str, ...]):
    import pandas as pd

    return pd.Index(list(columns))


def _frame(data: dict, columns: list[str]):
    """``data`` (tidy column -> array, in ``columns`` order) as a DataFrame: float columns in one
    block, built from one 2-D array (pandas' column-by-column construction costs more than the copy)."""
    import pandas as pd

    arrays = [data[c] for c in columns]
    if any(a.dtype != np.float64 for a in arrays):
        return pd.DataFrame(data, columns=columns, copy=False)
    # A view of the cached (immutable) column labels: a name set on one table's columns stays there.
    return pd.DataFrame(np.vstack(arrays).T, columns=_column_index(tuple(columns)).view(), copy=False)


def open_bench(path, *, chunksize: int = DEFAULT_CHUNKSIZE, format=None, mapping=None,
               profile=None, sha256: str | None = None) -> BenchStream:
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
    sha256 : str, optional
        The SHA-256 of the one file ``path`` names, when the caller has it (recorded in the
        metadata; the file is not hashed again).

    Returns
    -------
    BenchStream
    """
    prepared, metadata = prepare(path, format=format, mapping=mapping, profile=profile, sha256=sha256)
    attrs = {tidy.ATTRS_KEY: {"activation_unit": metadata.get("activation_unit")}}
    chunks = (tidy.TidyChunk(data, attrs) for data, _ in _stream_arrays(prepared, chunksize))
    return BenchStream(output_columns(prepared), metadata, chunks)


__all__ = ["BenchStream", "open_bench"]
