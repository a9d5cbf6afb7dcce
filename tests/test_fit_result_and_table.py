"""FitResult JSON round trip and the tidy-table rules of the fit (laws, isometric rows, activation)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from actuator_design.domain.fit_result import load_fit_json
from actuator_design.errors import FitError, InputFileError, ValidationError
from actuator_design.work.fitting.table import fit_table, group_levels
from fit_data import force_length_samples, force_velocity_samples, parabola_from_vertex

LO, F0 = 0.027, 10.0


def _table(levels=(None,), *, eccentric=20, scale=None):
    frames = []
    for i, level in enumerate(levels):
        s = 1.0 if scale is None else scale[i]
        L, F = force_length_samples(parabola_from_vertex(-8.0, 1.0), LO, F0 * s, seed=i)
        V, FV = force_velocity_samples(F0 * s, 0.25, 0.1, seed=10 + i, eccentric=eccentric)
        fl = pd.DataFrame({"length": L, "force": F, "velocity": 0.0})
        fv = pd.DataFrame({"length": LO, "force": FV, "velocity": V})
        for frame in (fl, fv):
            if level is not None:
                frame["activation"] = level
            frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def _same(a, b, path="$"):
    """Recursive equality with a relative tolerance of 1e-14 for floats (mm <-> m conversions)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for key in a:
            _same(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert b == pytest.approx(a, rel=1e-14, abs=1e-300), path
    else:
        assert a == b, path


def test_report_round_trips_through_json(tmp_path):
    report = fit_table(_table((200e3, 300e3)), bounds="klute2002")
    doc = report.to_dict()
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(doc, allow_nan=False))
    _same(load_fit_json(path).to_dict(), doc)
    assert doc["schema_version"] == 1 and doc["kind"] == "fit"
    for key in ("k1", "k2", "k3", "lo_mm", "f0_n", "rms", "r2", "n", "status", "active_bounds"):
        assert key in doc["force_length"]
    for key in ("a_rel", "b_rel", "f0_n", "v0_mm_s", "rms", "r2", "n", "status", "active_bounds",
                "algebraic", "refined", "eccentric"):
        assert key in doc["force_velocity"]


@pytest.mark.parametrize("text, match", [
    ("{not json", "not valid JSON"),
    ('{"kind": "score"}', "not a fit result"),
    ('{"kind": "fit", "schema_version": 99}', "schema_version 99"),
    ('{"kind": "fit", "schema_version": 1, "force_length": {"k1": 1}}', "incomplete or malformed"),
])
def test_loading_a_bad_fit_file_is_an_input_file_error(tmp_path, text, match):
    path = tmp_path / "fit.json"
    path.write_text(text)
    with pytest.raises(InputFileError, match=match):
        load_fit_json(path)


def test_both_laws_split_isometric_and_velocity_rows():
    table = _table()
    report = fit_table(table)
    # isometric rows: the 200 force-length rows and the 10 isometric rows of the velocity series
    assert report.force_length.quality.n == 210
    # Hill rows: 200 concentric (10 isometric at Lo) + the force-length rows within 2 % of Lo
    near = np.abs(table.iloc[:200]["length"] / LO - 1) <= 0.02
    assert report.force_velocity.quality.n == 200 + int(near.sum())
    assert report.force_velocity.eccentric.n == 20
    assert report.force_length.k1 == pytest.approx(-8.0, abs=0.2)
    assert report.force_velocity.a_rel == pytest.approx(0.25, abs=0.02)


def test_activation_levels_are_fitted_separately_and_the_highest_is_maximal():
    report = fit_table(_table((100e3, 200e3, 300e3), scale=(0.3, 0.6, 1.0)), f0=F0, bounds="klute2002")
    assert [lv.activation for lv in report.levels] == [100e3, 200e3, 300e3]
    assert report.maximal_activation == 300e3
    assert report.force_length is report.levels[-1].force_length
    assert report.force_length.f0_source == "given" and report.levels[0].force_length.f0_source == "peak"
    assert report.levels[0].force_length.f0_n == pytest.approx(3.0, rel=0.01)
    assert report.levels[0].force_length.bounds is None and report.force_length.bounds["name"] == "klute2002"
    assert any("maximal activation: 300000" in n for n in report.notes)


def test_noisy_activation_values_form_one_level():
    groups = group_levels([299.6, 300.2, 100.1, 99.9, 200.0])
    assert [g.tolist() for g in groups] == [[99.9, 100.1], [200.0], [299.6, 300.2]]


def test_law_without_rows_is_an_error_but_both_skips_it():
    table = _table().iloc[:200].drop(columns="velocity")          # force-length rows only
    report = fit_table(table)
    assert report.force_velocity is None and any("force-velocity not fitted" in n for n in report.notes)
    with pytest.raises(ValidationError, match="no 'velocity' column"):
        fit_table(table, law="force-velocity")


def test_chunks_give_the_same_fit_as_one_frame():
    table = _table((200e3, 300e3))
    whole = fit_table(table)
    chunks = [table.iloc[i:i + 97] for i in range(0, len(table), 97)]
    streamed = fit_table(iter(chunks))
    assert streamed.force_length.k1 == pytest.approx(whole.force_length.k1, rel=1e-10)
    assert streamed.force_velocity.a_rel == pytest.approx(whole.force_velocity.a_rel, rel=1e-8)


def test_failure_at_the_maximal_level_raises_naming_the_level():
    table = _table((200e3, 300e3))
    top = table["activation"] == 300e3
    table.loc[top & (table["velocity"] == 0), "force"] = 4000.0 * (table["length"] - 0.02) ** 2  # convex
    with pytest.raises(FitError, match="activation 300000 \\(maximal\\): force-length data is not concave"):
        fit_table(table, law="force-length")


def test_failure_at_a_lower_level_is_a_note():
    table = _table((200e3, 300e3))
    low = table["activation"] == 200e3
    table.loc[low & (table["velocity"] == 0), "force"] = 4000.0 * (table["length"] - 0.02) ** 2
    report = fit_table(table, law="force-length")
    assert report.levels[0].force_length is None and not math.isnan(report.force_length.k1)
    assert any(n.startswith("activation 200000: force-length not fitted: force-length data is not concave")
               for n in report.notes)
