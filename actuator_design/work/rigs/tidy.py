"""The tidy bench table: its columns, SI units, validation and metadata.

Every reader ends in the same table, one row per sample:

=============  =============  ==================================================================
column         unit           meaning
=============  =============  ==================================================================
``time``       s              time since the start of the trial
``length``     m              actuator (muscle) length
``force``      N              force
``velocity``   m/s            velocity, shortening positive (Klute/Hill convention)
``activation`` SI of its kind drive: pressure Pa, voltage V, current A, temperature K, ...
``stim``       (none)         stimulus/trigger signal as recorded (Aurora: TTL 0/1)
``trial``      (none)         integer trial id (one per imported file, or the file's own column)
=============  =============  ==================================================================

Only the columns that exist are present, in this order. Metadata travel in
``df.attrs["actuator_design"]`` (see :func:`build_metadata`).
"""

from __future__ import annotations

import copy

import numpy as np

from actuator_design.errors import ValidationError

ATTRS_KEY = "actuator_design"
METADATA_SCHEMA_VERSION = 1
COLUMNS = ("time", "length", "force", "velocity", "activation", "stim", "trial")
#: SI unit each tidy column is stored in; ``None``: any dimension (activation) or no unit.
SI_UNITS = {"time": "s", "length": "m", "force": "N", "velocity": "m/s"}
UNITLESS = ("stim", "trial")
MEASURED = ("length", "force", "velocity")


class TidyChunk:
    """Consecutive rows of a tidy table as numpy arrays: the part of a DataFrame the fits use.

    Parameters
    ----------
    data : dict of str to numpy.ndarray
        Tidy column -> values in SI (equal lengths), in canonical column order.
    attrs : dict
        Metadata, as in ``DataFrame.attrs`` (``{"actuator_design": {...}}``).
    """

    def __init__(self, data: dict[str, np.ndarray], attrs: dict):
        self.data = data
        self.attrs = attrs

    @property
    def columns(self) -> list[str]:
        return list(self.data)

    def __getitem__(self, column: str) -> np.ndarray:
        return self.data[column]

    def __contains__(self, column: str) -> bool:
        return column in self.data

    def __len__(self) -> int:
        return len(next(iter(self.data.values()))) if self.data else 0


def header_label(column: str, activation_unit: str | None) -> str:
    """CSV header of a tidy column: ``length [m]``, ``activation [Pa]``, ``stim``."""
    if column in SI_UNITS:
        return f"{column} [{SI_UNITS[column]}]"
    if column == "activation":
        return f"activation [{activation_unit or 'dimensionless'}]"
    return column


def column_unit(column: str, activation_unit: str | None) -> str | None:
    """SI unit of a tidy column (``None`` for stim and trial)."""
    if column == "activation":
        return activation_unit or "dimensionless"
    return SI_UNITS.get(column)


def ordered(columns) -> list[str]:
    """The tidy columns among ``columns`` in canonical order."""
    present = set(columns)
    return [c for c in COLUMNS if c in present]


def check_values(column: str, values: np.ndarray, *, source, locate, channel: str | None = None) -> None:
    """Refuse NaN or infinite values in a tidy column, naming the first offending row.

    Raises
    ------
    ValidationError
        A missing (empty/NaN) or infinite value.
    """
    bad = ~np.isfinite(values)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        what = "missing value (empty cell or NaN)" if np.isnan(values[i]) else f"infinite value {values[i]}"
        name = f"'{column}'" if channel in (None, column) else f"'{channel}' (mapped to {column})"
        raise ValidationError(f"{what} in column {name}; fill the cell or delete the row (a truncated "
                              "last line also causes this)", source=source,
                              where=f"{locate(i)}, column {name}")


#: Largest trial id magnitude: float64 holds every whole number up to 2**53.
MAX_TRIAL_ID = 2 ** 53


def check_trial_ids(values: np.ndarray, *, source, locate) -> np.ndarray:
    """Trial ids as int64; refuse non-integer ids and ids beyond 2**53 in magnitude.

    Trial ids arrive as float64, which holds every whole number only up to 2**53; larger ids could
    not be told apart (and beyond int64 they would all become one id, merging every trial).

    Raises
    ------
    ValidationError
        A trial id is not a whole number, or too large.
    """
    bad = values != np.round(values)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValidationError(f"trial id {values[i]} is not a whole number; number the trials 1, 2, 3, ...",
                              source=source, where=f"{locate(i)}, column 'trial'")
    huge = np.abs(values) > MAX_TRIAL_ID
    if huge.any():
        i = int(np.flatnonzero(huge)[0])
        raise ValidationError(f"trial id {values[i]:.17g} is larger than {MAX_TRIAL_ID} (2**53); number the "
                              "trials 1, 2, 3, ...", source=source, where=f"{locate(i)}, column 'trial'")
    return values.astype(np.int64)


