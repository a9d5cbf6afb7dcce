"""Map rig channels to tidy columns: ``--map`` items, TOML rig profiles, and sensible defaults.

A **rig profile** is a small TOML file, validated with pydantic::

    profile_version = 1
    name = "McKibben bench, 2024"
    format = "csv_generic"          # optional: skip detection
    sample_rate_hz = 1000.0         # optional: when the file does not say
    sheet = "Specimen 2"            # optional: the worksheet of an xlsx workbook (default: the first)
    shortening_velocity = "negative" # the rig records shortening as negative velocity
    protocol = "isotonic"           # optional: every trial's protocol (else decided from the recording)
    levels = [200, 400, 600]        # optional: nominal activation set points ...
    levels_unit = "kPa"             # ... in this unit (each measured level joins the nearest)

    [columns.length]
    channel = "Position"
    unit = "mm"          # optional when the file gives it; overrides the file when set
    gear_ratio = 1.0     # physical = sign × gear_ratio × (raw − zero_offset), in the channel unit
    zero_offset = 0.0
    sign = 1

    [columns.force]
    channel = "Load"

``--map length=AI0 force=AI1 activation=Pressure`` (a unit may follow in brackets, ``force=Load[kN]``)
overrides the profile column by column. Columns left unmapped get a default: a channel named like the
column (``Length``, ``Position``, ``Load``, ``Pressure``, ``Stim``, ...), else the single measured
input channel whose unit has the column's dimension (Aurora: AI0 in mm -> length, AI1 in mN -> force;
AO command channels are passed over). Nothing is mapped by guessing a unit.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal, Mapping

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator
from pydantic import ValidationError as PydanticValidationError

from actuator_design import units as units_mod
from actuator_design.errors import UnitError, UsageError, ValidationError
from actuator_design.toml_text import toml_value
from actuator_design.work.rigs import tidy
from actuator_design.work.rigs.source import RawChunk, RigSource

TidyColumn = Literal["time", "length", "force", "velocity", "activation", "stim", "trial"]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]

#: Channel names (case- and punctuation-insensitive) taken as a tidy column by default.
DEFAULT_NAMES = {
    "time": ("time", "t", "zeit", "elapsedtime", "testtime", "totaltime", "runningtime"),
    "length": ("length", "position", "displacement", "extension", "lengthout", "pos"),
    "force": ("force", "load", "standardforce", "kraft", "tension", "forcein"),
    "velocity": ("velocity", "speed", "shorteningvelocity"),
    "activation": ("activation", "pressure", "voltage", "current", "temperature", "drive"),
    "stim": ("stim", "stimulus", "trigger", "ttl"),
    "trial": ("trial", "trialid", "run"),
}
_MAP_ITEM = re.compile(r"^\s*(?P<column>[A-Za-z_]+)\s*=\s*(?P<channel>.*?)\s*(?:\[(?P<unit>[^\[\]]*)\])?\s*$")


class ColumnSpec(BaseModel):
    """How one tidy column is taken from a rig channel."""

    model_config = ConfigDict(extra="forbid")

    channel: str = Field(min_length=1)
    unit: str | None = None
    gear_ratio: FiniteFloat = 1.0
    zero_offset: FiniteFloat = 0.0
    sign: Literal[1, -1] = 1

    @field_validator("gear_ratio")
    @classmethod
    def _nonzero(cls, value: float) -> float:
        if value == 0:
            raise ValueError("gear_ratio must not be 0")
        return value


class RigProfile(BaseModel):
    """A saved rig profile (see the module docstring for the TOML layout)."""

    model_config = ConfigDict(extra="forbid")

    profile_version: Literal[1] = 1
    name: str | None = None
    description: str | None = None
    format: str | None = None
    sample_rate_hz: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = None
    sheet: Annotated[str, Field(min_length=1)] | None = None
    shortening_velocity: Literal["positive", "negative"] = "positive"
    protocol: Literal["isometric", "isotonic", "isovelocity", "work loop"] | None = None
    levels: list[FiniteFloat] | None = None
    levels_unit: str | None = None
    columns: dict[TidyColumn, ColumnSpec] = Field(default_factory=dict)

    @field_validator("format")
    @classmethod
    def _known_format(cls, value: str | None) -> str | None:
        if value is None:
            return None
        from actuator_design.work.rigs.detect import format_name

        try:
            return format_name(value)
        except UsageError as exc:
            raise ValueError(exc.message) from None


def _pydantic_message(exc: PydanticValidationError) -> tuple[str, str]:
    errors = exc.errors()
    first = errors[0]
    loc = ".".join(str(p) for p in first["loc"]) or "profile"
    got = first.get("input")
    detail = first["msg"]
    if got is not None and not isinstance(got, (dict, list)):
        detail += f" (got {got!r})"
    more = f"; {len(errors) - 1} more problem(s)" if len(errors) > 1 else ""
    return f"field '{loc}'", f"{detail}{more}; fix the field (see 'actuator-design import --help')"


def profile_from_dict(data: Mapping, *, source=None) -> RigProfile:
    """Validate a profile given as a dict.

    Raises
    ------
    ValidationError
        Names the first bad field, the value and the fix.
    """
    try:
        return RigProfile.model_validate(dict(data))
    except PydanticValidationError as exc:
        where, message = _pydantic_message(exc)
        raise ValidationError(message, source=source, where=where) from None


def load_profile(path) -> RigProfile:
    """Read and validate a TOML rig profile.

    Raises
    ------
    InputFileError
        The file is missing or not valid TOML.
    ValidationError
        A field is unknown or has a bad value.
    UnitError
        A unit is unknown or of the wrong dimension for its column.
    """
    from actuator_design.errors import InputFileError

    path = Path(path)
    from actuator_design.inputs import load_toml, read_input_bytes

    try:
        text = read_input_bytes(path, "profile").decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputFileError("profile is not UTF-8 text; save it as UTF-8", source=path) from None
    data = load_toml(text, path)
    profile = profile_from_dict(data, source=path)
    _check_profile_units(profile, source=path)
    return profile


def _check_profile_units(profile: RigProfile, *, source) -> None:
    """Refuse a unit the profile gives that pint does not know or that has the wrong dimension.

    Raises
    ------
    UnitError
        Naming the profile file and the column.
    """
    for column, spec in profile.columns.items():
        if spec.unit is None or column in tidy.UNITLESS:
            continue
        unit = units_mod.parse_unit(spec.unit, column=column, source=source, needs=column)
        if column in tidy.SI_UNITS:
            units_mod.check_dimension(unit, tidy.SI_UNITS[column], column=column, source=source)


def profile_to_toml(profile: RigProfile) -> str:
    """TOML text of a profile that :func:`load_profile` reads back to an equal profile."""
    lines = ["# actuator-design rig profile: maps rig channels to tidy bench columns.",
             "# physical value = sign * gear_ratio * (raw - zero_offset), in the given unit."]
    data = profile.model_dump(exclude_none=True)
    columns = data.pop("columns", {})
    for key, value in data.items():
        lines.append(f"{key} = {toml_value(value)}")
    for column, spec in columns.items():
        lines.append("")
        lines.append(f"[columns.{column}]")
        for key, value in spec.items():
            lines.append(f"{key} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def parse_map_items(mapping) -> dict[str, tuple[str, str | None]]:
    """Parse ``--map`` items into ``{column: (channel, unit or None)}``.

    Parameters
    ----------
    mapping : str, sequence of str, or mapping
        ``"length=AI0 force=Load[kN]"``, ``["length=AI0", "force=AI1"]`` or ``{"length": "AI0"}``. An empty
        channel (``activation=``) maps nothing to the column: the channel it would take is ignored.

    Raises
    ------
    UsageError
        An item is not ``COLUMN=CHANNEL`` or names an unknown tidy column.
    """
    if mapping is None:
        return {}
    if isinstance(mapping, Mapping):
        items = [f"{k}={v}" for k, v in mapping.items()]
    elif isinstance(mapping, str):
        items = [mapping]
    else:
        items = list(mapping)
    pieces = []
    for item in items:
        pieces += [p for p in re.split(r"[\s,]+(?=[A-Za-z_]+\s*=)", str(item).strip()) if p.strip()]
    parsed: dict[str, tuple[str, str | None]] = {}
    for piece in pieces:
        match = _MAP_ITEM.match(piece)
        if not match or (not match.group("channel") and match.group("unit")):
            raise UsageError(f"--map item '{piece}' is not COLUMN=CHANNEL; write e.g. --map length=AI0 "
                             "force=Load[kN]")
        column = match.group("column").lower()
        if column not in tidy.COLUMNS:
            raise UsageError(f"--map item '{piece}': '{column}' is not a tidy column; use one of "
                             f"{', '.join(tidy.COLUMNS)}")
        parsed[column] = (match.group("channel"), match.group("unit") or None)
    return parsed


@lru_cache(maxsize=1024)
def _fold(name: str) -> str:
    """``name`` case-folded with everything but ASCII letters and digits dropped (cached: the same
    channel names come back in every file of a rig)."""
    return _NOT_ALNUM.sub("", name.casefold())


_NOT_ALNUM = re.compile(r"[^0-9a-z]")


@dataclass(frozen=True)
class ColumnPlan:
    """One resolved tidy column: which channel, which unit, and the arithmetic to apply."""

    column: str
    channel: str
    unit_text: str | None
    unit: object
    si_unit: str | None
    gear_ratio: float
    zero_offset: float
    sign: int
    origin: str

    def convert(self, raw: np.ndarray) -> np.ndarray:
        """Channel values -> SI values of the tidy column: ``sign·gear·(raw − zero_offset)``, then pint."""
        values = raw
        if self.zero_offset:
            values = values - self.zero_offset
        factor = self.sign * self.gear_ratio
        if factor != 1:
            values = values * factor
        if self.unit is None:
            return np.asarray(values, dtype=np.float64)
        return units_mod.to_si(values, self.unit, self.si_unit)

    def to_dict(self) -> dict:
        return {"column": self.column, "channel": self.channel, "unit": self.unit_text,
                "si_unit": self.si_unit, "gear_ratio": self.gear_ratio, "zero_offset": self.zero_offset,
                "sign": self.sign, "origin": self.origin}


@dataclass
class MappingPlan:
    """Everything needed to turn raw chunks of one source into tidy chunks."""

    columns: list[ColumnPlan]
    sample_rate_hz: float | None
    sample_rate_source: str | None
    time_source: str | None
    sample_index: str | None
    profile: RigProfile
    notes: list[str] = field(default_factory=list)
    unmapped: dict[str, str] = field(default_factory=dict)
    start_time_s: float = 0.0

    @property
    def channels(self) -> list[str]:
        """Channels to read, in order, without repeats."""
        names = [p.channel for p in self.columns]
        if self.time_source == "sample" and self.sample_index:
            names.append(self.sample_index)
        return list(dict.fromkeys(names))

    @property
    def activation_unit(self) -> str | None:
        plan = next((p for p in self.columns if p.column == "activation"), None)
        return None if plan is None else plan.si_unit

    @property
    def units_in(self) -> dict[str, str]:
        """Tidy column -> unit it came in (columns that have one)."""
        return {p.column: p.unit_text for p in self.columns if p.unit_text}

    def tidy_columns(self) -> list[str]:
        """Names of the tidy columns this plan produces (time included when derived)."""
        names = [p.column for p in self.columns]
        if self.time_source in ("sample", "row"):
            names.append("time")
        return tidy.ordered(names)

    def apply(self, chunk: RawChunk) -> dict[str, np.ndarray]:
        """Tidy SI arrays of one raw chunk (not yet validated)."""
        out = {p.column: p.convert(chunk.data[p.channel]) for p in self.columns}
        if self.time_source == "sample":
            out["time"] = chunk.data[self.sample_index] / self.sample_rate_hz
        elif self.time_source == "row":
            out["time"] = (self.start_time_s
                           + (chunk.start_row + np.arange(len(chunk), dtype=np.float64)) / self.sample_rate_hz)
        return out

    def to_profile(self) -> RigProfile:
        """A profile reproducing this mapping explicitly (for ``--save-profile``)."""
        columns = {p.column: ColumnSpec(channel=p.channel, unit=p.unit_text, gear_ratio=p.gear_ratio,
                                        zero_offset=p.zero_offset,
                                        sign=p.sign * (-1 if p.column == "velocity"
                                                       and self.profile.shortening_velocity == "negative"
                                                       else 1))
                   for p in self.columns}
        return self.profile.model_copy(update={"columns": columns})


def nominal_levels(profile) -> list[float] | None:
    """The profile's nominal activation ``levels`` in the SI unit of ``levels_unit`` (None without them).

    Raises
    ------
    UnitError
        ``levels`` given without ``levels_unit``, or an unknown unit.
    """
    profile = coerce_profile(profile)
    if not profile.levels:
        return None
    if not profile.levels_unit:
        raise UnitError("the profile gives levels without levels_unit; add e.g. levels_unit = \"kPa\"")
    unit = units_mod.parse_unit(profile.levels_unit, column="levels")
    return [float(v) for v in units_mod.to_si(np.asarray(profile.levels, dtype=float), unit,
                                               units_mod.si_unit_for(unit))]


def coerce_profile(profile) -> RigProfile:
    """A :class:`RigProfile` from ``None`` (empty profile), a profile, a dict or a TOML path."""
    if profile is None:
        return RigProfile()
    if isinstance(profile, RigProfile):
        return profile
    if isinstance(profile, Mapping):
        return profile_from_dict(profile)
    return load_profile(profile)


#: SI units of the drives a channel is taken as the activation for, by its unit alone.
DRIVE_UNITS = ("Pa", "V", "A", "K")


def _si_unit(channel) -> str | None:
    """The SI unit of a channel's unit (None when it has none or pint does not know it)."""
    try:
        return units_mod.si_unit_for(units_mod.parse_unit(channel.unit, column=channel.name))
    except UnitError:
        return None


