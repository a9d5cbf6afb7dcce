"""The shipped database matches the printed Tables 1 and 2 of Klute et al. (2002) digit for digit."""

from __future__ import annotations

import re
import tomllib

import pytest

from actuator_design.domain.literature import load_literature
from actuator_design.resources import data_file

SEED = "seeds/001_12fe557c34443521.txt"

TABLE1_FIELDS = ("k1", "k2", "k3", "lo_mm", "f_lo_n")
TABLE2_FIELDS = ("a_rel", "f_lo_n", "b_rel", "v_lo_mm_s")


def _printed_rows(text: str, caption: str, n_rows: int) -> dict[str, list[str]]:
    """Rows of a printed table in the seed text: 'Label<footnote>' -> its printed tokens."""
    start = text.index(caption)
    rows: dict[str, list[str]] = {}
    for line in text[start:].splitlines():
        m = re.match(r"^(Rat|Frog|Cat|Human|Model)(\d) (.+)$", line.strip())
        if m:
            key = f"{m.group(1)}{m.group(2)}"
            tokens = [t for t in m.group(3).replace("–", "-").split() if t not in ("mm", "N")]
            rows.setdefault(key, tokens)
        if len(rows) == n_rows:
            break
    return rows


def _seed_key(row) -> str:
    return ("Model" if row.label == "Skeletal Muscle Model" else row.label) + str(row.footnote)


@pytest.fixture(scope="module")
def seed_text(shared_dir):
    return (shared_dir / SEED).read_text("utf-8")


def test_database_has_every_printed_row():
    db = load_literature()
    assert [r.id for r in db.table(1)] == ["t1-rat1", "t1-frog2", "t1-cat3", "t1-human4", "t1-model5"]
    assert [r.id for r in db.table(2)] == ["t2-rat1", "t2-frog2", "t2-cat3", "t2-human4", "t2-model5",
                                           "t2-human6", "t2-human7", "t2-human8"]


def test_table1_values_match_the_printed_table(seed_text):
    printed = _printed_rows(seed_text, "Table 1. Isometric Force v. Length", 5)
    for row in load_literature().table(1):
        tokens = printed[_seed_key(row)]
        assert [row.printed[f] for f in TABLE1_FIELDS] == tokens[:5], row.id
        statistic = " ".join(tokens[5:]).replace("r2", "r²")
        assert (row.fit_statistic or "—") == statistic, row.id


def test_table2_values_match_the_printed_table(seed_text):
    printed = _printed_rows(seed_text, "Table 2. Force v. Velocity", 8)
    for row in load_literature().table(2):
        tokens = printed[_seed_key(row)]
        ours = [row.printed.get(f, "—") for f in TABLE2_FIELDS]
        assert ours == tokens, row.id


def test_missing_values_stay_missing_not_zero():
    db = load_literature()
    for row_id in ("t2-model5", "t2-human8"):
        row = db.get(row_id)
        assert row.f_lo_n is None and row.v_lo_mm_s is None
        assert "f_lo_n" not in row.printed
    assert db.get("t1-model5").fit_statistic is None
    assert db.get("t1-model5").length_range is None


@pytest.mark.parametrize("row_id, expected", [
    ("t1-rat1", (0.7, 1.2)), ("t1-frog2", (0.68, 1.34)), ("t1-cat3", (0.73, 1.35)),
    ("t1-human4", (0.82, 1.28)),
])
def test_valid_length_ranges_come_from_the_footnotes(seed_text, row_id, expected):
    row = load_literature().get(row_id)
    assert row.length_range == expected
    lo, hi = (f"{x:g}" for x in expected)
    flat = " ".join(seed_text.split())
    assert f"{lo} Lo ≤ L ≤ {hi} Lo" in flat


def test_footnote_texts_are_kept_as_printed(seed_text):
    flat = " ".join(seed_text.replace("◦", "°").split())
    for row in load_literature().rows:
        assert row.footnote_text, row.id
        assert f"{row.footnote}{row.footnote_text}" in flat, row.id


def test_temperatures_and_species_follow_the_footnotes():
    db = load_literature()
    assert db.get("t1-rat1").temperature_c == 17.5 and "17.5°C" in db.get("t1-rat1").footnote_text
    assert db.get("t2-rat1").temperature_c == 38 and "38°C" in db.get("t2-rat1").footnote_text
    assert db.get("t2-human4").preparation == "in vivo"
    assert {r.preparation for r in db.rows if r.label == "Skeletal Muscle Model"} == {"model"}
    for row in db.rows:
        if row.temperature_c is not None:
            assert f"{row.temperature_c:g}°C" in row.footnote_text, row.id


def test_every_citation_key_is_in_the_bibtex_file():
    from pybtex.database import parse_string

    bib = parse_string(data_file("literature", "references.bib").read_text("utf-8"), "bibtex")
    envelope = tomllib.loads(data_file("literature", "klute2002_envelope.toml").read_text("utf-8"))
    keys = {r.citation_key for r in load_literature().rows} | {envelope["citation_key"]}
    keys |= set(envelope["eccentric"]["asymptote_citations"])
    keys |= set(envelope["eccentric"]["literature_range_citations"])
    assert keys <= set(bib.entries)


def test_rows_serialize_to_plain_json():
    import json

    for row in load_literature().rows:
        again = json.loads(json.dumps(row.to_dict(), allow_nan=False))
        assert again["id"] == row.id
