"""Reader for Aurora Scientific Dynamic Muscle Control (DMC) data files, ``.ddf``.

Layout (tab-separated text; the project README, "Rig files")::

    DMCv5.3 Data File
    Sample Frequency (Hz): 10000
    Reference Area: NaN sq. mm          (Reference Force / Reference Length likewise)
    Calibration Data:
    Channel          AI0  AI1  ...  AO1
    Units            mm   mN   ...
    Scale (units/V)  1.0  500  ...
    Offset (volts)   0.0  0.0  ...
    TADs             0.0  0.0  ...
    Test Comments:
    ...
    Protocol Array:
    0.000000  Stimulus-Twitch  Stimulator  .1,.2
    0.400000  Stop
    Test Data in Volts:
    Sample  AI0  AI1  ...  AO1  Stim
    0       -6.004655  0.446521  ...

The data are volts; the physical value of a calibrated channel is ``(volts + offset) × scale`` in the
channel's unit, applied once here. ``Sample`` is the sample counter (time = sample / rate) and ``Stim``
the stimulator TTL (0/1), both uncalibrated. Each protocol step keeps its raw ``parameter_values`` and,
for the actions whose layout is known, the same values labelled (``parameter_labels``, key = name and
unit; :data:`PARAMETER_LABELS`): ``Stimulus-Train`` is offset [s], pulse frequency [Hz], pulse width
[ms], pulses per train and train (cycle) frequency [Hz] (the fourth value is a pulse count, not a
duration); ``Stimulus-Tetanus`` offset [s], frequency [Hz], pulse width [ms], duration [s];
``Stimulus-Twitch`` offset [s], pulse width [ms]; ``Sine Wave`` frequency [Hz], amplitude [mm],
cycles; ``Ramp`` length [mm], duration [s]; ``Step`` length [mm]. DMC ends a recording with one row of exact zeros in every
channel (the workloopR sample files all do); that row is not a sample and is dropped, with a note.
"""

from __future__ import annotations

import math
import re
from typing import Iterator

import numpy as np

from actuator_design.errors import InputFileError
from actuator_design.work.rigs import textparse
from actuator_design.work.rigs.source import Channel, FileProbe, RawChunk, RigSource

READER = "aurora_ddf"
READER_VERSION = "1"
_SIGNATURE = re.compile(r"^DMC.*Data File", re.IGNORECASE)
#: Labels of the parameter values of the DMC protocol actions (action name in lower case).
PARAMETER_LABELS = {
    "stimulus-train": ("offset_s", "frequency_hz", "pulse_width_ms", "pulses", "cycle_frequency_hz"),
    "stimulus-tetanus": ("offset_s", "frequency_hz", "pulse_width_ms", "duration_s"),
    "stimulus-twitch": ("offset_s", "pulse_width_ms"),
    "sine wave": ("frequency_hz", "amplitude_mm", "cycles"),
    "ramp": ("length_mm", "duration_s"),
    "step": ("length_mm",),
}
_CALIBRATION_ROWS = {"channel": "channel", "units": "units", "scale": "scale_units_per_volt",
                     "offset": "offset_volts", "tads": "tads"}


def sniff(probe: FileProbe) -> bool:
    """True when the first line is an Aurora DMC signature such as ``DMCv5.3 Data File``."""
    if probe.encoding is None:
        return False
    first = probe.head[:200].decode(probe.encoding, errors="ignore").lstrip("\ufeff").splitlines()
    return bool(first) and bool(_SIGNATURE.match(first[0].strip()))


def _section_indices(lines: list[str], source) -> dict[str, int]:
    marks = {"calibration": "Calibration Data:", "comments": "Test Comments:",
             "protocol": "Protocol Array:", "data": "Test Data in Volts:"}
    found = {}
    for i, line in enumerate(lines):
        for key, mark in marks.items():
            if key not in found and line.strip().lower().startswith(mark.lower().rstrip(":")):
                found[key] = i
    if "data" not in found:
        raise InputFileError("no 'Test Data in Volts:' section in the first part of the file; the file is "
                             "truncated or not a DMC data file (give --reader to choose another reader)",
                             source=source)
    return found


def _parse_header(lines: list[str], stop: int) -> dict:
    header = {"file_version": lines[0].strip().lstrip("\ufeff")}
    for line in lines[1:stop]:
        if ":" in line:
            key, value = line.split(":", 1)
            header[key.strip()] = value.strip()
    return header


