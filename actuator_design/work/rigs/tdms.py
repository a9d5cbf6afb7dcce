"""Reader for National Instruments TDMS files (LabVIEW rigs), with npTDMS.

Every channel of every group is a rig channel, named by its channel name (``group/channel`` when two
groups share a channel name). The unit comes from the channel property ``unit_string`` (the LabVIEW and
DAQmx convention); the sample rate from ``wf_increment`` (seconds per sample) and the time of the first
sample from ``wf_start_offset`` [s] when the channels are waveforms. File and group properties are kept
as header fields. Data are read slice by slice from disk.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from actuator_design.errors import InputFileError
from actuator_design.work.rigs.source import Channel, FileProbe, RawChunk, RigSource, row_locator

READER = "tdms"
READER_VERSION = "1"


def sniff(probe: FileProbe) -> bool:
    """True when the file starts with the TDMS lead-in tag ``TDSm``."""
    return probe.head.startswith(b"TDSm")


def _plain(value):
    """A JSON-ready version of a TDMS property value."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    if isinstance(value, float):
        return value if np.isfinite(value) else None
    return str(value)


def _quiet_nptdms_console() -> None:
    """npTDMS prints its log ("Last segment metadata is incomplete") with a console handler of its
    own; switch that off so the records reach the root logger, and from there the tool's warnings
    bridge (:mod:`actuator_design.warnings_bridge`), instead of stderr."""
    import logging

    try:
        from nptdms.log import log_manager
    except ImportError:  # a future npTDMS without it logs through logging alone
        return
    log_manager.console_handler.setLevel(logging.CRITICAL + 1)


def _open(path):
    from nptdms import TdmsFile

    _quiet_nptdms_console()
    try:
        return TdmsFile.open(path)
    except Exception as exc:  # npTDMS raises ValueError, KeyError, struct.error, ... on broken files
        raise InputFileError(f"not a readable TDMS file ({type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:80]}); re-export it from LabVIEW",
                             source=path) from None


def open_source(probe: FileProbe) -> RigSource:
    """Open a TDMS file: channels with units, properties, waveform sample rate.

    Parameters
    ----------
    probe : FileProbe

    Returns
    -------
    RigSource

    Raises
    ------
    InputFileError
        A broken file, or one without channels.
    """
    source = probe.path
    tdms = _open(source)
    try:
        header = {f"file.{k}": _plain(v) for k, v in tdms.properties.items()}
        entries = []
        for group in tdms.groups():
            header.update({f"{group.name}.{k}": _plain(v) for k, v in group.properties.items()})
            for channel in group.channels():
                entries.append((group.name, channel.name, dict(channel.properties), channel.dtype,
                                len(channel)))
    except InputFileError:
        raise
    except Exception as exc:  # metadata of a damaged segment surfaces while listing
        raise InputFileError(f"TDMS metadata cannot be read ({type(exc).__name__}); re-export the file",
                             source=source) from None
    finally:
        tdms.close()
    if not entries:
        raise InputFileError("TDMS file holds no channels; record the rig channels into a group",
                             source=source)
    counts: dict[str, int] = {}
    for _, name, *_ in entries:
        counts[name] = counts.get(name, 0) + 1
    channels, paths, lengths, increments, offsets = [], {}, {}, set(), set()
    for position, (group, name, props, dtype, length) in enumerate(entries, start=1):
        label = name if counts[name] == 1 else f"{group}/{name}"
        unit = props.get("unit_string")
        unit = str(unit).strip() if unit is not None and str(unit).strip() else None
        numeric = np.issubdtype(np.dtype(dtype), np.number) if dtype is not None else False
        channels.append(Channel(name=label, unit=unit, label=label, position=position,
                                kind="input" if numeric else "other"))
        paths[label] = (group, name)
        lengths[label] = length
        if "wf_increment" in props:
            try:
                increments.add(float(props["wf_increment"]))
            except (TypeError, ValueError):
                pass
            try:
                offsets.add(float(props.get("wf_start_offset", 0.0)))
            except (TypeError, ValueError):
                pass
    sample_rate = None
    if len(increments) == 1:
        increment = increments.pop()
        if np.isfinite(increment) and increment > 0:
            sample_rate = 1.0 / increment
    start_time, notes = 0.0, []
    finite_offsets = {o for o in offsets if np.isfinite(o)}
    if len(finite_offsets) == 1:
        start_time = finite_offsets.pop()
    elif len(finite_offsets) > 1:
        listed = ", ".join(f"{o:g}" for o in sorted(finite_offsets))
        notes.append(f"waveform channels start at different times (wf_start_offset {listed} s); a time axis "
                     "derived from the sample rate starts at 0 s: map a time channel to align them")

    def read_chunks(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        sizes = {lengths[n] for n in names}
        if len(sizes) > 1:
            detail = ", ".join(f"{n}: {lengths[n]}" for n in names)
            raise InputFileError(f"mapped channels have different lengths ({detail}); map channels "
                                 "recorded together", source=source)
        total = sizes.pop() if sizes else 0
        tdms_file = _open(source)
        try:
            for start in range(0, total, chunksize):
                stop = min(start + chunksize, total)
                data = {}
                for n in names:
                    group, name = paths[n]
                    values = tdms_file[group][name][start:stop]
                    try:
                        data[n] = np.asarray(values, dtype=np.float64)
                    except (TypeError, ValueError):
                        raise InputFileError(f"channel '{n}' holds non-numeric data; map a numeric "
                                             "channel", source=source, where=f"channel '{n}'") from None
                yield RawChunk(data=data, start_row=start, locate=row_locator(start, first=0,
                                                                                  prefix="sample"))
        except InputFileError:
            raise
        except Exception as exc:  # truncated segments surface while reading data
            raise InputFileError(f"TDMS data cannot be read ({type(exc).__name__}); the file is damaged "
                                 "or truncated, re-export it", source=source) from None
        finally:
            tdms_file.close()

    return RigSource(probe=probe, format=READER, reader_version=READER_VERSION, channels=channels,
                     header=header, read_chunks=read_chunks, sample_rate_hz=sample_rate,
                     start_time_s=start_time, notes=notes)
