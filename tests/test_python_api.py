"""The Python API: what a notebook user has in, self-reporting results out, the CLI's answers."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import actuator_design as ad
from actuator_design.cli.main import main
from actuator_design.errors import FitError, UnitError
from actuator_design.resources import data_file
from report_inputs import write_tidy_table

BENCH = data_file("bench")
CAMPAIGN = [BENCH / "mckibben_bare_isometric.csv", BENCH / "mckibben_bare_quick_release.tdms"]


@pytest.fixture
def table_mm(tmp_path):
    return pd.read_csv(write_tidy_table(tmp_path / "t.csv"))


def _si(frame_mm):
    return pd.DataFrame({"length": frame_mm["length [mm]"] / 1e3, "force": frame_mm["force [N]"],
                         "velocity": frame_mm["velocity [mm/s]"] / 1e3})


def test_a_dataframe_in_mm_and_the_same_data_in_si_give_the_same_fit(table_mm):
    in_mm = ad.fit(table_mm)
    in_si = ad.fit(_si(table_mm), units="SI")
    assert in_mm.force_length.k1 == pytest.approx(in_si.force_length.k1, rel=1e-12)
    assert in_mm.force_length.lo_m == pytest.approx(in_si.force_length.lo_m, rel=1e-12)
    assert in_mm.force_velocity.a_rel == pytest.approx(in_si.force_velocity.a_rel, rel=1e-9)
    assert in_mm.force_length.lo_m == pytest.approx(0.150, rel=0.01)   # mm read as mm, not as m


def test_a_unitless_dataframe_is_refused(table_mm):
    with pytest.raises(UnitError, match=r"column 'length' has no unit.*'length \[mm\]'.*units=\"SI\""):
        ad.fit(_si(table_mm))


def test_the_api_fit_equals_the_cli_json(tmp_path, capsys):
    path = write_tidy_table(tmp_path / "t.csv")
    assert main(["fit", str(path), "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    cli.pop("schema_version")
    doc = ad.fit(path).to_dict()
    doc.pop("schema_version")
    assert doc == cli


def test_the_api_check_and_assess_equal_the_cli_json(tmp_path, capsys):
    fit_path = tmp_path / "fit.json"
    assert main(["fit", *map(str, CAMPAIGN), "--lo", "300", "-o", str(fit_path)]) == 0
    capsys.readouterr()
    assert main(["check", str(fit_path), "--json"]) == 1
    cli = json.loads(capsys.readouterr().out)["candidates"][0]
    cli.pop("rank")
    assert ad.check(fit_path).to_dict() == cli
    assert ad.check(ad.fit(CAMPAIGN, lo=0.3)).to_dict()["criteria"] == cli["criteria"]
    assert main(["report", *map(str, CAMPAIGN), "--lo", "300", "-o", str(tmp_path / "r"), "--format", "html",
                 "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["reports"][0]["assessment"]
    mine = ad.assess(CAMPAIGN, lo=0.3).to_dict()
    for key in ("verdict", "score", "candidate", "fit", "points", "findings", "extraction"):
        assert mine[key] == report[key], key


@pytest.mark.parametrize("make", ["fit", "score", "assessment", "envelope", "design"])
def test_results_report_themselves(make, table_mm):
    import html5lib
    import matplotlib

    matplotlib.use("Agg")
    fit = ad.fit(table_mm)
    makers = {"fit": lambda: fit, "score": lambda: ad.check(fit), "assessment": lambda: ad.assess([table_mm]),
              "envelope": ad.envelope,
              "design": lambda: ad.predict_design(data_file("designs") / "bare_mckibben.toml")}
    result = makers[make]()
    assert len(repr(result)) < 300 and repr(result).startswith("<")
    text = result.report()
    assert text.strip() and any(word in text for word in ("verdict", "Force-length", "bounds", "FLo = F(L0"))
    html5lib.HTMLParser(strict=True).parseFragment(result._repr_html_())
    frame = result.to_frame()
    assert isinstance(frame, pd.DataFrame) and len(frame) > 0
    ax = result.plot()
    assert isinstance(ax, matplotlib.axes.Axes) and ax.has_data()


def test_the_report_text_is_what_the_cli_prints(tmp_path, capsys):
    path = write_tidy_table(tmp_path / "t.csv")
    assert main(["fit", str(path)]) == 0
    printed = [line.strip("│┃ ") for line in capsys.readouterr().out.splitlines()]
    for line in ad.fit(path).report().splitlines():
        if line and not set(line) <= set("- "):
            cells = line.split()
            assert any(all(c in p for c in cells) for p in printed), line


def test_a_failed_part_says_so_everywhere():
    """A Hill fit that cannot be made (two releases for three constants) is a note in report(),
    to_dict() and to_frame() alike, and the force-length part is kept."""
    lengths = np.array([105.0, 115.0, 125.0, 135.0, 165.0, 175.0, 185.0, 195.0])   # none within 2 % of Lo
    frame = pd.DataFrame({"length [mm]": np.r_[lengths, 150.0, 150.0],
                          "force [N]": np.r_[400 * (-6.25 * (lengths / 150) ** 2 + 12.5 * lengths / 150 - 5.25),
                                             250.0, 150.0],
                          "velocity [mm/s]": np.r_[np.zeros(8), 100.0, 200.0]})
    fit = ad.fit(frame)
    assert fit.force_velocity is None and fit.force_length is not None
    note = next(n for n in fit.notes if n.startswith("force-velocity parameters not assessed"))
    assert note in fit.report() and note in fit.to_dict()["notes"]
    assert set(fit.to_frame()["law"]) == {"force_length"}


def test_import_is_lazy():
    code = ("import sys, actuator_design as ad; assert 'numpy' not in sys.modules, sorted(sys.modules); "
            "ad.envelope; assert 'actuator_design.api' in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_dataframe_is_mapped_as_the_same_csv_is(tmp_path, capsys):
    """A pressure column maps to activation in a DataFrame as in a CSV: three levels, the CLI's fit."""
    rows = []
    for level, f_lo in ((200.0, 150.0), (400.0, 300.0), (600.0, 450.0)):
        for l in np.linspace(0.7, 1.25, 12):
            rows.append((150.0 * l, f_lo * (-6.25 * l * l + 12.5 * l - 5.25), 0.0, level))
    frame = pd.DataFrame(rows, columns=["length [mm]", "force [N]", "velocity [mm/s]", "pressure [kPa]"])
    path = tmp_path / "holds.csv"
    frame.to_csv(path, index=False)
    assert main(["fit", str(path), "--law", "force-length", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    api = ad.fit(frame, law="force-length").to_dict()
    assert len(api["activation"]["levels"]) == 3 == len(cli["activation"]["levels"])
    assert api["force_length"]["f0_n"] == pytest.approx(cli["force_length"]["f0_n"], rel=1e-12)
    assert api["force_length"]["f0_n"] == pytest.approx(450.0, rel=1e-6)


def _fitted(report) -> dict:
    fl, fv = report.force_length, report.force_velocity.refined
    return {"k": (fl.k1, fl.k2, fl.k3), "lo": fl.lo_m, "f0": fl.f0_n, "a": fv.a_rel, "b": fv.b_rel, "v0": fv.v0_m_s}


@pytest.mark.parametrize("name", ["mckibben_bare", "mckibben_damped"])
def test_an_extraction_is_fitted_as_its_files_are(name):
    """fit(extract(files)) is fit(files): the points fitted as extracted (releases already passive-
    subtracted, which the fit does not repeat); rel 1e-12 for the merge order of the sums."""
    files = [data_file("bench", f"{name}_isometric.csv"), data_file("bench", f"{name}_quick_release.tdms")]
    direct, staged = _fitted(ad.fit(files, lo=0.3)), _fitted(ad.fit(ad.extract(files), lo=0.3))
    for key, value in direct.items():
        np.testing.assert_allclose(staged[key], value, rtol=1e-12, err_msg=key)


def test_an_extraction_mixed_with_files_is_refused():
    files = [data_file("bench", "mckibben_bare_isometric.csv")]
    with pytest.raises(ValueError, match="give extractions alone"):
        ad.fit([ad.extract(files), files[0]])


def test_an_lo_given_in_mm_to_python_says_lo_is_in_metres():
    length = np.linspace(0.16, 0.24, 30)
    force = 300 * (1 - ((length - 0.2) / 0.1) ** 2)
    with pytest.raises(FitError) as info:
        ad.fit_force_length(length, force, lo=200)
    assert "Lo = 200 m" in str(info.value) and "outside the measured lengths 0.16–0.24 m (lo is in metres" in str(info.value)
