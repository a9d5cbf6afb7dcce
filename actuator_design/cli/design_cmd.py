"""``actuator-design design``: predict a McKibben muscle's curves from its construction, and search
a design space for the design that best meets the muscle envelope."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from actuator_design.cli import options as o
from actuator_design.cli.common import JsonOption, command_group, console, emit_json
from actuator_design.cli.option_groups import Given, takes

app = command_group("Design mode: predict an artificial muscle's curves from its construction "
                    "(DESIGN.toml) and search designs that meet the envelope (SPACE.toml).")

def _print_prediction(out, p) -> None:
    from actuator_design.cli.present import present

    present(out, p.presentation())


@app.command("predict")
@takes("envelope", "compare")
def predict(
    design: Path = typer.Argument(..., metavar="DESIGN.toml", help="Design file (see data/README.md)."),
    v_lo: Optional[float] = typer.Option(
        None, "--v-lo", metavar="MM_S",
        help="One common target VLo [mm/s] (as Klute et al. compare variants); default: the design's own "
             "unloaded velocity V0, where its force at Lo reaches zero."),
    no_simulation: bool = typer.Option(
        False, "--no-simulation",
        help="Only the quasi-steady fast path: do not simulate the bench campaign (releases, holds, valve step)."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Predict a design's force-length and force-velocity curves at maximal activation, fit eq (1)/(2)
    to them and score both against the envelope; simulate its bench campaign on the pneumatic rig and
    analyse it as measured data. Exit 0 (the verdicts are in the output), 3 for a bad design file."""
    from actuator_design.work.design.predict import predict_design_file

    target = o._positive_mm("--v-lo", v_lo)
    p = predict_design_file(design, given.envelope().resolve(), given.compare(), v_lo_m_s=target, simulate=not no_simulation)
    if as_json:
        emit_json({"prediction": p.to_dict()})
        return
    _print_prediction(console(), p)


class _Progress:
    """Rich progress bars on stderr while a search runs (only when stderr is a terminal)."""

    def __init__(self):
        self.bar = None
        self.tasks = {}
        if sys.stderr.isatty():
            from rich.progress import Progress

            self.bar = Progress(console=console(stderr=True), transient=True)

    def __enter__(self):
        if self.bar:
            self.bar.start()
        return self

    def __exit__(self, *exc):
        if self.bar:
            self.bar.stop()

    def __call__(self, stage: str, done: int, total: int) -> None:
        if not self.bar:
            return
        if stage not in self.tasks:
            label = {"evaluate": "evaluating designs", "refine": "refining the best designs"}[stage]
            self.tasks[stage] = self.bar.add_task(label, total=total)
        self.bar.update(self.tasks[stage], completed=done)


def _print_search(out, r, written: Path | None) -> None:
    from actuator_design.cli.present import present

    present(out, r.presentation())
    if written:
        out.print(f"wrote {written} (predict it with: actuator-design design predict {written})")


@app.command("search")
@takes("envelope", "compare", "dask")
def search(
    space: Path = typer.Argument(..., metavar="SPACE.toml", help="Search space (see data/README.md)."),
    budget: Optional[int] = typer.Option(None, "--budget", metavar="N",
                                         help="Designs to sample (default: the file's [search] budget)."),
    seed: Optional[int] = typer.Option(None, "--seed", metavar="N", help="Sampler seed (default: the file's)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", metavar="BEST.toml",
                                          help="Write the best design as a design file."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Sample a design space, score every design with the vectorized comparator, refine the best
    with Nelder–Mead, and report the best design, its margins, the score's sensitivity to each
    variable and the Pareto fronts of score against force and stroke. The samples stream through in
    chunks (memory does not grow with --budget); --workers/--scheduler evaluate them on Dask, with
    the same result as in-process for the same seed and budget. Exit 2 for a usage error (also
    --workers/--scheduler without the [dask] extra), 3 for a bad space file or when no design meets
    the constraints, 5 when the output cannot be written."""
    from actuator_design.domain.design import design_to_toml
    from actuator_design.errors import UsageError
    from actuator_design.outputs import check_output_path, write_text_atomic
    from actuator_design.work.design.search import MAX_BUDGET, search_designs
    from actuator_design.work.design.space import load_space

    if budget is not None and not 16 <= budget <= MAX_BUDGET:
        raise UsageError(f"--budget {budget} is out of range; sample 16 to 2^30 = {MAX_BUDGET} designs")
    if seed is not None and seed < 0:
        raise UsageError(f"--seed {seed} must be >= 0")
    workers, scheduler = given.dask()
    env, settings = given.envelope().resolve(), given.compare()
    spec = load_space(space)
    inputs = [space] + ([Path(spec.base_source)] if spec.base_source else [])
    if output is not None:
        check_output_path(output, inputs=inputs, force=force)
    with _Progress() as progress:
        result = search_designs(spec, env, settings, budget=budget, seed=seed, progress=progress, workers=workers,
                                scheduler=scheduler)
    if output is not None:
        header = (f"Best design of search space '{spec.name}' ({space}), actuator-design design search\n"
                  f"score {result.best_score:.4f} against envelope {result.envelope}; "
                  f"{result.evaluated} designs sampled ({result.sampler}, seed {result.seed})")
        write_text_atomic(output, design_to_toml(result.best, header=header))
    if as_json:
        emit_json({"search": result.to_dict(), "output": str(output) if output else None})
        return
    _print_search(console(), result, output)
