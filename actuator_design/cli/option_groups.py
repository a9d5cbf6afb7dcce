"""The option groups of the CLI declared once and added to a command by :func:`takes`.

A command that reads rig files, extracts, fits, scores or runs on Dask says so with
``@takes("rig", "extract", ...)``: the decorator appends the group's typer parameters
(:data:`GROUPS`, the vocabulary of :mod:`actuator_design.cli.options`) to the command's signature, and
calls the command with one more argument, ``given``, a :class:`Given` that holds the values as typed
and builds the SI option objects from them. The commands list only their own options, so a flag of a
group is spelled, documented and converted in one place.
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Tuple

from actuator_design.cli import options as o


@dataclass(frozen=True)
class _Param:
    name: str
    annotation: object
    option: object


#: The typer parameters of each group, in the order ``--help`` lists them.
GROUPS = {
    "rig": (_Param("reader", Optional[str], o.ReaderOption),
            _Param("old_format", Optional[str], o.OldReaderOption),
            _Param("map_items", Optional[List[str]], o.MapOption),
            _Param("profile", Optional[Path], o.ProfileOption),
            _Param("sheet", Optional[str], o.SheetOption)),
    "extract": (_Param("protocol", str, o.ProtocolOption),
                _Param("window", Optional[List[str]], o.WindowOption),
                _Param("at_length", Optional[float], o.AtLengthOption),
                _Param("no_passive_subtraction", bool, o.NoPassiveSubtractionOption)),
    "fit": (_Param("law", str, o.LawOption),
            _Param("lo", Optional[float], o.LoOption),
            _Param("f0", Optional[float], o.F0Option),
            _Param("v_lo", Optional[float], o.VLoOption),
            _Param("bounds", str, o.BoundsOption),
            _Param("isometric_below", float, o.IsometricBelowOption),
            _Param("fit_range", Optional[str], o.RangeOption)),
    "envelope": (_Param("envelope", Optional[str], o.EnvelopeOption),
                 _Param("rows", Optional[List[str]], o.RowsOption),
                 _Param("literature", Optional[List[Path]], o.LiteratureFilesOption)),
    "compare": (_Param("precision", str, o.PrecisionOption),
                _Param("tolerance", float, o.ToleranceOption),
                _Param("min_coverage", float, o.MinCoverageOption),
                _Param("peak_margin", float, o.PeakMarginOption),
                _Param("eccentric_range", Optional[Tuple[float, float]], o.EccentricRangeOption)),
    "dask": (_Param("workers", Optional[int], o.WorkersOption),
             _Param("scheduler", Optional[str], o.SchedulerOption)),
}


class Given:
    """The option groups' values of one command call (CLI units), and their SI option objects.

    Each builder checks its values and raises a :class:`~actuator_design.errors.UsageError` naming the
    flag (exit code 2).
    """

    def __init__(self, groups: tuple, values: dict):
        self.groups = groups
        self.values = values

    def __getitem__(self, name: str):
        return self.values[name]

    def paths(self, arguments: List[str]) -> list[Path]:
        """The rig files among ``arguments``; ``COLUMN=CHANNEL`` items that followed ``--map`` join it."""
        from actuator_design.cli.rig_options import split_paths_and_map

        paths, items = split_paths_and_map(arguments, self.values["map_items"])
        self.values["map_items"] = items
        return paths

    def reader(self) -> Optional[str]:
        """The reader (``--reader``, or its deprecated spelling ``--format`` where the command has it)."""
        return o.reader_name(self.values["reader"], self.values.get("old_format"))

    def profile(self):
        """The rig profile with ``--sheet`` applied."""
        from actuator_design.cli.rig_options import profile_with_sheet

        return profile_with_sheet(self.values["profile"], self.values["sheet"])

    def rig(self):
        """:class:`~actuator_design.work.options.RigOptions` (call :meth:`paths` first for mapping items
        given after ``--map``)."""
        v = self.values
        return o.rig_options(self.reader(), v["map_items"], v["profile"], v["sheet"])

    def extract(self):
        """:class:`~actuator_design.work.options.ExtractOptions`."""
        v = self.values
        return o.extract_options(v["protocol"], v["window"], v["at_length"], v["no_passive_subtraction"])

    def fit(self):
        """:class:`~actuator_design.work.options.FitOptions` (mm, N and mm/s converted to SI)."""
        v = self.values
        return o.fit_options(v["law"], v["lo"], v["f0"], v["v_lo"], v["bounds"], v["isometric_below"],
                             v["fit_range"])

    def envelope(self):
        """:class:`~actuator_design.work.options.EnvelopeOptions`."""
        return o.envelope_options(self.values["envelope"], self.values["rows"], self.values["literature"])

    def compare(self):
        """:class:`~actuator_design.work.compare.settings.CompareSettings`."""
        v = self.values
        return o.compare_settings(v["precision"], v["tolerance"], v["min_coverage"], v["peak_margin"],
                                  v["eccentric_range"])

    def dask(self) -> tuple[Optional[int], Optional[str]]:
        """``(workers, scheduler)``, checked before any work (:func:`~.options.check_dask`)."""
        o.check_dask(self.values["workers"], self.values["scheduler"])
        return self.values["workers"], self.values["scheduler"]

    def pipeline(self, **extra):
        """:class:`~actuator_design.work.options.PipelineOptions` of the command's groups (the
        others at their defaults), with ``extra`` fields (e.g. ``title``)."""
        from actuator_design.work.options import PipelineOptions

        builders = {"rig": self.rig, "extract": self.extract, "fit": self.fit, "envelope": self.envelope,
                    "compare": self.compare}
        return PipelineOptions(**{name: builders[name]() for name in self.groups if name in builders}, **extra)


def takes(*groups: str):
    """Decorate a command so it takes the options of ``groups`` (keys of :data:`GROUPS`) and receives
    them as ``given`` (a :class:`Given`); ``--help`` lists them after the command's arguments.

    A group option whose flag the command spells itself is left out: ``report`` and ``demo`` keep
    ``--format`` for their output formats, so the reader's deprecated ``--format`` is not theirs.
    """
    params = [p for group in groups for p in GROUPS[group]]

    def decorate(command):
        import typer

        signature = inspect.signature(command)
        own = [p for name, p in signature.parameters.items() if name != "given"]
        taken = {flag for p in own for flag in getattr(p.default, "param_decls", ()) or ()}
        mine = [p for p in params if not taken & set(p.option.param_decls)]
        lead = [p for p in own if p.default is inspect.Parameter.empty or isinstance(p.default, typer.models.ArgumentInfo)]
        added = [inspect.Parameter(p.name, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=p.option,
                                   annotation=p.annotation) for p in mine]

        @functools.wraps(command)
        def call(**kwargs):
            values = {p.name: kwargs.pop(p.name) for p in mine}
            return command(**kwargs, given=Given(groups, values))

        # --help lists the command's arguments, then its groups' options, then its own options
        call.__signature__ = signature.replace(parameters=lead + added + [p for p in own if p not in lead])
        call.__annotations__ = {**{k: v for k, v in command.__annotations__.items() if k != "given"},
                                **{p.name: p.annotation for p in mine}}
        return call

    return decorate


__all__ = ["GROUPS", "Given", "takes"]
