"""The one option vocabulary of the CLI: shared typer options, and the option objects built from them.

Every command that reads rig files takes :data:`RIG_OPTIONS`; every command that extracts points
from recordings also :data:`EXTRACT_OPTIONS`; every command that fits, :data:`FIT_OPTIONS`; every
command that scores, :data:`ENVELOPE_OPTIONS` and :data:`COMPARE_OPTIONS`; every command that can
run on Dask, :data:`DASK_OPTIONS` (a test holds the commands to this); a command takes a group with
:func:`actuator_design.cli.option_groups.takes`. Values are given in the units a lab writes (mm,
mm/s, N) and converted here, once, into the SI option objects of :mod:`actuator_design.work.options`. Library errors name parameters; the
builders here turn them into usage errors naming the flags (exit code 2).

Old spellings kept for one release, with a deprecation note on stderr: ``--format``/``-f`` for the
reader (now ``--reader``; ``--format`` is the output format of ``report`` and ``demo``), and
``--lo-mm``/``--f0-n``/``--v0-mm-s`` of ``check`` (now ``--lo``/``--f0``/``--v-lo``, as in ``fit``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional, Tuple

import typer

from actuator_design.cli.common import LiteratureOption
from actuator_design.cli.rig_options import MapOption, ProfileOption, SheetOption, profile_with_sheet
from actuator_design.work.study.split import SPLIT_ROWS

#: Flags of each group, for the consistency test and the README.
RIG_OPTIONS = ("--reader", "--map", "--profile", "--sheet")
EXTRACT_OPTIONS = ("--protocol", "--window", "--at-length", "--no-passive-subtraction")
FIT_OPTIONS = ("--law", "--lo", "--f0", "--v-lo", "--bounds", "--isometric-below", "--range")
ENVELOPE_OPTIONS = ("--envelope", "--rows", "--literature")
COMPARE_OPTIONS = ("--precision", "--tolerance", "--min-coverage", "--peak-margin", "--eccentric-range")
DASK_OPTIONS = ("--workers", "--scheduler")

# -- rig reading -------------------------------------------------------------------------------------
ReaderOption = typer.Option(
    None, "--reader", metavar="READER",
    help="Reader to use instead of detection: aurora_ddf, csv_generic, bluehill_csv, xlsx, tdms, parquet "
         "(aliases: aurora, csv, bluehill, excel, labview).")
OldReaderOption = typer.Option(None, "--format", "-f", hidden=True, help="Deprecated spelling of --reader.")

# -- extraction ----------------------------------------------------------------------------------------
ProtocolOption = typer.Option("auto", "--protocol", metavar="auto|isometric|isotonic|isovelocity",
                              help="Protocol of every trial; auto decides per trial from the data.")
WindowOption = typer.Option(None, "--window", metavar="T0:T1",
                            help="Explicit window [s]; overrides trial and window detection (repeat for several).")
AtLengthOption = typer.Option(None, "--at-length", metavar="MM",
                              help="Length [mm] at which isovelocity ramps are evaluated (default: mid-ramp).")
NoPassiveSubtractionOption = typer.Option(
    False, "--no-passive-subtraction",
    help="Keep total force: do not subtract the passive force measured without activation at the same length "
         "(0 kPa holds, pre-stimulus baseline) from holds and releases.")

# -- fitting ---------------------------------------------------------------------------------------------
LawOption = typer.Option("both", "--law", metavar="LAW",
                         help="force-length, force-velocity or both (fit every law the data have rows for).")
LoOption = typer.Option(None, "--lo", metavar="MM",
                        help="Optimal length Lo [mm]; default: the vertex of the fitted quadratic.")
F0Option = typer.Option(None, "--f0", metavar="N", help="FLo / F0 [N] at the maximal activation; default: fitted.")
VLoOption = typer.Option(None, "--v-lo", metavar="MM_S",
                         help="Target VLo [mm/s] for b_rel = b/VLo and V/VLo; default: VLo = the fitted V0 "
                              "(then b_rel equals a_rel by construction).")
BoundsOption = typer.Option("none", "--bounds", metavar="ENVELOPE",
                            help="none (default: let the data speak) or an envelope name (klute2002: eq 3, "
                                 "erratum applied), applied at the maximal activation.")
IsometricBelowOption = typer.Option(0.1, "--isometric-below", metavar="MM_S",
                                    help="Rows with |velocity| up to this [mm/s] are isometric.")
RangeOption = typer.Option(None, "--range", metavar="L0:L1",
                           help="Fit force-length only on lengths within L0-L1 [L/Lo], e.g. 0.7:1.2 (the envelope's "
                                "operating range); Lo is iterated when not given.")

# -- envelope and comparison -------------------------------------------------------------------------
EnvelopeOption = typer.Option(None, "--envelope", metavar="NAME",
                              help="klute2002 (default: published eq 3, erratum applied) or all-rows.")
RowsOption = typer.Option(None, "--rows", metavar="IDS",
                          help="Derive the envelope from these literature rows (comma-separated ids, e.g. "
                               "t1-rat1,t2-rat1) instead of --envelope (give one or the other).")
LiteratureFilesOption = LiteratureOption
PrecisionOption = typer.Option("printed", "--precision", metavar="RULE",
                               help="printed (a value meets a bound when it rounds into it at the bound's "
                                    "printed decimals: 28.23 meets <= 28.2) or exact.")
ToleranceOption = typer.Option(0.02, "--tolerance", metavar="FLO",
                               help="Force tolerance of band and sanity criteria [FLo].")
MinCoverageOption = typer.Option(0.9, "--min-coverage", metavar="FRACTION",
                                 help="Fraction of the operating range that samples, or a fit's measured range, "
                                      "must cover.")
PeakMarginOption = typer.Option(0.1, "--peak-margin", metavar="L/LO",
                                help="How far outside the length range the FL maximum may lie.")
EccentricRangeOption = typer.Option(None, "--eccentric-range", metavar="MIN MAX",
                                    help="Admissible eccentric asymptote [FLo] (default: the literature range "
                                         "1.2 1.8).")

WorkersOption = typer.Option(None, "--workers", metavar="N",
                             help="Run the work on a Dask LocalCluster of N processes (extra [dask]).")
SchedulerOption = typer.Option(None, "--scheduler", metavar="ADDRESS", envvar="DASK_SCHEDULER_ADDRESS",
                               help="Run the work on the Dask cluster at ADDRESS (default: "
                                    "DASK_SCHEDULER_ADDRESS; extra [dask]).")

SplitRowsOption = typer.Option(SPLIT_ROWS, "--split-rows", metavar="N", min=0,
                               help="Split a recording of more than N rows into ranges of about N rows (whole "
                                    "trials), extracted one at a time (or as Dask tasks) and reduced into the "
                                    "whole file's result, bit for bit; 0 keeps every file whole.")


def check_dask(workers: Optional[int], scheduler: Optional[str]) -> None:
    """Before any work: ``--workers`` positive, and dask.distributed installed when either flag is
    given (a usage error naming the ``[dask]`` extra otherwise)."""
    from actuator_design.errors import UsageError

    if workers is not None and workers < 1:
        raise UsageError(f"--workers {workers} must be at least 1")
    if workers is not None or scheduler is not None:
        from actuator_design.work.study.distributed import require_dask

        require_dask()


#: Deprecation notes of the current run, printed by the CLI after the run (an error stays one line).
DEPRECATIONS: list[str] = []


def deprecated(old: str, new: str) -> None:
    """Note that ``old`` is a deprecated spelling of ``new`` (shown on stderr when the run ends)."""
    DEPRECATIONS.append(f"{old} is deprecated; use {new} (the old spelling works until the next release)")


def reader_name(reader: Optional[str], old: Optional[str]) -> Optional[str]:
    """The reader from ``--reader``, or from the deprecated ``--format``; both given is a usage error."""
    from actuator_design.errors import UsageError

    if old is None:
        return reader
    if reader is not None:
        raise UsageError("give the reader once, with --reader (--format is its deprecated spelling)")
    deprecated("--format (the reader)", "--reader")
    return old


def rig_options(reader: Optional[str], map_items: Optional[List[str]], profile: Optional[Path],
                sheet: Optional[str]):
    """:class:`~actuator_design.work.options.RigOptions` from the rig flags."""
    from actuator_design.work.options import RigOptions

    return RigOptions(reader=reader, mapping=tuple(map_items) if map_items else None,
                      profile=profile_with_sheet(profile, sheet))


def _positive_mm(flag: str, value: Optional[float], scale: float = 1e-3) -> Optional[float]:
    """``value`` [mm, mm/s or N] in SI, checked finite and positive; a usage error names ``flag``."""
    from actuator_design.errors import UsageError

    if value is None:
        return None
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"{flag} must be a finite positive number, not {value:g}")
    return value * scale


def extract_options(protocol: str, window: Optional[List[str]], at_length: Optional[float],
                    no_passive_subtraction: bool = False):
    """:class:`~actuator_design.work.options.ExtractOptions` from the extraction flags."""
    from actuator_design.errors import UsageError
    from actuator_design.work.options import PROTOCOLS, ExtractOptions

    if protocol not in PROTOCOLS:
        raise UsageError(f"--protocol must be one of {', '.join(PROTOCOLS)}, not {protocol!r}")
    return ExtractOptions(protocol=protocol, window=tuple(window) if window else None,
                          at_length_m=_positive_mm("--at-length", at_length),
                          subtract_passive=not no_passive_subtraction)


def fit_options(law: str, lo: Optional[float], f0: Optional[float], v_lo: Optional[float], bounds: str,
                isometric_below: float, fit_range: Optional[str] = None):
    """:class:`~actuator_design.work.options.FitOptions` from the fit flags (mm, N, mm/s)."""
    from actuator_design.errors import UsageError
    from actuator_design.work.options import LAWS, FitOptions

    if law not in LAWS:
        raise UsageError(f"--law must be one of {', '.join(LAWS)}, not {law!r}")
    if not (math.isfinite(isometric_below) and isometric_below >= 0):
        raise UsageError(f"--isometric-below must be a finite number >= 0 mm/s, not {isometric_below:g}")
    return FitOptions(law=law, lo_m=_positive_mm("--lo", lo), f0_n=_positive_mm("--f0", f0, 1.0),
                      v_lo_m_s=_positive_mm("--v-lo", v_lo), bounds=bounds,
                      isometric_velocity_m_s=isometric_below * 1e-3, length_range=_range("--range", fit_range))


def _range(flag: str, text: Optional[str]) -> Optional[Tuple[float, float]]:
    """``"L0:L1"`` as ``(L0, L1)`` with ``0 < L0 < L1``, finite; a usage error names ``flag``."""
    from actuator_design.errors import UsageError

    if text is None:
        return None
    try:
        low, high = (float(part) for part in text.split(":"))
    except ValueError:
        raise UsageError(f"{flag} must be L0:L1 in L/Lo, like 0.7:1.2, not {text!r}") from None
    if not (math.isfinite(low) and math.isfinite(high) and 0 < low < high):
        raise UsageError(f"{flag} must be L0:L1 with 0 < L0 < L1 (L/Lo), not {text!r}")
    return low, high


def envelope_options(envelope: Optional[str], rows: Optional[List[str]], literature: Optional[List[Path]]):
    """:class:`~actuator_design.work.options.EnvelopeOptions`: ``--envelope`` or ``--rows``, not both."""
    from actuator_design.cli.common import split_list
    from actuator_design.errors import UsageError
    from actuator_design.work.options import EnvelopeOptions

    ids = split_list(rows)
    if envelope is not None and ids:
        raise UsageError("give either --envelope or --rows, not both")
    if envelope is not None:
        from actuator_design.domain.envelope import PRESETS

        if envelope not in PRESETS:
            raise UsageError(f"--envelope {envelope!r} is not an envelope; use one of: {', '.join(PRESETS)}")
    if ids:
        _check_rows(ids, literature)
    return EnvelopeOptions(envelope=envelope, rows=tuple(ids) if ids else None, literature=tuple(literature or ()))


def _check_rows(ids: List[str], literature) -> None:
    """Refuse ``--rows`` ids the literature (shipped rows and ``--literature`` files) does not hold."""
    from actuator_design.domain.literature import literature_with
    from actuator_design.errors import UsageError

    known = {row.id for row in literature_with(tuple(literature or ())).rows}
    unknown = [i for i in ids if i not in known]
    if unknown:
        raise UsageError(f"--rows: unknown literature row {unknown[0]!r}; see `actuator-design literature list` "
                         "for the ids")


def compare_settings(precision: str, tolerance: float, min_coverage: float, peak_margin: float,
                     eccentric_range: Optional[Tuple[float, float]]):
    """:class:`~actuator_design.work.compare.settings.CompareSettings`; a bad value is a usage error."""
    from actuator_design.errors import ParameterError, UsageError
    from actuator_design.work.compare.settings import CompareSettings

    flags = {"precision": "--precision", "tolerance": "--tolerance", "minimum coverage": "--min-coverage",
             "peak margin": "--peak-margin", "eccentric range": "--eccentric-range"}
    try:
        return CompareSettings(precision=precision, tolerance=tolerance, min_coverage=min_coverage,
                               peak_margin=peak_margin, eccentric_range=eccentric_range)
    except ParameterError as exc:
        flag = next((f for word, f in flags.items() if exc.message.startswith(word)), "a compare option")
        raise UsageError(f"{flag}: {exc.message}") from None


__all__ = ["MapOption", "ProfileOption", "SheetOption", "RIG_OPTIONS", "EXTRACT_OPTIONS", "FIT_OPTIONS", "ENVELOPE_OPTIONS", "COMPARE_OPTIONS",
           "DASK_OPTIONS", "WorkersOption", "SchedulerOption", "SplitRowsOption", "check_dask", "compare_settings", "envelope_options", "extract_options", "fit_options", "reader_name",
           "rig_options", "deprecated"]
