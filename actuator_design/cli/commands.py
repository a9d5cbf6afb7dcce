"""Registry of the command groups; each lives in its own module and is imported here."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Attach every command and command group to ``app``."""
    from actuator_design.cli import literature_cmd, envelope_cmd

    app.add_typer(literature_cmd.app, name="literature")
    app.add_typer(envelope_cmd.app, name="envelope")
    from actuator_design.cli import import_cmd, inspect_cmd
    app.command("import")(import_cmd.command)
    app.command("inspect")(inspect_cmd.command)
    from actuator_design.cli import fit_cmd
    app.command("fit")(fit_cmd.command)
    from actuator_design.cli import check_cmd
    app.command("check")(check_cmd.command)
    from actuator_design.cli import report_cmd
    app.command("report")(report_cmd.command)
    app.command("demo")(report_cmd.demo)
    from actuator_design.cli import extract_cmd
    app.command("extract")(extract_cmd.command)
    from actuator_design.cli import design_cmd
    app.add_typer(design_cmd.app, name="design")
    from actuator_design.cli import timing_cmd
    app.command("timing")(timing_cmd.command)
    from actuator_design.cli import workloop_cmd
    app.command("workloop")(workloop_cmd.command)
    from actuator_design.cli import study_cmd
    app.command("study")(study_cmd.command)
    from actuator_design.cli import activation_cmd
    app.command("activation")(activation_cmd.command)
