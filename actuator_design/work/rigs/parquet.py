"""Reader for Apache Parquet tables, streamed by record batches with pyarrow.

Column units come from the field metadata key ``unit`` (as :func:`~actuator_design.work.rigs.save_bench`
writes them), from the column name (``length [mm]``), or from a ``units`` dict (column -> unit) in
schema metadata ``actuator_design`` written by other tools. A tidy table written by this package carries its
metadata as JSON under the schema metadata key ``actuator_design``; it is restored on reading.
"""

from __future__ import annotations

import json
from typing import Iterator

import numpy as np

from actuator_design.errors import InputFileError
from actuator_design.work.rigs import textparse
from actuator_design.work.rigs.source import Channel, FileProbe, RawChunk, RigSource, prefetch, row_locator

READER = "parquet"
READER_VERSION = "1"
METADATA_KEY = b"actuator_design"


def sniff(probe: FileProbe) -> bool:
    """True when the file starts with the parquet magic ``PAR1``."""
    return probe.head.startswith(b"PAR1")


def float64_values(array) -> np.ndarray:
    """A pyarrow array as float64 numpy values (nulls as NaN).

    A float64 array without nulls is viewed in place (read-only, no copy); pyarrow's own
    ``to_numpy`` would import pandas (half a second) even then.
    """
    import pyarrow as pa

    if array.type == pa.float64() and array.null_count == 0:
        return np.frombuffer(array.buffers()[1], dtype=np.float64, count=len(array), offset=array.offset * 8)
    return np.asarray(array.to_numpy(zero_copy_only=False), dtype=np.float64)


def _open(path):
    import pyarrow.parquet as pq

    try:
        return pq.ParquetFile(path)
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ... for broken files
        raise InputFileError(f"not a readable parquet file ({type(exc).__name__}); write it again",
                             source=path) from None


def open_source(probe: FileProbe) -> RigSource:
    """Open a parquet file: channels with units, stored metadata, batch reader.

    Parameters
    ----------
    probe : FileProbe

    Returns
    -------
    RigSource

    Raises
    ------
    InputFileError
        A broken file, duplicate column names.
    """
    import pyarrow as pa

    source = probe.path
    handle = _open(source)
    try:
        schema = handle.schema_arrow
        metadata = schema.metadata or {}
        stored = None
        if METADATA_KEY in metadata:
            try:
                stored = json.loads(metadata[METADATA_KEY])
            except (ValueError, UnicodeDecodeError):
                raise InputFileError("the parquet 'actuator_design' metadata is not valid JSON; write the "
                                     "table again", source=source) from None
        foreign = None
        if stored is not None and not (isinstance(stored, dict) and "schema_version" in stored
                                       and "reader" in stored):
            # Metadata not written by save_bench: kept as a header field; its "units" (column -> unit
            # of the stored values) fill in units the columns do not carry themselves.
            foreign, stored = stored, None
        fallback_units = foreign.get("units") if isinstance(foreign, dict) else None
        fallback_units = fallback_units if isinstance(fallback_units, dict) else {}
        channels, columns, seen = [], {}, {}
        for position, fld in enumerate(schema, start=1):
            name, unit = textparse.split_label(fld.name)
            if fld.metadata and b"unit" in fld.metadata:
                unit = fld.metadata[b"unit"].decode("utf-8", errors="replace") or None
            if unit is None and isinstance(fallback_units.get(fld.name), str):
                unit = fallback_units[fld.name]
            key = name.casefold()
            if key in seen:
                raise InputFileError(f"duplicate column name '{name}' (columns {seen[key]} and {position}); "
                                     "rename one of them", source=source, where=f"column '{name}'")
            seen[key] = position
            numeric = pa.types.is_integer(fld.type) or pa.types.is_floating(fld.type) \
                or pa.types.is_boolean(fld.type)
            channels.append(Channel(name=name, unit=unit, label=fld.name, position=position,
                                    kind="input" if numeric else "other"))
            columns[name] = fld.name
        header = {"num_rows": handle.metadata.num_rows, "num_row_groups": handle.metadata.num_row_groups,
                  "created_by": handle.metadata.created_by}
        if foreign is not None:
            header["actuator_design_metadata"] = foreign
    except InputFileError:
        raise
    except Exception as exc:  # damaged footers surface while reading the schema
        raise InputFileError(f"parquet schema cannot be read ({type(exc).__name__}); write the file again",
                             source=source) from None

    def read_chunks(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        # pyarrow decodes the next batch in the background while the caller uses this one
        return prefetch(_batches(names, chunksize))

    def _batches(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        reader = _open(source)
        start = 0
        try:
            for batch in reader.iter_batches(batch_size=chunksize, columns=[columns[n] for n in names]):
                data = {}
                for n in names:
                    array = batch.column(columns[n])
                    try:
                        data[n] = float64_values(array)
                    except (TypeError, ValueError, pa.ArrowException):
                        raise InputFileError(f"column '{n}' holds non-numeric data ({array.type}); map a "
                                             "numeric column", source=source,
                                             where=f"column '{n}'") from None
                yield RawChunk(data=data, start_row=start, locate=row_locator(start))
                start += batch.num_rows
        except InputFileError:
            raise
        except Exception as exc:  # damaged pages surface while decoding
            raise InputFileError(f"parquet data cannot be read ({type(exc).__name__}); the file is damaged",
                                 source=source) from None

    return RigSource(probe=probe, format=READER, reader_version=READER_VERSION, channels=channels,
                     header=header, read_chunks=read_chunks, stored_metadata=stored)
