"""Start-up benchmarks: ``import actuator_design``, ``--help`` and each command's imports, against bare python.

Each command module (``actuator_design/cli/*_cmd.py``) imports its heavy modules inside the command
function, so ``--help`` stays light; the modules a command imports before it starts working are read
from those function bodies (``import`` statements, found with :mod:`ast`) and imported in a child
process together with the CLI, which is what running the command costs in imports. Modules the work
itself imports later, only when needed (cvxpy for a bound-active re-solve, scipy for a small fit's
t quantile), are not counted.
"""

from __future__ import annotations

import ast
from pathlib import Path

from benchmarks.harness import Measurement, python_cmd, run_child

CLI = Path(__file__).resolve().parents[1] / "actuator_design" / "cli"


def command_imports(module_path: Path) -> list[str]:
    """Modules imported inside the functions of one command module, sorted."""
    tree = ast.parse(module_path.read_text(encoding="utf-8"))
    names = set()
    for func in ast.walk(tree):
        if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(func):
            if isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module)
    return sorted(names)


def _import_argv(modules: list[str]) -> list[str]:
    return python_cmd("-c", "; ".join(f"import {m}" for m in modules))


def run(*, repeats: int) -> list[Measurement]:
    """Time the start-up cases; every ratio is against ``python -c pass`` timed in the same run."""
    reps = max(repeats, 5)
    out: list[Measurement] = []
    base, r, _, _ = run_child(python_cmd("-c", "pass"), repeats=reps)
    out.append(Measurement("start-up", "bare python -c pass", None, base, r))
    t, r, rss, _ = run_child(_import_argv(["actuator_design"]), repeats=reps)
    out.append(Measurement("start-up", "import actuator_design", None, t, r, peak_rss_mb=rss,
                           ratio_to="bare python", ratio=t / base,
                           note=f"{(t - base) * 1e3:.0f} ms over bare python; target < 0.15 s"))
    t, r, rss, _ = run_child(python_cmd("-m", "actuator_design", "--help"), repeats=reps)
    out.append(Measurement("start-up", "actuator-design --help", None, t, r, peak_rss_mb=rss,
                           ratio_to="bare python", ratio=t / base,
                           note=f"{(t - base) * 1e3:.0f} ms over bare python; target < 0.3 s"))
    for path in sorted(CLI.glob("*_cmd.py")):
        modules = ["actuator_design.cli.main", f"actuator_design.cli.{path.stem}", *command_imports(path)]
        t, r, rss, _ = run_child(_import_argv(modules), repeats=max(1, repeats))
        out.append(Measurement("command imports", path.stem.removesuffix("_cmd"), None, t, r, peak_rss_mb=rss,
                               ratio_to="bare python", ratio=t / base,
                               note=f"{(t - base) * 1e3:.0f} ms of imports"))
    return out