def _default_channel(column: str, source: RigSource, used: set[str]) -> tuple[str | None, str]:
    wanted = set(DEFAULT_NAMES[column])
    named = [c for c in source.channels if _fold(c.name) in wanted and c.name not in used
             and c.kind != "index"]
    if len(named) == 1:
        return named[0].name, f"default: named '{named[0].name}'"
    if len(named) > 1:
        return None, "ambiguous: " + ", ".join(c.name for c in named) + " all look like " + column
    expected = (tidy.SI_UNITS[column],) if column in tidy.SI_UNITS else DRIVE_UNITS if column == "activation" \
        else None
    if expected is None or column == "time":
        return None, "no channel found"
    matches = [c.name for c in source.channels if c.kind == "input" and c.name not in used and c.unit
               and _si_unit(c) in expected]
    if len(matches) == 1:
        kind = "a drive's (pressure, voltage, current, temperature)" if column == "activation" else column
        return matches[0], f"default: only input in {kind} units"
    if len(matches) > 1:
        return None, f"ambiguous: {', '.join(matches)} all have {column} units; choose with --map"
    return None, "no channel found"


def resolve(source: RigSource, *, mapping=None, profile=None) -> MappingPlan:
    """Decide which channel feeds each tidy column, with units, for one opened source.

    Parameters
    ----------
    source : RigSource
    mapping : str, sequence of str or mapping, optional
        ``--map`` items (see :func:`parse_map_items`); they override the profile.
    profile : RigProfile, mapping or path-like, optional

    Returns
    -------
    MappingPlan

    Raises
    ------
    ValidationError
        A mapped channel does not exist, or no measured column (length, force, velocity) can be mapped.
    UnitError
        A mapped column's unit is missing, unknown or of the wrong dimension.
    """
    profile = coerce_profile(profile)
    explicit = {c: (s.channel, s.unit, s, "profile") for c, s in profile.columns.items()}
    ignored = set()
    for column, (channel, unit) in parse_map_items(mapping).items():
        if not channel:
            ignored.add(column)
            explicit.pop(column, None)
            continue
        base = explicit.get(column, (None, None, ColumnSpec(channel=channel), ""))[2]
        spec = base.model_copy(update={"channel": channel, "unit": unit or (base.unit if base.channel
                                                                             == channel else None)})
        explicit[column] = (channel, spec.unit, spec, "--map")
    stored = source.stored_metadata or {}
    names = ", ".join(c.name for c in source.channels)
    used: set[str] = set()
    chosen: dict[str, tuple[str, ColumnSpec, str]] = {}
    for column, (channel_name, _, spec, origin) in explicit.items():
        channel = source.channel(channel_name)
        if channel is None:
            raise ValidationError(f"{origin} maps {column} to channel '{channel_name}', which the file does "
                                  f"not have; channels are: {names}", source=source.path,
                                  where=f"column '{channel_name}'")
        chosen[column] = (channel.name, spec, origin)
        used.add(channel.name)
    unmapped = {column: f"ignored: --map {column}= maps no channel" for column in ignored}
    for column in tidy.COLUMNS:
        if column in chosen or column in ignored:
            continue
        name, why = _default_channel(column, source, used)
        if name is None:
            unmapped[column] = why
            continue
        chosen[column] = (name, ColumnSpec(channel=name), why)
        used.add(name)
    plans = []
    notes = list(source.notes)
    for column in tidy.COLUMNS:
        if column not in chosen:
            continue
        name, spec, origin = chosen[column]
        channel = source.channel(name)
        unit_text = spec.unit or channel.unit
        if spec.unit and channel.unit and units_mod.normalize_unit_text(spec.unit) \
                != units_mod.normalize_unit_text(channel.unit):
            notes.append(f"{column}: unit '{spec.unit}' from the {origin} replaces the file's '{channel.unit}'")
        sign = spec.sign
        if column == "velocity" and profile.shortening_velocity == "negative":
            sign = -sign
        if column in tidy.UNITLESS:
            plans.append(ColumnPlan(column, name, unit_text, None, None, spec.gear_ratio, spec.zero_offset,
                                    sign, origin))
            continue
        label = f"{name} (mapped to {column})" if name != column else column
        unit = units_mod.parse_unit(unit_text, column=label, source=source.path, needs=column, header=name)
        if column in tidy.SI_UNITS:
            si_unit = tidy.SI_UNITS[column]
            units_mod.check_dimension(unit, si_unit, column=label, source=source.path)
        else:
            si_unit = units_mod.si_unit_for(unit)
        plans.append(ColumnPlan(column, name, unit_text, unit, si_unit, spec.gear_ratio, spec.zero_offset,
                                sign, origin))
    if not any(p.column in tidy.MEASURED for p in plans):
        raise ValidationError(f"no channel maps to length, force or velocity; channels are: {names}; pass "
                              "e.g. --map length=<channel> force=<channel>", source=source.path)
    rate, rate_source = source.sample_rate_hz, "header" if source.sample_rate_hz else None
    if stored.get("sample_rate_hz") and rate is None:
        rate, rate_source = stored["sample_rate_hz"], stored.get("sample_rate_source")
    if profile.sample_rate_hz is not None:
        if rate is not None and not math.isclose(rate, profile.sample_rate_hz, rel_tol=1e-9):
            notes.append(f"sample rate {profile.sample_rate_hz:g} Hz from the profile replaces the file's "
                         f"{rate:g} Hz")
        rate, rate_source = profile.sample_rate_hz, "profile"
    has_time = any(p.column == "time" for p in plans)
    time_source = "column" if has_time else None
    if not has_time and rate:
        time_source = "sample" if source.sample_index else "row"
    if time_source in ("sample", "row"):
        unmapped.pop("time", None)
    elif not has_time:
        unmapped["time"] = "no time channel and no sample rate"
    return MappingPlan(columns=plans, sample_rate_hz=rate, sample_rate_source=rate_source,
                       time_source=time_source, sample_index=source.sample_index, profile=profile,
                       notes=notes, unmapped=unmapped,
                       start_time_s=source.start_time_s if time_source == "row" else 0.0)


def describe_channels(source: RigSource) -> list[dict]:
    """Channels of a source for ``inspect``: name, unit as written, its dimension and SI unit, kind."""
    rows = []
    for channel in source.channels:
        row = {"name": channel.name, "label": channel.label, "unit": channel.unit, "kind": channel.kind,
               "position": channel.position, "dimension": None, "si_unit": None, "unit_problem": None}
        if channel.unit:
            try:
                unit = units_mod.parse_unit(channel.unit, column=channel.name)
                row["dimension"] = units_mod.dimension_name(unit)
                row["si_unit"] = units_mod.si_unit_for(unit)
            except UnitError as exc:
                row["unit_problem"] = exc.message
        rows.append(row)
    return rows
