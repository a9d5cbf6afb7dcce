"""Envelopes: the published preset with its erratum, derived bounds, and the curve bands."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design.domain.envelope import (
    compare_bounds, derive_envelope, envelope_from_selection, get_envelope, printed_decimals,
)
from actuator_design.domain.literature import load_literature
from actuator_design.errors import ValidationError
from actuator_design.models import force_length


def test_published_preset_applies_the_eq3_erratum():
    env = get_envelope("klute2002")
    assert env.bounds == {"k1": (-13.5, -4.5), "k2": (9.0, 28.2), "k3": (-14.0, -3.5),
                          "a_rel": (0.12, 0.41), "b_rel": (0.12, 0.41)}
    for lo, hi in env.bounds.values():
        assert lo < hi
    assert env.printed_equations["3a"] == "−4.5 ≤ k1 ≤ −13.5"
    assert "reversed" in env.erratum and "3a" in env.erratum and "3c" in env.erratum
    assert env.length_range == (0.7, 1.2) and env.velocity_abs_max == 1.0
    assert env.eccentric_asymptote == 1.3 and env.eccentric_range == (1.2, 1.8)


def test_bounds_derived_from_all_table1_rows():
    db = load_literature()
    env = derive_envelope(db.table(1))
    assert env.bounds == {"k1": (-13.43, -4.50), "k2": (8.95, 28.23), "k3": (-13.96, -3.45)}
    assert env.printed_bounds["k1"] == ("-13.43", "-4.50")


def test_bounds_from_table2_without_human4_match_eq3d_3e():
    db = load_literature()
    rows = [r for r in db.table(2) if r.id != "t2-human4"]
    env = derive_envelope(rows)
    assert env.bounds["a_rel"] == (0.12, 0.41)
    assert env.bounds["b_rel"] == (0.12, 0.41)


def test_band_at_resting_length_spans_the_literature_curves():
    band = get_envelope("klute2002").force_length_band
    lo, hi = band.at(1.0)
    assert lo == pytest.approx(0.84, abs=1e-9)    # Human4: -13.43 + 28.23 - 13.96
    assert hi == pytest.approx(1.02, abs=1e-9)    # Frog2: -6.79 + 14.69 - 6.88


def test_band_uses_only_rows_valid_at_each_length():
    band = get_envelope("klute2002").force_length_band
    human_at_07 = force_length(0.7, -13.43, 28.23, -13.96)
    assert human_at_07 == pytest.approx(-0.7797, abs=1e-12)   # the extrapolation artefact the README names
    lo, hi = band.at(0.7)
    # At 0.7 Lo only rat (0.7-1.2), frog (0.68-1.34) and the model (no range) are valid.
    expected = [force_length(0.7, -4.50, 8.95, -3.45), force_length(0.7, -6.79, 14.69, -6.88),
                force_length(0.7, -6.25, 12.50, -5.25)]
    assert lo == pytest.approx(min(expected)) and hi == pytest.approx(max(expected))
    assert lo > 0
    i = int(np.argmin(np.abs(band.x - 0.7)))
    assert band.lower_row[i] == "t1-frog2" and band.n_valid[i] == 3


def test_the_box_admits_far_more_than_the_band_at_resting_length():
    env = get_envelope("klute2002")
    corners = [force_length(1.0, k1, k2, k3) for k1 in env.bounds["k1"] for k2 in env.bounds["k2"]
               for k3 in env.bounds["k3"]]
    assert min(corners) == pytest.approx(-18.5) and max(corners) == pytest.approx(20.2)


def test_force_velocity_band_is_one_at_isometric_and_excludes_human4():
    env = get_envelope("klute2002")
    assert "t2-human4" not in env.force_velocity_band.row_ids
    lo, hi = env.force_velocity_band.at(0.0)
    assert lo == pytest.approx(1.0) and hi == pytest.approx(1.0)


def test_compare_bounds_explains_the_differences():
    diffs = {d.parameter: d for d in compare_bounds(get_envelope("klute2002"), get_envelope("all-rows"))}
    assert diffs["k2"].other == (8.95, 28.23)
    assert "t1-human4=28.23" in diffs["k2"].outside and "28.2" in diffs["k2"].explanation
    assert diffs["a_rel"].outside == ("t2-human4=0.81",)
    assert "Wilkie (1950)" in diffs["a_rel"].explanation


def test_selection_by_species_and_preparation():
    db = load_literature()
    cat = envelope_from_selection(db, species=["cat"])
    assert {r.id for r in cat.rows} == {"t1-cat3", "t2-cat3"}
    assert cat.bounds["k1"] == (-5.71, -5.71)
    models = envelope_from_selection(db, preparation=["model"])
    assert {r.id for r in models.rows} == {"t1-model5", "t2-model5", "t2-human6", "t2-human7", "t2-human8"}
    with pytest.raises(ValidationError, match="unknown preparation"):
        envelope_from_selection(db, preparation=["in silico"])


def test_unknown_envelope_and_empty_selection_are_errors():
    with pytest.raises(ValidationError, match="unknown envelope 'nope'"):
        get_envelope("nope")
    with pytest.raises(ValidationError, match="no literature rows"):
        envelope_from_selection(load_literature(), species=["dog"])


@pytest.mark.parametrize("text, decimals", [("28.2", 1), ("-13.5", 1), ("0.12", 2), ("3000", 0)])
def test_printed_decimals(text, decimals):
    assert printed_decimals(text) == decimals


def test_envelope_serializes_with_bounds_as_pairs():
    import json

    doc = json.loads(json.dumps(get_envelope().to_dict(), allow_nan=False))
    assert doc["bounds"]["k1"] == [-13.5, -4.5]
    assert doc["force_length_band"]["edges"]["lower"][0]["row"] == "t1-frog2"