class TimeOrder:
    """Checks that time increases strictly within each trial, across chunks.

    Parameters
    ----------
    source : path-like
        Named in the message.
    """

    def __init__(self, source):
        self.source = source
        self.last: dict[int, float] = {}

    def check(self, time: np.ndarray, trial: np.ndarray | None, locate) -> None:
        """Raise :class:`ValidationError` at the first sample whose time does not exceed the previous.

        Parameters
        ----------
        time : numpy.ndarray
            Times of this chunk [s].
        trial : numpy.ndarray or None
            Trial ids of this chunk (``None``: one trial).
        locate : callable
            Row index within the chunk to a place in the file.
        """
        if len(time) == 0:
            return
        if trial is None:                        # one trial: every row, in order
            self._check_trial(0, time, None, locate)
            return
        for trial_id in np.unique(trial):
            idx = np.flatnonzero(trial == trial_id)
            self._check_trial(int(trial_id), time[idx], idx, locate)

    def _check_trial(self, trial_id: int, t: np.ndarray, idx: np.ndarray | None, locate) -> None:
        """Check the times ``t`` [s] of one trial, rows ``idx`` of the chunk (None: all), after its
        earlier rows."""
        previous = self.last.get(trial_id, -np.inf)
        steps = np.diff(np.concatenate(([previous], t)))
        bad = np.flatnonzero(steps <= 0)
        if bad.size:
            k = int(bad[0])
            before = previous if k == 0 else t[k - 1]
            raise ValidationError(f"time does not increase ({t[k]:.9g} s after {before:.9g} s); sort the "
                                  "rows by time, or give each repeated run its own trial id",
                                  source=self.source, where=locate(k if idx is None else int(idx[k])))
        self.last[trial_id] = float(t[-1])


def build_metadata(*, source: str, sha256: str, reader: str, reader_version: str,
                   sample_rate_hz: float | None, sample_rate_source: str | None, calibration,
                   header: dict, protocol: list, units: dict, activation_unit: str | None,
                   mapping: list, time_source: str | None, notes: list, trial: int | None = None) -> dict:
    """Metadata of one imported file, JSON-ready.

    Returns
    -------
    dict
        Keys: ``schema_version``, ``source`` (file name), ``sha256``, ``reader``, ``reader_version``,
        ``sample_rate_hz``, ``sample_rate_source``, ``calibration``, ``header`` (the rig's own header
        fields), ``protocol`` (list of dicts), ``units`` (tidy column -> unit it came in),
        ``activation_unit`` (SI unit of the activation column), ``mapping`` (channel -> column, with
        gear ratio, zero offset and sign), ``time_source``, ``notes``; ``trial`` when assigned.
    """
    meta = {"schema_version": METADATA_SCHEMA_VERSION, "source": source, "sha256": sha256,
            "reader": reader, "reader_version": reader_version, "sample_rate_hz": sample_rate_hz,
            "sample_rate_source": sample_rate_source, "calibration": calibration, "header": header,
            "protocol": protocol, "units": units, "activation_unit": activation_unit,
            "mapping": mapping, "time_source": time_source, "notes": notes}
    if trial is not None:
        meta["trial"] = trial
    return meta


_ATOMS = (str, int, float, bool, type(None))


def copy_metadata(meta: dict) -> dict:
    """A deep copy of metadata, as :func:`copy.deepcopy` makes it (shared parts stay shared), faster:
    the JSON containers (dict, list) are copied here, only other objects go to :func:`copy.deepcopy`.

    Parameters
    ----------
    meta : dict

    Returns
    -------
    dict
    """
    return _copied(meta, {})


def _copied(value, memo: dict):
    if type(value) in _ATOMS:
        return value
    found = memo.get(id(value))
    if found is not None:
        return found
    if type(value) is dict:
        out = memo[id(value)] = {}
        for key, item in value.items():
            out[key if type(key) in _ATOMS else _copied(key, memo)] = \
                item if type(item) in _ATOMS else _copied(item, memo)
        return out
    if type(value) is list:
        out = memo[id(value)] = []
        out.extend(item if type(item) in _ATOMS else _copied(item, memo) for item in value)
        return out
    return copy.deepcopy(value, memo)


def combine_metadata(parts: list[dict]) -> dict:
    """Metadata of several files imported as trials of one table.

    The result has the keys of :func:`build_metadata`; a value shared by every file is kept, a value
    that differs becomes ``None`` (``source`` lists the file names). Each file's full metadata is under
    ``trials``, in trial order.
    """
    if len(parts) == 1:
        return {**parts[0], "trials": [parts[0]]}
    combined = {}
    for key in parts[0]:
        values = [p.get(key) for p in parts]
        combined[key] = values[0] if all(v == values[0] for v in values) else None
    combined["source"] = ", ".join(p["source"] for p in parts)
    combined.pop("trial", None)
    combined["trials"] = parts
    return combined
