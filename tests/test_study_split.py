"""A large recording split into row ranges of whole trials, extracted range by range and reduced: the record,
the study table and the pooled fits are the whole-file ones bit for bit, in process and on Dask; a range
task reads only its rows; bad files fail with the whole file's one-line error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import actuator_design as ad
from actuator_design.domain.study_entry import StudyEntry
from actuator_design.work.extract.trials import find_trials
from actuator_design.work.options import ExtractOptions, PipelineOptions
from actuator_design.work.rigs import read_bench
from actuator_design.work.study import split
from actuator_design.work.study.records import extract_entry
from study_fixtures import LENGTHS, LO_M, LOADS, isometric_trial, release_trial, write_recording

OPTIONS = PipelineOptions()
#: Rows of a parquet row group in the fixtures (a trial is 550 rows: a range spans one to a few groups).
ROW_GROUP = 400
FITTED = ["k1", "k2", "k3", "lo [m]", "f0 [N]", "a_rel", "b_rel", "v0 [m/s]", "rms [N]", "r2", "n"]


def _parquet_copy(csv: Path) -> Path:
    """The CSV recording as a rig's parquet export: the same columns and units, small row groups."""
    path = csv.with_suffix(".parquet")
    pd.read_csv(csv).to_parquet(path, index=False, row_group_size=ROW_GROUP)
    return path


def _recordings(root: Path, seed: int, actuator: str, pressure: float) -> dict:
    """An isometric series (15 holds) and quick releases (10 loads) of ``actuator``, CSV and parquet."""
    rng = np.random.default_rng(seed)
    root.mkdir(parents=True, exist_ok=True)
    iso = write_recording(root / f"{actuator}_iso.csv", [isometric_trial(rng, actuator, pressure, l)
                                                          for l in LENGTHS * 3])
    rel = write_recording(root / f"{actuator}_rel.csv", [release_trial(rng, actuator, pressure, f)
                                                          for f in LOADS * 2])
    return {"iso.csv": iso, "rel.csv": rel, "iso.parquet": _parquet_copy(iso), "rel.parquet": _parquet_copy(rel)}


def _jittered(csv: Path, rng) -> Path:
    """The recording with the time stamps of a jittery acquisition clock (up to 3 us off the 1 ms grid):
    no rate is declared, so extraction takes one over the median step of the whole time column."""
    frame = pd.read_csv(csv)
    frame["time [s]"] += rng.uniform(-3e-6, 3e-6, len(frame))
    path = csv.with_name(csv.stem + "_jitter.csv")
    frame.to_csv(path, index=False)
    return path


