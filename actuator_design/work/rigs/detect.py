"""Choose the reader for a file from its content; ``--reader`` (or a profile's ``format``) overrides.

Binary formats are recognized by their magic bytes (parquet ``PAR1``, TDMS ``TDSm``, xlsx = zip with
``xl/workbook.xml``), text formats by their first line (Aurora ``DMC... Data File``) or their layout
(Bluehill: parameter block, names row, ``(unit)`` row); any other text table goes to the generic CSV
reader. The file name extension is not trusted.
"""

from __future__ import annotations

from actuator_design.errors import InputFileError, UsageError
from actuator_design.work.rigs import aurora_ddf, bluehill_csv, csv_generic, parquet, tdms, xlsx
from actuator_design.work.rigs.source import FileProbe

READERS = {
    aurora_ddf.READER: aurora_ddf,
    bluehill_csv.READER: bluehill_csv,
    csv_generic.READER: csv_generic,
    xlsx.READER: xlsx,
    tdms.READER: tdms,
    parquet.READER: parquet,
}

#: Short names accepted by ``--reader``.
ALIASES = {"aurora": "aurora_ddf", "ddf": "aurora_ddf", "dmc": "aurora_ddf", "csv": "csv_generic",
           "tidy": "csv_generic", "bluehill": "bluehill_csv", "instron": "bluehill_csv",
           "excel": "xlsx", "labview": "tdms", "pq": "parquet"}

_OTHER_MAGIC = {
    b"\xd0\xcf\x11\xe0": "a legacy Excel .xls (OLE) file; save it as .xlsx or CSV",
    b"PK\x03\x04": "a zip archive that is not an xlsx workbook; unpack it or give the rig file itself",
    b"\x89HDF": "an HDF5 file, which is not supported; export the channels as CSV or TDMS",
    b"%PDF": "a PDF document, not rig data; export the data as CSV",
    b"\xff\xfe": "UTF-16 text; re-save the file as UTF-8",
    b"\xfe\xff": "UTF-16 text; re-save the file as UTF-8",
}


def format_name(name: str) -> str:
    """Canonical reader name for a ``--reader`` value.

    Raises
    ------
    UsageError
        The name is not a known format.
    """
    key = name.strip().lower().replace("-", "_")
    key = ALIASES.get(key, key)
    if key not in READERS:
        choices = ", ".join(sorted(set(READERS) | set(ALIASES)))
        raise UsageError(f"unknown format '{name}'; choose one of {choices}")
    return key


def detect_format(probe: FileProbe) -> str:
    """Reader name for the probed file, from its content.

    Parameters
    ----------
    probe : FileProbe

    Returns
    -------
    str
        One of :data:`READERS`.

    Raises
    ------
    InputFileError
        The content is binary and matches no supported format.
    """
    for name in (parquet.READER, tdms.READER, xlsx.READER):
        if READERS[name].sniff(probe):
            return name
    for magic, what in _OTHER_MAGIC.items():
        if probe.head.startswith(magic):
            raise InputFileError(f"file is {what}", source=probe.path)
    if probe.encoding is None:
        raise InputFileError("file holds binary data of no supported format (Aurora .ddf, CSV, Bluehill "
                             "CSV, xlsx, TDMS, parquet); check the file or give --reader",
                             source=probe.path)
    if aurora_ddf.sniff(probe):
        return aurora_ddf.READER
    if bluehill_csv.sniff(probe):
        return bluehill_csv.READER
    return csv_generic.READER
