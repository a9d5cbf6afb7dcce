"""Input files for the report tests, written by the tests themselves (candidate files, tidy tables)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: A McKibben-like candidate: its constants lie outside eq (3) (k1 > -4.5, a_rel > 0.41).
MCKIBBEN = {"k1": -3.0, "k2": 6.5, "k3": -2.6, "a_rel": 0.6, "b_rel": 0.6, "eccentric_asymptote": 1.1}
#: The Woittiez et al. (1984) model rows of Tables 1 and 2: inside every bound.
MUSCLE = {"k1": -6.25, "k2": 12.5, "k3": -5.25, "a_rel": 0.25, "b_rel": 0.25, "eccentric_asymptote": 1.3}


def write_candidate(path: Path, params: dict, name: str | None = None) -> Path:
    """A candidate parameter TOML file."""
    lines = [f'name = "{name}"'] if name else []
    lines += ["[force_length]", *(f"{k} = {params[k]}" for k in ("k1", "k2", "k3")),
              "[force_velocity]", *(f"{k} = {params[k]}" for k in ("a_rel", "b_rel", "eccentric_asymptote")
                                    if k in params)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_tidy_table(path: Path, *, lo_mm=150.0, f0_n=400.0, v_lo_mm_s=300.0, k=(-6.25, 12.5, -5.25),
                     a_rel=0.3, b_rel=0.3, noise_n=2.0, seed=7) -> Path:
    """A tidy table of isometric (velocity 0) and shortening points from eq (1) and eq (2), in mm, N, mm/s."""
    rng = np.random.default_rng(seed)
    rows = []
    for l in np.linspace(0.75, 1.25, 11):
        f = f0_n * (k[0] * l * l + k[1] * l + k[2])
        rows += [(l * lo_mm, f + rng.normal(0, noise_n), 0.0) for _ in range(3)]
    for v in np.linspace(0.05, 0.9, 10):
        f = f0_n * (b_rel * (1 + a_rel) / (v + b_rel) - a_rel)
        rows.append((lo_mm, f + rng.normal(0, noise_n), v * v_lo_mm_s))
    text = "length [mm],force [N],velocity [mm/s]\n" + "".join("%.5f,%.5f,%.5f\n" % r for r in rows)
    path.write_text(text, encoding="utf-8")
    return path
