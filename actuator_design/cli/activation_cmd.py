"""``actuator-design activation``: fit activation time constants and compare them with skeletal muscle."""

from __future__ import annotations

from typing import List

import typer

from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.option_groups import Given, takes


@takes("rig")
def command(
    rigfiles: List[str] = typer.Argument(..., metavar="RIGFILE...",
                                         help="Twitch/tetanus recordings (stim) or pressure steps (activation)."),
    model: str = typer.Option("two-stage", "--model", metavar="two-stage|first-order",
                              help="tau1, tau2 of two first-order stages, or tau_act and tau_deact of one."),
    drive: str = typer.Option("auto", "--drive", metavar="auto|stim|activation",
                              help="Model input: the stim channel or the activation (valve/pressure command)."),
    max_delay: float = typer.Option(5.0, "--max-delay", metavar="MS", help="Largest delay fitted [ms]."),
    json_out: bool = JsonOption,
    given: Given = None,
) -> None:
    """Fit activation dynamics to the force rise after stimulation onset and the fall after it ends.

    Prints the time constants, the 10-90 % rise and 90-10 % fall of the fitted model, and each against
    the cited skeletal-muscle values (Thelen 2003; MuJoCo's defaults) with both bandwidths.
    """
    format = given.reader()
    from actuator_design.errors import UsageError
    from actuator_design.work.physiology import fit_activation

    if model not in ("two-stage", "first-order"):
        raise UsageError(f"--model {model!r} is not two-stage or first-order")
    if drive not in ("auto", "stim", "activation"):
        raise UsageError(f"--drive {drive!r} is not auto, stim or activation")
    if not max_delay >= 0:
        raise UsageError(f"--max-delay {max_delay!r} must be 0 or more milliseconds")
    paths = given.paths(rigfiles)
    items = given["map_items"]
    result = fit_activation(paths, model=model, drive=drive, max_delay_s=max_delay * 1e-3, format=format,
                            mapping=items or None, profile=given.profile())
    if json_out:
        payload = result.to_dict()
        payload.pop("schema_version")
        emit_json(payload)
        return
    console().print(result.report(), markup=False)
