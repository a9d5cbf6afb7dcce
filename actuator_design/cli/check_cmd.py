"""``actuator-design check``: score candidate actuators against an envelope, criterion by criterion."""

from __future__ import annotations

from typing import List, Optional

import typer

from actuator_design.cli import options as o
from actuator_design.cli.option_groups import Given, takes
from actuator_design.cli.common import JsonOption, console, emit_json
from actuator_design.cli.present import present

_VERDICT_ORDER = {"pass": 0, "incomplete": 1, "fail": 2}
_HELP = """Score candidate actuators against a muscle envelope (parameter bounds, curve bands,
eccentric branch, physical sanity) and give each a verdict and a 0-100 ranking score.

CANDIDATE is a parameter file (.toml/.json with k1, k2, k3 and/or a_rel, b_rel, optional
eccentric_asymptote), a fit result (.json from `actuator-design fit`), or samples (.csv with
columns l,f or v,f; dimensional L [mm], V [mm/s], F [N] with --lo/--f0/--v-lo or
'# lo_mm = ...' comment lines). Join files into one candidate with '+': fl.csv+fv.csv.

Verdict: pass only when every criterion that applies passed; incomplete when nothing failed but
something could not be assessed (a missing part counts as not assessed, never as a pass).
Exit code 0 when every candidate passes, 1 otherwise, 3 for bad input."""


def _ranked(scores):
    order = sorted(range(len(scores)), key=lambda i: (-scores[i].score, _VERDICT_ORDER[scores[i].verdict], i))
    return [scores[i] for i in order]


@takes("envelope", "compare")
def command(
    candidates: List[str] = typer.Argument(..., metavar="CANDIDATE...", help="Candidate files (see above)."),
    lo: Optional[float] = typer.Option(None, "--lo", metavar="MM", help="Lo [mm] for dimensional samples."),
    f0: Optional[float] = typer.Option(None, "--f0", metavar="N", help="FLo [N] for dimensional samples."),
    v_lo: Optional[float] = typer.Option(None, "--v-lo", metavar="MM_S", help="VLo [mm/s] for dimensional samples."),
    old_lo: Optional[float] = typer.Option(None, "--lo-mm", hidden=True, help="Deprecated spelling of --lo."),
    old_f0: Optional[float] = typer.Option(None, "--f0-n", hidden=True, help="Deprecated spelling of --f0."),
    old_v_lo: Optional[float] = typer.Option(None, "--v0-mm-s", hidden=True, help="Deprecated spelling of --v-lo."),
    as_json: bool = JsonOption,
    given: Given = None,
) -> None:
    from actuator_design.work.pipeline import check

    options = given.pipeline()
    scales = {"lo_mm": _scale("--lo", lo, "--lo-mm", old_lo), "f0_n": _scale("--f0", f0, "--f0-n", old_f0),
              "v0_mm_s": _scale("--v-lo", v_lo, "--v0-mm-s", old_v_lo)}
    env, scores = check(candidates, options, scales)
    ranked = _ranked(list(scores))
    all_pass = all(s.verdict == "pass" for s in scores)
    if as_json:
        emit_json(check_document(env, options.compare, ranked))
    else:
        _print_all(env, ranked, all_pass)
    if not all_pass:
        raise typer.Exit(1)


def check_document(env, settings, ranked) -> dict:
    """The JSON of ``check --json`` (without ``schema_version``), candidates ranked."""
    return {"envelope": env.name, "envelope_title": env.title, "settings": settings.to_dict(),
            "all_pass": all(s.verdict == "pass" for s in ranked),
            "candidates": [dict(s.to_dict(), rank=i + 1) for i, s in enumerate(ranked)]}


def _scale(flag: str, value: Optional[float], old_flag: str, old: Optional[float]) -> Optional[float]:
    """A scale given by its flag or by the deprecated spelling (not both)."""
    from actuator_design.errors import UsageError

    if old is None:
        return value
    if value is not None:
        raise UsageError(f"give {flag} once ({old_flag} is its deprecated spelling)")
    o.deprecated(old_flag, flag)
    return old


def _print_all(env, ranked, all_pass: bool) -> None:
    out = console()
    out.print(f"Envelope [bold]{env.name}[/bold]: {env.title}")
    if env.erratum:
        out.print(f"Erratum: {env.erratum}")
    for i, s in enumerate(ranked):
        present(out, s.presentation(i + 1 if len(ranked) > 1 else None))
        out.print()
    if len(ranked) > 1:
        from rich.markup import escape
        from rich.table import Table

        grid = Table(title="Ranking", title_justify="left")
        for col in ("rank", "candidate", "score", "failed", "not assessed", "verdict"):
            grid.add_column(escape(col))
        for i, s in enumerate(ranked):
            grid.add_row(str(i + 1), s.candidate, f"{s.score:.1f}", str(len(s.failures)),
                         str(len(s.not_assessed)), s.verdict.upper())
        out.print(grid)
        n_pass = sum(s.verdict == "pass" for s in ranked)
        out.print(f"[bold]verdict: {'ALL PASS' if all_pass else f'{n_pass} of {len(ranked)} pass'}[/bold]")


command.__doc__ = _HELP
