"""The fit range (actuator_design.work.fitting.fit_range): a warning when most force-length samples lie
outside eq (3)'s operating range, and a fit restricted to a range in L/Lo with Lo iterated, checked
against numpy's least-squares polynomial on the rows the range selects."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from actuator_design.cli.main import main
from actuator_design.errors import ValidationError
from actuator_design.work.fitting.table import fit_table

LO, F_LO = 0.03, 2.0          # a 30 mm rat muscle, 2 N


def _true_force(l):
    """Eq (1) with k = (-6.25, 12.5, -5.25) up to 1.2 Lo, then a flatter (linear) descending limb."""
    quad = F_LO * (-6.25 * l * l + 12.5 * l - 5.25)
    at, slope = F_LO * (-6.25 * 1.44 + 15.0 - 5.25), F_LO * (-12.5 * 1.2 + 12.5) * 0.4
    return np.where(l <= 1.2, quad, at + slope * (l - 1.2))


def _descending_limb_table(rng):
    """Holds mostly on the descending limb, 0.84-1.73 Lo like a digitized EDL curve, 3 repeats each,
    1 % load-cell noise."""
    l = np.repeat(np.r_[np.linspace(0.84, 1.2, 5), np.linspace(1.27, 1.73, 8)], 3)
    force = _true_force(l) + rng.normal(0, 0.01 * F_LO, l.size)
    return pd.DataFrame({"length": l * LO, "force": force})


def test_most_samples_outside_the_operating_range_give_a_warning():
    table = _descending_limb_table(np.random.default_rng(1))
    report = fit_table(table, law="force-length")
    assert any("lie outside 0.7–1.2 L/Lo" in n for n in report.notes)
    inside = table[(table.length / report.force_length.lo_m).between(0.7, 1.2)]
    share = 1 - len(inside) / len(table)
    assert any(f"{share:.0%} of the force-length samples" in n for n in report.notes)


def test_a_range_fits_only_its_rows_at_a_self_consistent_lo():
    table = _descending_limb_table(np.random.default_rng(2))
    report = fit_table(table, law="force-length", length_range=(0.7, 1.2))
    fl = report.force_length
    # a fixed point: the rows within 0.7-1.2 of the returned Lo are the rows it was fitted on, and
    # numpy's quadratic through them has its vertex at that Lo
    rows = table[(table.length / fl.lo_m).between(0.7, 1.2)]
    c = np.polyfit(rows.length, rows.force, 2)
    assert fl.lo_m == pytest.approx(-c[1] / (2 * c[0]), rel=1e-9)
    assert (fl.k1, fl.k2, fl.k3) == pytest.approx(tuple(c * [fl.lo_m ** 2, fl.lo_m, 1.0] / fl.f0_n), rel=1e-6)
    assert fl.lo_m == pytest.approx(LO, rel=0.02) and fl.k1 == pytest.approx(-6.25, rel=0.1)
    assert any(f"on {len(rows)} of {len(table)} isometric rows within 0.7–1.2 L/Lo" in n for n in report.notes)
    assert not any("lie outside" in n for n in report.notes)
    whole = fit_table(table, law="force-length").force_length
    assert abs(whole.k1 + 6.25) > 2 * abs(fl.k1 + 6.25)     # the unrestricted fit is pulled by the limb


def test_a_range_with_lo_given_selects_once():
    table = _descending_limb_table(np.random.default_rng(3))
    fl = fit_table(table, law="force-length", lo=LO, length_range=(0.7, 1.2)).force_length
    rows = table[(table.length / LO).between(0.7, 1.2)]
    c = np.polyfit(rows.length / LO, rows.force, 2)
    assert (fl.k1, fl.k2, fl.k3) == pytest.approx(tuple(c / np.polyval(c, 1.0)), rel=1e-6)


def test_a_range_with_too_few_lengths_is_refused():
    table = _descending_limb_table(np.random.default_rng(4))
    with pytest.raises(ValidationError, match="distinct lengths lie within"):
        fit_table(table, law="force-length", lo=LO, length_range=(0.5, 0.86))


def test_range_flag_reaches_the_fit(tmp_path, capsys):
    table = _descending_limb_table(np.random.default_rng(5))
    path = tmp_path / "edl.csv"
    path.write_text("length [mm],force [N]\n" + "".join(f"{L * 1e3:.5f},{F:.5f}\n" for L, F in table.values))
    assert main(["fit", str(path), "--range", "0.7:1.2", "--json"]) == 0
    assert "within 0.7–1.2 L/Lo" in capsys.readouterr().out
    assert main(["fit", str(path), "--range", "1.2:0.7"]) == 2
