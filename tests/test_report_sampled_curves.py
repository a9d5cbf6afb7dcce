"""Reports of candidates given as sampled curves (a simulator's or a test's normalized points)."""

from __future__ import annotations

import numpy as np

from actuator_design.cli.main import main
from actuator_design.models import force_length, hill_force_normalized


def test_report_of_sampled_force_length_and_force_velocity_curves(tmp_path, capsys):
    l = np.linspace(0.7, 1.2, 26)
    v = np.linspace(0.0, 1.0, 21)
    fl = tmp_path / "sim_fl.csv"
    fv = tmp_path / "sim_fv.csv"
    fl.write_text("l,f\n" + "".join(f"{a:.4f},{b:.6f}\n" for a, b in zip(l, force_length(l, -6.25, 12.5, -5.25))))
    fv.write_text("v,f\n" + "".join(f"{a:.4f},{b:.6f}\n" for a, b in zip(v, hill_force_normalized(v, 0.25, 0.25))))
    out = tmp_path / "sim"
    assert main(["report", str(fl), str(fv), "-o", str(out), "--format", "html"]) == 0
    html = (tmp_path / "sim.html").read_text(encoding="utf-8")
    assert "candidate, sampled (26 samples)" in html
    assert "Force-velocity" in html
