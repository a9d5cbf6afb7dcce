"""Fuzzing every reader with arbitrary bytes and mutated valid files: only the package's own errors may
escape, and each names the file. Examples per test: ACTUATOR_DESIGN_FUZZ_EXAMPLES (default 100)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from actuator_design.errors import ActuatorDesignError
from actuator_design.work.rigs import inspect_rig, read_bench

import rig_fixtures as F

EXAMPLES = int(os.environ.get("ACTUATOR_DESIGN_FUZZ_EXAMPLES", "100"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize="CI" in os.environ,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
FORMATS = [None, "aurora_ddf", "csv_generic", "bluehill_csv", "xlsx", "tdms", "parquet"]

SEED_WRITERS = {
    "ddf": (lambda p: F.write_aurora(p, n=12), "seed.ddf"),
    "csv": (F.write_csv_comments, "seed.csv"),
    "european": (F.write_csv_european, "seed_eu.csv"),
    "bluehill": (F.write_bluehill, "seed_bh.csv"),
    "xlsx": (F.write_xlsx, "seed.xlsx"),
    "tdms": (F.write_tdms, "seed.tdms"),
    "parquet": (F.write_parquet, "seed.parquet"),
}


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("rigs-fuzz")


@pytest.fixture(scope="module")
def seeds(work) -> dict[str, bytes]:
    return {name: writer(work / file).read_bytes() for name, (writer, file) in SEED_WRITERS.items()}


def _run(path: Path, data: bytes, fmt: str | None) -> None:
    path.write_bytes(data)
    for call in (read_bench, inspect_rig):
        try:
            call(path, format=fmt)
        except ActuatorDesignError as exc:
            line = exc.one_line()
            assert str(path) in line, line
            assert "\n" not in line
    assert path.read_bytes() == data


@st.composite
def mutated(draw, seed: bytes):
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["flip", "delete", "insert", "truncate", "duplicate"]))
        if not data:
            break
        at = draw(st.integers(0, len(data) - 1))
        if kind == "flip":
            data[at] = draw(st.integers(0, 255))
        elif kind == "delete":
            del data[at: at + draw(st.integers(1, 64))]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=16) | st.sampled_from(
                [b"\t", b",", b";", b"\n", b"\r", b'"', b"NaN", b"abc", b"-", b"1e999", b"\x00", b"(mm)"]))
        elif kind == "truncate":
            del data[at:]
        else:
            end = min(len(data), at + draw(st.integers(1, 200)))
            data[at:at] = data[at:end]
    return bytes(data)


@pytest.mark.parametrize("fmt", FORMATS)
@FUZZ
@given(data=st.binary(max_size=2048))
def test_arbitrary_bytes(work, fmt, data):
    _run(work / f"bytes-{fmt}.bin", data, fmt)


@pytest.mark.parametrize("seed", sorted(SEED_WRITERS))
@FUZZ
@given(data=st.data())
def test_mutated_valid_files(work, seeds, seed, data):
    blob = data.draw(mutated(seeds[seed]))
    fmt = data.draw(st.sampled_from(FORMATS[:1] * 3 + FORMATS[1:]))
    _run(work / f"mutated-{seed}{Path(SEED_WRITERS[seed][1]).suffix}", blob, fmt)


@FUZZ
@given(lines=st.lists(st.text(alphabet=st.sampled_from(list("0123456789.,;\t -eE\"()[]abmN#:")),
                              max_size=30), max_size=12))
def test_text_tables(work, lines):
    _run(work / "text.csv", "\n".join(lines).encode("utf-8"), None)
