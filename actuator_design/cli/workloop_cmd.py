"""``actuator-design workloop``: net work and power per length cycle (workloopR-compatible)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes


def cycle_range(text: Optional[str]) -> Optional[list[int]]:
    """``"2:4"`` -> [2, 3, 4]; ``"2,5"`` -> [2, 5]; None stays None (a UsageError naming --keep otherwise)."""
    from actuator_design.errors import UsageError

    if text is None:
        return None
    try:
        if ":" in text:
            first, last = (int(part) for part in text.split(":"))
            cycles = list(range(first, last + 1))
        else:
            cycles = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise UsageError(f"--keep {text!r} is not a cycle range; give FIRST:LAST or a list, e.g. 2:4") from None
    if not cycles or min(cycles) < 1:
        raise UsageError(f"--keep {text!r} selects no cycles; cycles count from 1, e.g. 2:4")
    return cycles


@takes("rig")
def command(
    rigfiles: List[str] = typer.Argument(..., metavar="RIGFILE...", help="Work-loop recordings."),
    cycles: str = typer.Option("lo", "--cycles", metavar="lo|p2p|t2t",
                               help="Cycle definition: L0 to L0, peak to peak or trough to trough."),
    keep: Optional[str] = typer.Option(None, "--keep", metavar="FIRST:LAST",
                                       help="Cycles to report, from 1 (default: every complete cycle)."),
    frequency: Optional[float] = typer.Option(None, "--frequency", metavar="HZ",
                                              help="Cycle frequency [Hz] (default: the protocol's Sine Wave)."),
    power: str = typer.Option("work-rate", "--power", metavar="work-rate|workloopr",
                              help="Net power: work x frequency (default) or workloopR's filtered mean(F*v)."),
    json_out: bool = JsonOption,
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="cycles.csv",
                                          help="Write one row per trial and cycle as CSV."),
    summary: Optional[Path] = typer.Option(None, "--summary", metavar="out.csv",
                                           help="Write one row per trial (mean work and power, protocol) as CSV."),
    time_correct: bool = typer.Option(False, "--time-correct",
                                      help="Add workloopR's linear drift correction to the summary (file mtimes)."),
    figure: Optional[Path] = typer.Option(None, "--figure", metavar="loops.svg|png|pdf",
                                          help="Save force against length per cycle and power against time."),
    force: bool = typer.Option(False, "--force", help="Replace existing output files."),
    given: Given = None,
) -> None:
    """Net work (-closed integral of F dL) and net power of each length cycle, cycles split as workloopR does.

    Both powers are always reported; --power chooses which is the net power. Gear ratio and position
    inversion come from the rig profile (gear_ratio and sign of the length and force columns).
    """
    format = given.reader()
    from actuator_design.errors import UsageError
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.physiology import analyze_work_loops

    if cycles not in ("lo", "p2p", "t2t"):
        raise UsageError(f"--cycles {cycles!r} is not lo, p2p or t2t")
    if power not in ("work-rate", "workloopr"):
        raise UsageError(f"--power {power!r} is not work-rate or workloopr")
    kept = cycle_range(keep)
    paths = given.paths(rigfiles)
    items = given["map_items"]
    for path in (output, summary, figure):
        if path is not None:
            check_output_path(path, inputs=paths, force=force)
    result = analyze_work_loops(paths, cycles=cycles, keep=kept, frequency_hz=frequency, power=power, format=format,
                                mapping=items or None, profile=given.profile())
    if output is not None:
        write_text_atomic(output, result.to_frame().to_csv(index=False, lineterminator="\n"))
    if summary is not None:
        write_text_atomic(summary, _summary(result, time_correct).to_csv(index=False, lineterminator="\n"))
    if figure is not None:
        _save_figure(result, figure)
    if json_out:
        payload = result.to_dict()
        payload.pop("schema_version")
        emit_json(payload)
        return
    _print(result, [p for p in (output, summary, figure) if p is not None])


def _summary(result, corrected: bool):
    from actuator_design.work.physiology import summarize_work_loops, time_correct

    table = summarize_work_loops(result)
    return time_correct(table) if corrected else table


def _save_figure(result, path: Path) -> None:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from actuator_design.outputs import write_bytes_atomic

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    result.plot(left)
    result.plot_power(right)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format=path.suffix.lstrip(".").lower() or "png")
    plt.close(fig)
    write_bytes_atomic(path, buffer.getvalue())


def _print(result, written) -> None:
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    out = console()
    for t in result.trials:
        out.print(f"{t.source}, trial {t.to_dict()['trial']}: {t.cycle_definition} cycles at "
                  f"{t.cycle_frequency_hz:g} Hz ({t.cycle_frequency_source}; signal {t.signal_frequency_hz:.3g} Hz), "
                  f"{t.total_cycles} complete", markup=False)
        table = Table(box=box.SIMPLE_HEAD)
        for name in ("cycle", "work\n[mJ]", "W·f\n[mW]", "workloopR power\n[mW]", "stim phase\n[%]"):
            table.add_column(escape(name), justify="right")
        for c in t.cycles:
            phase = "-" if c.stim_phase_percent is None else f"{c.stim_phase_percent:.1f}"
            table.add_row(str(c.cycle), f"{c.work_j * 1e3:.6f}", f"{c.power_work_rate_w * 1e3:.4f}",
                          f"{c.power_workloopr_w * 1e3:.4f}", phase)
        out.print(table)
    out.print(f"net power: {result.to_dict()['power_definition']} (--power {result.power})", markup=False)
    for path in written:
        out.print(f"wrote {path}", markup=False)
