"""The per-file load path: its faster parts give what the general ones give.

The table of one chunk is built from one 2-D array (as pandas builds it column by column), metadata
is copied as :func:`copy.deepcopy` copies it, a digest handed in is recorded without hashing the file
again, and the plain-CSV check tells lone carriage returns as the head copy did.
"""

from __future__ import annotations

import copy
import hashlib
import pickle

import numpy as np
import pandas as pd
import pytest

from actuator_design.work.rigs import arrow_csv, open_bench, read_bench, tidy
from actuator_design.work.rigs import source as source_mod
from actuator_design.work.rigs.stream import _frame
from rig_fixtures import write_csv_brackets, write_csv_comments, write_csv_units_row


@pytest.fixture
def rig_csv(tmp_path):
    return write_csv_comments(tmp_path / "rig.csv")


def _columns(rng, n, names):
    return {name: rng.normal(size=n) * 10.0 ** rng.integers(-6, 6) for name in names}


@pytest.mark.parametrize("names", [["time", "length", "force"], ["time", "length", "force", "velocity", "stim"],
                                   ["length", "force"]])
def test_one_block_frame_equals_pandas_own_construction(names):
    rng = np.random.default_rng(7)
    data = _columns(rng, 2750, names)
    built, reference = _frame(data, names), pd.DataFrame(data, columns=names, copy=False)
    pd.testing.assert_frame_equal(built, reference, check_exact=True)
    assert list(built.columns) == names and built.columns.dtype == reference.columns.dtype
    assert isinstance(built.index, pd.RangeIndex) and built.index.equals(reference.index)
    for name in names:
        assert built[name].to_numpy().tobytes() == data[name].tobytes()


def test_frame_with_integer_trials_keeps_them_int64():
    data = {"time": np.arange(6) / 1e3, "force": np.linspace(0.1, 0.6, 6), "trial": np.array([1, 1, 1, 2, 2, 2])}
    built = _frame(data, list(data))
    assert list(built.dtypes) == [np.float64, np.float64, np.int64]
    pd.testing.assert_frame_equal(built, pd.DataFrame(data), check_exact=True)


def test_column_labels_are_not_shared_between_tables():
    data = {"time": np.arange(3.0), "force": np.ones(3)}
    first = _frame(data, list(data))
    first.columns.name = "renamed"
    assert _frame(data, list(data)).columns.name is None


def test_metadata_copy_equals_deepcopy_and_keeps_shared_parts_shared():
    header = {"Rate 1": "5.00000 mm/min", "comments": ["servo gain 0.3"]}
    trial = {"source": "a.csv", "header": header, "sample_rate_hz": 1000.0, "notes": [], "units": {"force": "N"}}
    meta = {"schema_version": 1, "source": "a.csv, b.csv", "header": header, "trials": [trial, dict(trial)],
            "calibration": None, "protocol": [{"step": 1, "value": np.float64(2.5), "pair": (1, [2])}],
            "sha256": "0" * 64, "trial": 3, "flag": True}
    copied, reference = tidy.copy_metadata(meta), copy.deepcopy(meta)
    assert copied == reference == meta
    assert pickle.dumps(copied) == pickle.dumps(reference)          # the same sharing, object for object
    assert copied["header"] is copied["trials"][0]["header"] and copied["header"] is not header
    copied["trials"][1]["notes"].append("changed")
    assert meta["trials"][1]["notes"] == []


def test_table_attrs_are_a_copy_of_the_stream_metadata(rig_csv):
    stream = open_bench(rig_csv, mapping={"length": "length", "force": "force"})
    table = stream.table()
    assert table.attrs[tidy.ATTRS_KEY] == stream.metadata
    table.attrs[tidy.ATTRS_KEY]["header"]["added"] = "x"
    assert "added" not in stream.metadata["header"]


def test_a_digest_handed_in_is_recorded_and_the_file_not_hashed_again(rig_csv, monkeypatch):
    actual = hashlib.sha256(rig_csv.read_bytes()).hexdigest()
    expected = read_bench(rig_csv).attrs[tidy.ATTRS_KEY]

    def refuse(path):
        raise AssertionError(f"{path} hashed again")

    monkeypatch.setattr(source_mod, "file_sha256", refuse)
    stream = open_bench(rig_csv, sha256=actual)
    assert stream.metadata == expected and stream.metadata["sha256"] == actual
    assert stream.table().attrs[tidy.ATTRS_KEY] == expected


def test_a_digest_is_one_file_s(tmp_path):
    from actuator_design.errors import UsageError

    paths = [write_csv_brackets(tmp_path / "a.csv"), write_csv_units_row(tmp_path / "b.csv")]
    with pytest.raises(UsageError, match="one path"):
        open_bench(paths, sha256="0" * 64)


@pytest.mark.parametrize("head, plain", [(b"t,x\n1,2\n", True), (b"t,x\r\n1,2\r\n", True), (b"t,x\r1,2\r", False),
                                         (b"t,x\r\r\n1,2\r\n", False), (b"t,x\r\n1,2\r", False),
                                         (b"t,x\n1,2\n\r", False), (b"\r\n\r\nt\r\n", True)])
def test_plain_check_tells_lone_carriage_returns(head, plain):
    old_rule = b"\r" not in head.replace(b"\r\n", b"")                     # the rule it replaces
    assert old_rule is plain
    offset = arrow_csv.data_offset(head, 2, delimiter=",", decimal=".", thousands=None)
    assert (offset is not None) is plain


@pytest.mark.parametrize("n", [1, 2, 3, 4, 11, 2749, 2750])
def test_sample_step_median_equals_numpy_median(n):
    from actuator_design.work.rigs.bench import _median

    rng = np.random.default_rng(n)
    for scale in (1e-3, 1.0, 1e4):
        steps = scale * (1 + 1e-7 * rng.standard_normal(n))
        steps[rng.integers(0, n, size=max(1, n // 10))] = scale * 2          # dropped samples
        for values in (steps, np.round(steps, 6)):
            assert _median(values) == float(np.median(values))