def _parse_calibration(lines: list[str], start: int, stop: int, source) -> dict[str, dict]:
    table: dict[str, list[str]] = {}
    for i in range(start + 1, stop):
        cells = lines[i].split("\t")
        label = cells[0].strip().lower()
        key = next((v for k, v in _CALIBRATION_ROWS.items() if label.startswith(k)), None)
        if key:
            table[key] = [c.strip() for c in cells[1:]]
            table.setdefault("_lines", {})[key] = i + 1
    if "channel" not in table:
        return {}
    lines_of = table.pop("_lines")
    calibration = {}
    for k, name in enumerate(table["channel"]):
        if not name:
            continue
        entry = {"units": (table.get("units", []) + [""] * (k + 1))[k] or None}
        for key in ("scale_units_per_volt", "offset_volts", "tads"):
            cells = table.get(key)
            if cells is None:
                continue
            cell = (cells + [""] * (k + 1))[k]
            try:
                entry[key] = float(cell) if cell else None
            except ValueError:
                raise InputFileError(f"calibration value '{cell[:30]}' for channel {name} is not a number; "
                                     "correct the calibration block", source=source,
                                     where=f"line {lines_of[key]}") from None
            if entry[key] is not None and not math.isfinite(entry[key]):
                raise InputFileError(f"calibration value '{cell[:30]}' for channel {name} is not finite; "
                                     "correct the calibration block", source=source,
                                     where=f"line {lines_of[key]}")
        calibration[name] = entry
    return calibration


def _parse_protocol(lines: list[str], start: int, stop: int) -> list[dict]:
    steps = []
    for i in range(start + 1, stop):
        cells = [c.strip() for c in lines[i].split("\t")]
        if not any(cells):
            continue
        cells += [""] * 4
        try:
            wait = float(cells[0])
        except ValueError:
            wait = None
        values = []
        for part in re.split(r"[,\s]+", cells[3]):
            try:
                values.append(float(part))
            except ValueError:
                if part:
                    values = None
                    break
        step = {"wait_s": wait, "action": cells[1], "port": cells[2] or None,
                "parameters": cells[3] or None, "parameter_values": values or []}
        labels = PARAMETER_LABELS.get(cells[1].lower())
        if labels and values:
            step["parameter_labels"] = dict(zip(labels, values))
        extra = [c for c in cells[4:] if c]
        if extra:
            step["extra"] = extra
        steps.append(step)
    return steps


def _ends_with_zero_row(path, n_channels: int) -> bool:
    """True when the last non-blank line is the DMC end-of-record row of exact zeros."""
    with open(path, "rb") as handle:
        handle.seek(0, 2)
        size = handle.tell()
        handle.seek(max(0, size - 8192))
        tail = handle.read().decode("latin-1").splitlines()
    tail = [line for line in tail if line.strip()]
    if not tail:
        return False
    cells = tail[-1].split("\t")
    if len(cells) != n_channels:
        return False
    try:
        return all(float(c) == 0.0 for c in cells[1:]) and float(cells[0]) > 0
    except ValueError:
        return False


