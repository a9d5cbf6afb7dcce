"""``actuator-design fit DATA``: fit eq (1) and/or Hill's eq (2) to a tidy bench table or rig file."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from actuator_design.cli.option_groups import Given, takes
from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.present import present


@takes("rig", "extract", "fit")
def command(
    data: List[str] = typer.Argument(..., metavar="DATA...",
                                     help="Tidy tables of points (CSV or parquet, headers like 'length [mm]', "
                                          "'force [N]', 'velocity [mm/s]', optional 'activation [kPa]', "
                                          "'trial') or rig recordings (any file `import` reads); "
                                          "recordings are extracted to steady-state points first."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", metavar="FIT.json",
                                          help="Write the fit as JSON (loadable by `check` and `report`)."),
    force: bool = typer.Option(False, "--force", help="Replace an existing output file."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    """Fit the force-length law (eq 1) and Hill's force-velocity law (eq 2) to bench data.

    The laws are those of Klute, Czerniecki & Hannaford (2002); fits are convex, from sufficient
    statistics, with the force-velocity fit refined to the force residual.

    The same stages as `report` (load, extract, fit): a table of points is streamed in chunks
    straight to the sufficient statistics; a rig recording (a table with a time column) has its
    trials' steady-state points extracted first (isometric plateaus with passive force subtracted,
    quick-release velocities; see `extract`); all rows of all files are fitted together. The fit
    owns its points: the JSON lists them under "points", with the measured force-velocity samples
    the comparator scores, so `check FIT.json` gives the verdict `report` gives.

    Rows: force-length uses isometric rows (no velocity column, or |velocity| <= --isometric-below);
    force-velocity uses rows with a velocity (V >= 0 for Hill's law, isometric rows anchoring F0;
    V < 0 for the eccentric asymptote), leaving out isometric rows farther than 2 % from Lo; each
    force-velocity row is normalized by FL at its own length from the force-length fit of its level,
    and VLo is the fitted V0 unless --v-lo gives a target (the rule is printed). --range L0:L1 fits
    force-length only on that L/Lo range. With an
    activation column each level is fitted and the highest counts as maximal; --f0, --v-lo and
    --bounds apply to that level. When Hill's law cannot be fitted with --law both, the force-length
    fit is kept and a note says why. Exit codes: 0 ok, 2 usage, 3 bad input, 4 fit failure,
    5 output not written.
    """
    from actuator_design.outputs import check_output_path, write_text_atomic

    paths = given.paths(data)
    options = given.pipeline()
    if output is not None:
        check_output_path(output, inputs=paths, force=force)

    import json

    from actuator_design.work.bench_fit import fit_bench

    report = fit_bench(paths, options).fit
    doc = report.to_dict()
    if output is not None:
        write_text_atomic(output, json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    if as_json:
        emit_json(doc)
        return
    out = console()
    present(out, report.presentation())
    if output is not None:
        out.print(f"wrote {output}", markup=False)