def _variants(csv: Path, rng) -> dict:
    """The isometric recording with an analog stim line (a 4.9 V level with 10 mV noise), and as a rig
    that logs only while it stimulates, numbering its trials (ids from 120 up, past one byte)."""
    frame = pd.read_csv(csv)
    analog = frame.assign(stim=frame["stim"] * 4.9 + rng.normal(0, 0.01, len(frame)))
    counted = frame.assign(trial=120 + np.arange(len(frame)) // 550)[frame["stim"] > 0].drop(columns="stim")
    out = {"analog.csv": csv.with_name("analog.csv"), "trials.csv": csv.with_name("trials.csv")}
    analog.to_csv(out["analog.csv"], index=False)
    counted.to_csv(out["trials.csv"], index=False)
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    found = _recordings(tmp_path_factory.mktemp("split"), 7, "pam-a", 600)
    rng = np.random.default_rng(8)
    return dict(found, **{"jitter.csv": _jittered(found["rel.csv"], rng)}, **_variants(found["iso.csv"], rng))


def _entry(path) -> StudyEntry:
    return StudyEntry(file=str(path), actuator="pam-a", condition="600 kPa", trial=Path(path).name)


def _same(a: dict, b: dict) -> None:
    """Records equal field for field (floats exactly), but for the seconds the stages took."""
    assert {k: v for k, v in a.items() if k != "seconds"} == {k: v for k, v in b.items() if k != "seconds"}


@pytest.mark.parametrize("name", ["iso.csv", "rel.csv", "iso.parquet", "rel.parquet", "jitter.csv", "analog.csv",
                                  "trials.csv"])
@pytest.mark.parametrize("split_rows", [1, 1200, 2000])
def test_the_split_record_is_the_whole_file_record(files, name, split_rows):
    entry = _entry(files[name])
    whole = extract_entry(entry, OPTIONS)
    plan = split.plan_file(entry, OPTIONS, split_rows)
    assert whole["status"] == "ok" and len(whole["points"]) >= 10
    assert plan.error is None and plan.exact and len(plan.ranges) >= 3
    if split_rows == 1:                                   # ranges of one trial each
        assert len(plan.ranges) == len(plan.trials)
    assert [t for r in plan.ranges for t in r.trials] == list(plan.trials)
    assert all(a.stop == b.first for a, b in zip(plan.ranges, plan.ranges[1:]))
    _same(split.split_entry(entry, OPTIONS, split_rows), whole)


@pytest.mark.parametrize("name", ["rel.parquet", "jitter.csv", "analog.csv", "trials.csv"])
def test_the_plan_finds_the_whole_tables_trials_and_rate(files, name):
    table = read_bench(files[name])
    plan = split.plan_file(_entry(files[name]), OPTIONS, 2000)
    assert plan.trials == tuple(find_trials(table, source=str(files[name])))
    time, declared = table["time"].to_numpy(), table.attrs["actuator_design"]["sample_rate_hz"]
    if name in ("jitter.csv", "trials.csv"):             # no declared rate: the whole file's median step
        assert declared is None and plan.rate_hz == 1.0 / np.median(np.diff(time))
    if name == "jitter.csv":
        assert plan.rate_hz != 1.0 / np.median(np.diff(time[:3000]))      # not a part's
    if declared is not None:
        assert plan.rate_hz == declared == 1000.0
    assert plan.rows == len(table)


def test_detection_columns_are_narrowed_without_loss():
    levels, analog = np.array([0.0, 1.0, 1.0, 0.0]), np.array([0.0, 4.9, 4.91, 0.0])
    assert split.narrowed(levels, split.NARROW["stim"]).dtype == np.int8
    assert split.narrowed(np.array([0.0, 0.5, 5.0]), split.NARROW["stim"]).dtype == np.float32
    assert split.narrowed(analog, split.NARROW["stim"]) is analog
    assert split.narrowed(np.array([1, 300, 70_000]), split.NARROW["trial"]).dtype == np.int32
    assert split.narrowed(np.array([1, 2**40]), split.NARROW["trial"]).dtype == np.int64


@pytest.mark.parametrize("name", ["iso.csv", "iso.parquet"])
def test_a_range_task_holds_only_its_rows(files, name, monkeypatch):
    """Each range's table is exactly its rows of the whole table. Parquet: a task of one range decodes
    only the row groups that hold it; text (streamed, as a file above the whole-read size is): one pass
    over the file, each range complete within a chunk after its last row."""
    from actuator_design.work.rigs import bench

    monkeypatch.setattr(bench, "WHOLE_READ_BYTES", 0)     # stream the text file as a large one is
    monkeypatch.setattr(split, "CHUNK_ROWS", 300)
    entry, table = _entry(files[name]), read_bench(files[name])
    plan = split.plan_file(entry, OPTIONS, 1500)
    assert len(plan.ranges) >= 4
    tables = list(split._range_tables(Path(entry.file), OPTIONS, plan, plan.ranges, [0]))
    assert [r for r, _ in tables] == list(plan.ranges)
    for row_range, rows in tables:
        expected = table.iloc[row_range.first:row_range.stop].reset_index(drop=True)
        pd.testing.assert_frame_equal(rows, expected, check_exact=True)
    if name.endswith(".parquet"):
        for k, row_range in enumerate(plan.ranges):
            (part,) = split.extract_ranges(entry, OPTIONS, plan, k, k + 1)
            assert part.error is None and part.rows_held == row_range.stop - row_range.first
            assert part.rows_decoded <= part.rows_held + 2 * ROW_GROUP < len(table)
        return
    parts = split.extract_ranges(entry, OPTIONS, plan, 0, len(plan.ranges))
    for part, row_range in zip(parts, plan.ranges, strict=True):
        assert part.error is None and part.rows_held == row_range.stop - row_range.first
        assert row_range.stop <= part.rows_decoded < row_range.stop + 300
    assert parts[-1].rows_decoded == len(table)


def test_dask_tasks_are_single_ranges_of_parquet_and_runs_of_ranges_of_text(files):
    for name, expected in [("iso.parquet", [(k, k + 1) for k in range(5)]), ("iso.csv", [(0, 3), (3, 5)])]:
        plan = split.plan_file(_entry(files[name]), OPTIONS, 1500)
        assert len(plan.ranges) == 5 and plan.tasks(2) == expected


def _bad_files(root: Path) -> dict:
    rng = np.random.default_rng(3)
    root.mkdir(parents=True, exist_ok=True)
    bad = {"no trials": root / "no_trials.csv"}
    bad["no trials"].write_text("time [s],length [mm],force [N]\n0,200,1\n0.001,200,1\n", encoding="utf-8")
    # a release after fifteen holds: classified from its signals it is a ramp that never moves (16th trial)
    bad["trial 16 fails"] = write_recording(root / "mixed.csv", [isometric_trial(rng, "pam-a", 600, l)
                                                                for l in LENGTHS * 3]
                                            + [release_trial(rng, "pam-a", 600, 0.3)])
    text = write_recording(root / "text.csv", [isometric_trial(rng, "pam-a", 600, l) for l in LENGTHS * 2])
    lines = text.read_text(encoding="utf-8").splitlines()
    lines[4000] = lines[4000].rsplit(",", 2)[0] + ",n/a,0"                    # a text cell in force
    bad["text cell"] = root / "text_cell.csv"
    bad["text cell"].write_text("\n".join(lines) + "\n", encoding="utf-8")
    lines = text.read_text(encoding="utf-8").splitlines()
    lines[3001], lines[3002] = lines[3002], lines[3001]                        # time goes back
    bad["time back"] = root / "time_back.csv"
    bad["time back"].write_text("\n".join(lines) + "\n", encoding="utf-8")
    return bad


@pytest.fixture(scope="module")
def bad(tmp_path_factory):
    return _bad_files(tmp_path_factory.mktemp("bad"))


@pytest.mark.parametrize("kind", ["no trials", "text cell", "time back"])
def test_a_bad_file_fails_with_the_whole_files_one_line_error(bad, kind):
    entry = _entry(bad[kind])
    whole = extract_entry(entry, OPTIONS)
    assert split.splits(entry, OPTIONS, 10)
    record = split.split_entry(entry, OPTIONS, 10)
    assert whole["status"] == "failed" and whole["points"] == [] and "\n" not in whole["error"]
    _same(record, whole)


def test_a_trial_without_a_point_is_skipped_in_a_later_range_as_in_the_whole_file(bad):
    """Fifteen holds and a release that never moves (classified a ramp): the 16th trial gives no point;
    the recording keeps the other fifteen and lists it as skipped, split as whole."""
    entry = _entry(bad["trial 16 fails"])
    whole = extract_entry(entry, OPTIONS)
    record = split.split_entry(entry, OPTIONS, 10)
    assert whole["status"] == "ok" and len(whole["points"]) == 15
    assert len(whole["skipped"]) == 1 and whole["skipped"][0].startswith("trial stim 16")
    _same(record, whole)
    strict = extract_entry(entry, PipelineOptions(extract=ExtractOptions(strict=True)))
    assert strict["status"] == "failed" and "trial stim 16" in strict["error"]


def test_two_bad_cells_are_named_as_the_whole_files_chunks_name_them(files, tmp_path, monkeypatch):
    """A bad force cell at line 52 and a bad length at line 202: read in the whole file's chunks the
    length (checked first in a chunk) is named; in 100-row chunks it would be the force."""
    from actuator_design.errors import ValidationError

    lines = files["iso.csv"].read_text(encoding="utf-8").splitlines()
    time_, length, force, stim = lines[51].split(",")
    lines[51] = ",".join([time_, length, "n/a", stim])
    time_, length, force, stim = lines[201].split(",")
    lines[201] = ",".join([time_, "inf", force, stim])
    path = tmp_path / "two_bad.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    monkeypatch.setattr(split, "CHUNK_ROWS", 100)
    entry = _entry(path)
    whole = extract_entry(entry, OPTIONS)
    with pytest.raises(ValidationError) as small:
        split._detection_table(path, OPTIONS, 100)
    assert "length" in whole["error"] and small.value.one_line() != whole["error"]
    _same(split.split_entry(entry, OPTIONS, 10), whole)


def test_a_file_whose_reader_drops_rows_is_extracted_whole(files, tmp_path):
    """A blank row (every cell empty) is dropped by the importer: table rows are no longer file rows."""
    lines = files["iso.csv"].read_text(encoding="utf-8").splitlines()
    lines.insert(2000, ",,,")
    path = tmp_path / "blank.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    entry = _entry(path)
    assert not split.plan_file(entry, OPTIONS, 1000).exact
    _same(split.split_entry(entry, OPTIONS, 1000), extract_entry(entry, OPTIONS))


def test_which_files_split(files):
    rows = len(read_bench(files["iso.parquet"]))                             # 15 trials of 550 rows
    size = files["iso.csv"].stat().st_size
    assert split.splits(_entry(files["iso.parquet"]), OPTIONS, rows - 1)
    assert not split.splits(_entry(files["iso.parquet"]), OPTIONS, rows)      # parquet: rows in the footer
    assert split.splits(_entry(files["iso.csv"]), OPTIONS, size - 1)
    assert not split.splits(_entry(files["iso.csv"]), OPTIONS, size)          # text: bytes bound the rows
    assert not split.splits(_entry(files["iso.csv"]), OPTIONS, 0)
    windowed = PipelineOptions(extract=ExtractOptions(window=("0.2:0.4",)))
    assert not split.splits(_entry(files["iso.csv"]), windowed, 1)            # explicit windows: whole


@pytest.fixture(scope="module")
def manifest(tmp_path_factory, bad):
    """Two actuators' recordings, CSV and parquet, and one bad file: a small study of large files."""
    root = tmp_path_factory.mktemp("study")
    rows = []
    for seed, (actuator, pressure) in enumerate([("pam-a", 600), ("pam-b", 400)]):
        for name, path in _recordings(root / actuator, seed, actuator, pressure).items():
            rows.append(f"{actuator}/{path.name},{actuator},{pressure} kPa,{name}")
    bad_copy = root / "mixed.csv"
    bad_copy.write_bytes(bad["text cell"].read_bytes())
    rows.append("mixed.csv,pam-a,600 kPa,mixed")
    path = root / "manifest.csv"
    path.write_text("file,actuator,condition,trial\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _table(result):
    frame = result.to_frame()
    return frame[[c for c in frame.columns if c not in ("seconds [s]", "cached")]]


def _groups(result):
    frame = result.to_frame()
    return frame[frame.level == "group"].set_index(["actuator", "condition", "part"]).sort_index()[FITTED]


@pytest.fixture(scope="module")
def unsplit(manifest):
    return ad.study(manifest, lo=LO_M, split_rows=0)


def test_a_split_study_is_the_unsplit_study_bit_for_bit(manifest, unsplit, tmp_path):
    """In process, and resumed from the cache its records were written to (the split records are
    the whole files' records, so they are cached and reused as such)."""
    result = ad.study(manifest, lo=LO_M, split_rows=1200, cache=tmp_path)
    assert len(result.groups) == 2 and all(g.fit is not None for g in result.groups)
    assert [r["status"] for r in result.records].count("failed") == 1
    pd.testing.assert_frame_equal(_table(result), _table(unsplit), check_exact=True)
    pd.testing.assert_frame_equal(_groups(result), _groups(unsplit), check_exact=True)
    resumed = ad.study(manifest, lo=LO_M, split_rows=1200, cache=tmp_path)
    assert all(r["cached"] for r in resumed.records)
    pd.testing.assert_frame_equal(_table(resumed), _table(unsplit), check_exact=True)


def test_a_split_study_on_dask_is_the_unsplit_study_bit_for_bit(manifest, unsplit):
    pytest.importorskip("distributed")
    result = ad.study(manifest, lo=LO_M, split_rows=1200, workers=2)
    failed = [r for r in result.records if r["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["entry"]["file"].endswith("mixed.csv")
    pd.testing.assert_frame_equal(_table(result), _table(unsplit), check_exact=True)
    pd.testing.assert_frame_equal(_groups(result), _groups(unsplit), check_exact=True)


@pytest.mark.parametrize("split_rows", [1200, 0])
def test_the_cli_splits_by_split_rows_and_writes_the_unsplit_table(manifest, unsplit, tmp_path, split_rows,
                                                                    monkeypatch):
    from actuator_design.cli.main import main

    calls = []
    original = split.extract_ranges
    monkeypatch.setattr(split, "extract_ranges", lambda *a: calls.append(a[-1]) or original(*a))
    args = ["study", str(manifest), "-o", str(tmp_path), "--lo", str(LO_M * 1e3), "--format", "csv", "-q"]
    assert main(args + ["--split-rows", str(split_rows)]) == 1            # the bad recording failed
    assert sum(stop for stop in calls) > 8 if split_rows else not calls     # ranges of the split files
    written = pd.read_csv(tmp_path / "study.csv").drop(columns=["seconds [s]", "cached"])
    expected = tmp_path / "expected.csv"
    unsplit.to_frame().to_csv(expected, index=False)
    pd.testing.assert_frame_equal(written, pd.read_csv(expected).drop(columns=["seconds [s]", "cached"]),
                                  check_exact=True)


RIG_SAMPLES = Path(__file__).resolve().parents[2] / "shared" / "rig-samples" / "aurora-dmc"


@pytest.mark.parametrize("name", ["twitch.ddf", "workloop.ddf"])
def test_a_real_aurora_recording_split_is_its_whole_record(name):
    """Real DMC files (trials from the protocol array; the work loop's record is a failure): one trial
    each, so one range, read through the DDF reader's own row numbering."""
    path = RIG_SAMPLES / name
    if not path.exists():
        pytest.skip("the shared Aurora DMC samples are not here")
    entry = _entry(path)
    plan = split.plan_file(entry, OPTIONS, 1)
    assert plan.error is None and plan.exact and plan.trials[0].detection == "protocol array"
    _same(split.split_entry(entry, OPTIONS, 1), extract_entry(entry, OPTIONS))