def open_source(probe: FileProbe) -> RigSource:
    """Open a DMC ``.ddf`` file: header, calibration, protocol and channels.

    Parameters
    ----------
    probe : FileProbe

    Returns
    -------
    RigSource
        Channels ``Sample`` (index), ``AI*`` (inputs), ``AO*`` (outputs), ``Stim``, with the calibration
        units; chunks hold calibrated values.

    Raises
    ------
    InputFileError
        Missing sections, a header row that is not there, or unparsable calibration numbers.
    """
    source = probe.path
    lines = probe.head_lines()
    if not lines or not _SIGNATURE.match(lines[0].strip().lstrip("\ufeff")):
        raise InputFileError("first line is not a DMC signature like 'DMCv5.3 Data File'; this is not an "
                             "Aurora .ddf file (give --reader to choose another reader)", source=source,
                             where="line 1")
    sections = _section_indices(lines, source)
    ends = sorted(sections.values()) + [len(lines)]

    def section_end(key):
        return next((e for e in ends if e > sections[key]), len(lines)) if key in sections else None

    header = _parse_header(lines, sections.get("calibration", sections["data"]))
    calibration = {}
    if "calibration" in sections:
        calibration = _parse_calibration(lines, sections["calibration"], section_end("calibration"),
                                         source)
    if "comments" in sections:
        comment_lines = lines[sections["comments"] + 1: section_end("comments")]
        header["Test Comments"] = "\n".join(line.rstrip() for line in comment_lines).strip()
    protocol = []
    if "protocol" in sections:
        protocol = _parse_protocol(lines, sections["protocol"], section_end("protocol"))
    sample_rate = None
    rate_text = next((v for k, v in header.items() if k.lower().startswith("sample frequency")), None)
    if rate_text is not None:
        try:
            sample_rate = float(rate_text.split()[0])
        except (ValueError, IndexError):
            sample_rate = None
        if sample_rate is not None and not (np.isfinite(sample_rate) and sample_rate > 0):
            raise InputFileError(f"sample frequency '{rate_text}' is not a positive number; correct the "
                                 "header", source=source)
    names_index = next((i for i in range(sections["data"] + 1, len(lines)) if lines[i].strip()), None)
    if names_index is None:
        raise InputFileError("'Test Data in Volts:' section has no column header; the file is truncated",
                             source=source, where=f"line {sections['data'] + 1}")
    labels = [c.strip() for c in lines[names_index].split("\t")]
    if textparse.is_number(labels[0]):
        raise InputFileError("the data section has no header row like 'Sample AI0 AI1 ... Stim'; add it "
                             "or re-export the file", source=source, where=f"line {names_index + 1}")
    if names_index + 1 >= len(lines) and probe.complete:
        raise InputFileError("header has no data rows after it; the recording is empty or truncated",
                             source=source, where=f"line {names_index + 1}")
    layout = textparse.TableLayout(names_index=names_index, units_index=None, data_index=names_index + 1,
                                   names=labels, units=[None] * len(labels), preamble=[],
                                   delimiter="\t")
    channels = []
    seen = set()
    for k, label in enumerate(labels, start=1):
        if not label:
            label = f"column {k}"
        if label.casefold() in seen:
            raise InputFileError(f"duplicate column name '{label}' in the data header; rename one of them",
                                 source=source, where=f"line {names_index + 1}")
        seen.add(label.casefold())
        cal = calibration.get(label)
        kind = "index" if label.lower() == "sample" else "output" if label.upper().startswith("AO") \
            else "input"
        channels.append(Channel(name=label, unit=cal["units"] if cal else None, label=label, position=k,
                                kind=kind))
    notes = []
    drop_last = _ends_with_zero_row(source, len(channels))
    if drop_last:
        notes.append("dropped the last data row: DMC's end-of-record row of exact zeros in every channel")
    first_data_line = names_index + 2

    def read_chunks(names: list[str], chunksize: int) -> Iterator[RawChunk]:
        pending = None
        for chunk in textparse.read_delimited_chunks(
                source, encoding=probe.encoding, layout=layout, channels=channels, names=list(names),
                chunksize=chunksize, first_data_line=first_data_line, source=source):
            for name in names:
                cal = calibration.get(name)
                if cal and cal.get("scale_units_per_volt") is not None:
                    chunk.data[name] = (chunk.data[name] + (cal.get("offset_volts") or 0.0)) \
                        * cal["scale_units_per_volt"]
            if pending is not None:
                yield pending
            pending = chunk
        if pending is not None:
            if drop_last:
                pending = _drop_trailing_blank_and_last(pending)
            if len(pending):
                yield pending

    return RigSource(probe=probe, format=READER, reader_version=READER_VERSION, channels=channels,
                     header=header, read_chunks=read_chunks, calibration=calibration, protocol=protocol,
                     sample_rate_hz=sample_rate, sample_index="Sample" if "sample" in seen else None,
                     notes=notes)


def _drop_trailing_blank_and_last(chunk: RawChunk) -> RawChunk:
    """Remove trailing blank rows (all NaN) and then the end-of-record row."""
    if not chunk.data:
        return chunk
    stacked = np.vstack(list(chunk.data.values()))
    keep = stacked.shape[1]
    while keep and np.isnan(stacked[:, keep - 1]).all():
        keep -= 1
    keep = max(keep - 1, 0)
    return RawChunk(data={k: v[:keep] for k, v in chunk.data.items()}, start_row=chunk.start_row,
                    locate=chunk.locate)
