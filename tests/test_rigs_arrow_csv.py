"""The pyarrow fast path for plain CSV tables (rigs/arrow_csv.py) against the generic pandas reader.

Every table is read twice, once as usual and once with the fast path switched off, with tiny blocks so
that tables span many blocks and a block that is not plain hands over mid-file: rows, values, chunk
boundaries, times from the row index and error messages must be identical.
"""

from __future__ import annotations

import threading

import numpy as np
import pandas as pd
import pytest

from actuator_design.errors import ActuatorDesignError
from actuator_design.work.rigs import arrow_csv, iter_bench_arrays, iter_bench_chunks
from actuator_design.work.rigs.source import prefetch

HEADER = "length [mm],force [N],note"


def _rows(n: int, *, newline: str = "\n") -> list[str]:
    return [f"{100 + 0.5 * i:.3f},{20 + 0.25 * i:.4f},ok" for i in range(n)]


def _table(rows, newline="\n", header=HEADER, trailing=True) -> str:
    return newline.join([header, *rows]) + (newline if trailing else "")


def _with(rows, i, text):
    rows = list(rows)
    rows[i] = text
    return rows


CASES = {
    "plain": _table(_rows(40)),
    "crlf": _table(_rows(40), newline="\r\n"),
    "no-final-newline": _table(_rows(40), trailing=False),
    "comments-and-units-row": "# rig: bench 3\n# operator: x\nlength,force,note\n(mm),(N),\n"
                              + "\n".join(_rows(30)) + "\n",
    "bom": "\ufeff" + _table(_rows(25)),
    "blank-line-late": _table(_with(_rows(40), 31, "")),
    "quoted-cells": _table([f'"{100 + i}",{20 + i},"a,b"' for i in range(30)]),
    "quoted-newline-late": _table(_rows(30) + ['130,50,"two\nlines"'] + _rows(5)),
    "text-in-number-late": _table(_with(_rows(40), 33, "133,12.5 N,ok")),
    "nan-late": _table(_with(_rows(40), 35, "135,NaN,ok")),
    "inf-late": _table(_with(_rows(40), 29, "inf,3,ok")),
    "empty-cell-late": _table(_with(_rows(40), 30, "130,,ok")),
    "extra-cell-late": _table(_with(_rows(40), 36, "136,1,ok,surplus")),
    "truncated-last-line": _table(_rows(40))[:-6],
    "semicolon-decimal-comma": "length [mm];force [N]\n" + "\n".join(f"{100 + i},5;{20 + i},25" for i in range(30)),
    "tab": _table([r.replace(",", "\t") for r in _rows(30)], header=HEADER.replace(",", "\t")),
}


def _read(path, chunksize, fast: bool, monkeypatch):
    """(list of (index, values) per chunk, None) or (None, one-line error)."""
    with monkeypatch.context() as patch:
        patch.setattr(arrow_csv, "BLOCK_BYTES", 97)
        if not fast:
            patch.setattr(arrow_csv, "data_offset", lambda *args, **kwargs: None)
        chunks = []
        try:
            for frame in iter_bench_chunks(path, chunksize=chunksize, profile={"sample_rate_hz": 10.0}):
                chunks.append((list(frame.index), {c: frame[c].to_numpy() for c in frame.columns}))
        except ActuatorDesignError as exc:
            return None, exc.one_line()
    return chunks, None


@pytest.mark.parametrize("chunksize", [7, 1000])
@pytest.mark.parametrize("name", sorted(CASES))
def test_fast_path_gives_what_the_generic_reader_gives(tmp_path, monkeypatch, name, chunksize):
    path = tmp_path / f"{name}.csv"
    path.write_bytes(CASES[name].encode("utf-8"))
    fast, fast_error = _read(path, chunksize, True, monkeypatch)
    slow, slow_error = _read(path, chunksize, False, monkeypatch)
    assert fast_error == slow_error
    if slow is None:
        return
    assert [index for index, _ in fast] == [index for index, _ in slow]
    for (_, a), (_, b) in zip(fast, slow):
        assert a.keys() == b.keys()
        for column in a:
            np.testing.assert_allclose(a[column], b[column], rtol=1e-15, atol=0)


def test_plain_table_is_read_by_the_fast_path(tmp_path, monkeypatch):
    """The plain table never reaches pandas' reader (the generic path would fail here)."""
    path = tmp_path / "plain.csv"
    path.write_text(CASES["plain"], encoding="utf-8")
    monkeypatch.setattr(arrow_csv, "BLOCK_BYTES", 97)
    monkeypatch.setattr(pd, "read_csv", lambda *args, **kwargs: pytest.fail("pandas reader used"))
    frames = list(iter_bench_chunks(path, chunksize=16))
    assert [len(f) for f in frames] == [16, 16, 8]
    np.testing.assert_allclose(pd.concat(frames)["length"], (100 + 0.5 * np.arange(40)) / 1e3, rtol=1e-15)


def test_data_offset_refuses_layouts_it_does_not_handle():
    head = b"a [mm],b [N]\n1,2\n"
    assert arrow_csv.data_offset(head, 2, delimiter=",", decimal=".", thousands=None) == len(b"a [mm],b [N]\n")
    assert arrow_csv.data_offset(head, 2, delimiter=";", decimal=",", thousands=None) is None
    assert arrow_csv.data_offset(head, 2, delimiter=",", decimal=".", thousands=",") is None
    assert arrow_csv.data_offset(b"a,b\r1,2\r", 2, delimiter=",", decimal=".", thousands=None) is None


def test_arrays_stream_matches_dataframe_stream(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(CASES["crlf"], encoding="utf-8")
    frames = list(iter_bench_chunks(path, chunksize=9))
    arrays = list(iter_bench_arrays(path, chunksize=9))
    assert [len(a) for a in arrays] == [len(f) for f in frames]
    for frame, chunk in zip(frames, arrays):
        assert chunk.columns == list(frame.columns)
        for column in chunk.columns:
            np.testing.assert_array_equal(chunk[column], frame[column].to_numpy())
    assert arrays[0].attrs == {"actuator_design": {"activation_unit": None}}


def test_prefetch_keeps_order_and_reraises():
    def items():
        yield from range(5)
        raise ValueError("broken at 5")

    seen = []
    with pytest.raises(ValueError, match="broken at 5"):
        for item in prefetch(items(), depth=2):
            seen.append(item)
    assert seen == [0, 1, 2, 3, 4]


def test_prefetch_stops_its_thread_when_closed_early():
    produced = []

    def items():
        for k in range(10_000):
            produced.append(k)
            yield k

    stream = prefetch(items())
    assert next(stream) == 0
    stream.close()
    assert not any(t.name == "actuator-design-prefetch" for t in threading.enumerate())
    assert len(produced) < 10
