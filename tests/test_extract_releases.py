"""Quick releases recorded continuously with a trigger and a re-stretch ramp after each release, checked
against the campaign generator's known truth (data/tools/generate_bench.py): the hold force comes from
the steady window just before the release, the velocity from the constant-force phase while the muscle
shortens, and the re-stretch ramps are recognized and left out."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.work.extract import extract_rigs, isotonic
import release_fixtures as rf

VARIANTS = ("bare", "damped")
#: Stated tolerances (as for the bundled campaign, tests/test_extract_campaign.py): hold force within
#: 0.1 N (noise 0.25 N over a 0.2 s window of 200 samples: 0.018 N; the load-cell offset is added to
#: the truth), the window at least 0.1 s long; velocity within
#: 5 % (bare: inertia while it speeds up) or 1 % (damped) of the true quasi-steady velocity at the
#: point's length; force within 4 N (bare) / 2 N (damped) of load + offset.
HOLD_TOL_N = 0.1
VELOCITY_REL_TOL = {"bare": 0.05, "damped": 0.01}
LOAD_TOL_N = {"bare": 4.0, "damped": 2.0}


@pytest.fixture(scope="module", params=VARIANTS)
def recording(generator, request, tmp_path_factory):
    columns, truth = rf.continuous_releases(generator, request.param)
    path = rf.write_csv(tmp_path_factory.mktemp("releases") / f"{request.param}.csv", columns)
    return request.param, extract_rigs(path), truth, generator.RECORDING["force_offset_n"]


def test_every_release_is_isotonic_and_its_restretch_excluded(recording):
    """Without the exclusion the constant-speed re-stretch made these 'isovelocity' at minus the ramp speed."""
    _, extraction, truth, _ = recording
    assert len(extraction.points) == len(truth) and not extraction.skipped
    for p, row in zip(extraction.points, truth):
        assert p.protocol == "isotonic" and p.velocity_m_s > 0
        assert "re-stretch ramp from" in p.evidence and "excluded" in p.evidence
        assert p.window_s[1] < row["restretch_s"]     # before the re-stretch starts


def test_hold_force_is_the_steady_force_just_before_the_release(recording):
    """The trial found from the trigger starts halfway through the previous trial's re-stretch and hold:
    the hold window must not reach back into it."""
    _, extraction, truth, offset = recording
    for k, (p, row) in enumerate(zip(extraction.points, truth)):
        d = p.diagnostics
        assert d["isometric_force_n"] == pytest.approx(row["hold_force_n"] + offset, abs=HOLD_TOL_N)
        h0, h1 = d["hold_window_s"]
        assert row["release_s"] - 0.25 < h0 < h1 < row["release_s"] and h1 - h0 >= 0.1
        if k:
            previous_restretch_end = truth[k - 1]["restretch_s"]
            assert h0 > previous_restretch_end
        # the Savitzky-Golay velocity rises up to half its span before the trigger
        assert d["release_s"] == pytest.approx(row["release_s"], abs=isotonic.SPAN_S / 2)


def test_velocity_over_the_constant_force_phase_only(recording):
    variant, extraction, truth, offset = recording
    for p, row in zip(extraction.points, truth):
        table = row["steady_velocity_table"]
        v_true = float(np.interp(p.length_m, table["length_m"], table["velocity_m_s"]))
        assert p.velocity_m_s == pytest.approx(v_true, rel=VELOCITY_REL_TOL[variant])
        assert p.force_n == pytest.approx(row["load_n"] + offset, abs=LOAD_TOL_N[variant])
        assert p.diagnostics["release_s"] < p.window_s[0] < p.window_s[1] <= p.diagnostics["shortening_end_s"]
