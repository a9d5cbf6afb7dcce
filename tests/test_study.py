"""Batch studies: a 200-file archive (four actuators, three pressures, isometric series and quick releases,
eight broken recordings) with known truth, in process, on a Dask LocalCluster, interrupted and resumed;
bad manifests refused before any work."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import actuator_design as ad
from actuator_design.cli.main import main
from study_fixtures import ACTUATORS, LO_M, PRESSURES_KPA, flo_n, fl_normalized, write_study

N_BROKEN = 8
#: Tolerances against the truth: eq (1) constants (absolute), a/F0 (absolute), FLo and V0 (relative).
K_ABS, A_REL_ABS, F0_REL, V0_REL = 0.01, 0.005, 0.002, 0.01
FITTED = ["k1", "k2", "k3", "lo [m]", "f0 [N]", "a_rel", "b_rel", "v0 [m/s]", "rms [N]", "r2", "n"]


@pytest.fixture(scope="module")
def archive(tmp_path_factory):
    """192 good recordings and 8 broken ones (a header and two rows, no trial), 200 in the manifest."""
    root = tmp_path_factory.mktemp("archive")
    manifest, rows = write_study(root, repeats=8)
    names = list(ACTUATORS)
    lines = manifest.read_text(encoding="utf-8")
    for i in range(N_BROKEN):
        name = f"broken_{i}.csv"
        (root / name).write_text(f"time [s],length [mm],force [N]\n0,200,{i}\n0.001,200,{i}\n", encoding="utf-8")
        lines += f"{name},{names[i % 4]},{PRESSURES_KPA[i % 3]} kPa,broken-{i}\n"
    manifest.write_text(lines, encoding="utf-8")
    return manifest


@pytest.fixture(scope="module")
def in_process(archive, tmp_path_factory):
    return ad.study(archive, lo=LO_M, cache=tmp_path_factory.mktemp("cache"))


def _groups(result):
    frame = result.to_frame()
    return frame[frame.level == "group"].set_index(["actuator", "condition", "part"]).sort_index()


def test_the_in_process_run_recovers_the_truth(in_process):
    groups = _groups(in_process)
    assert len(in_process.records) == 200 and len(in_process.groups) == 12
    for actuator, truth in ACTUATORS.items():
        peak = fl_normalized(actuator, 1.0)                     # FLo is the force at Lo
        for pressure in PRESSURES_KPA:
            fl = groups.loc[(actuator, f"{pressure} kPa", "force_length")]
            fv = groups.loc[(actuator, f"{pressure} kPa", "force_velocity")]
            assert fl["n"] == 8 * 5 and fv["n"] >= 8 * 5
            np.testing.assert_allclose(fl[["k1", "k2", "k3"]].astype(float), np.array(truth["k"]) / peak, atol=K_ABS)
            assert fl["f0 [N]"] == pytest.approx(flo_n(actuator, pressure) * peak, rel=F0_REL)
            assert fv["a_rel"] == pytest.approx(truth["a_rel"], abs=A_REL_ABS)
            assert fv["v0 [m/s]"] == pytest.approx(truth["v0_m_s"], rel=V0_REL)


def test_failed_recordings_are_recorded_and_the_study_goes_on(in_process):
    failed = in_process.failed
    assert len(failed) == N_BROKEN and not in_process.ok
    assert all(Path(r["entry"]["file"]).name.startswith("broken_") for r in failed)
    assert all(r["error"].startswith(r["entry"]["file"]) for r in failed)
    assert all(g.fit is not None and g.files == 16 for g in in_process.groups)
    frame = in_process.to_frame()
    files = frame[frame.level == "file"]
    assert (files.status == "failed").sum() == N_BROKEN and files.error.notna().sum() == N_BROKEN
    assert len(frame[frame.level == "trial"]) == 192 * 5


def test_a_local_cluster_gives_the_same_table(archive, in_process):
    pytest.importorskip("distributed")
    on_dask = ad.study(archive, lo=LO_M, workers=2)
    left, right = _groups(in_process), _groups(on_dask)
    pd.testing.assert_frame_equal(left[FITTED], right[FITTED], check_exact=True)
    same = [c for c in in_process.to_frame().columns if c not in ("seconds [s]", "cached")]
    pd.testing.assert_frame_equal(in_process.to_frame()[same], on_dask.to_frame()[same], check_exact=True)


def test_an_interrupted_study_resumes_without_redoing_finished_files(archive, in_process, tmp_path, monkeypatch):
    from actuator_design.work.study import run

    def interrupt(done, total, failed, cached):
        if done == 100:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ad.study(archive, lo=LO_M, cache=tmp_path, progress=interrupt)
    assert len(list(tmp_path.glob("*.json"))) == 100
    calls = []
    original = run.study_record
    monkeypatch.setattr(run, "study_record", lambda entry, *a: calls.append(entry.file) or original(entry, *a))
    resumed = ad.study(archive, lo=LO_M, cache=tmp_path)
    assert len(calls) == 100
    assert sum(bool(r["cached"]) for r in resumed.records) == 100
    assert not set(calls) & {r["entry"]["file"] for r in resumed.records if r["cached"]}
    pd.testing.assert_frame_equal(_groups(in_process)[FITTED], _groups(resumed)[FITTED], check_exact=True)


def test_a_changed_file_or_changed_options_are_redone(tmp_path):
    root = tmp_path / "rigs"
    manifest, rows = write_study(root, repeats=1, actuators=("pam-a",))
    cache = tmp_path / "cache"
    assert not any(r["cached"] for r in ad.study(manifest, lo=LO_M, cache=cache).records)
    changed = root / rows[0]["file"]
    changed.write_text(changed.read_text(encoding="utf-8").replace("0.00000,", "0.00000,", 1) + "\n",
                       encoding="utf-8")
    again = ad.study(manifest, lo=LO_M, cache=cache)
    assert [r["cached"] for r in again.records] == [False] + [True] * (len(rows) - 1)
    assert not any(r["cached"] for r in ad.study(manifest, lo=LO_M, cache=cache, protocol="isometric").records)


# -- the command -----------------------------------------------------------------------------------------

@pytest.fixture
def small_dir(tmp_path):
    root = tmp_path / "rigs"
    write_study(root, repeats=1, actuators=("pam-a", "pam-b"))
    (root / "manifest.csv").unlink()
    return root


def test_cli_on_a_directory_with_a_pattern_writes_the_table_and_summary(small_dir, tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["study", str(small_dir), "--pattern", "{actuator}_{condition}_{trial}.csv", "--lo", "200",
               "-o", str(out), "--json"])
    captured = capsys.readouterr()
    assert rc == 0 and captured.err == ""                    # no progress bar when not a terminal
    doc = json.loads(captured.out)
    assert doc["recordings"] == 12 and len(doc["groups"]) == 6 and doc["failed"] == []
    assert {g["condition"] for g in doc["groups"]} == {"200kPa", "400kPa", "600kPa"}
    table = pd.read_parquet(out / "study.parquet")
    csv = pd.read_csv(out / "study.csv")
    assert len(table) == len(csv) == 12 + 12 * 5 + 6 * 2
    assert {"length [m]", "force [N]", "velocity [m/s]", "lo [m]", "v0 [m/s]"} <= set(table.columns)
    html = (out / "study.html").read_text(encoding="utf-8")
    assert "<svg" in html and "pam-b" in html and "<script" not in html
    assert len(list((out / ".study-cache").glob("*.json"))) == 12


def test_cli_exit_1_when_a_recording_fails(small_dir, tmp_path, capsys):
    (small_dir / "zz_broken.csv").write_text("time [s],length [mm],force [N]\n0,200,1\n", encoding="utf-8")
    rc = main(["study", str(small_dir / "*.csv"), "--lo", "200", "-o", str(tmp_path / "out"), "--format", "csv"])
    out = capsys.readouterr().out
    assert rc == 1 and "failed:" in out and "zz_broken.csv" in out


@pytest.mark.parametrize("body, where, words", [
    ("file,actuator,condition,trial,colour\n{good},a,1,1,red\n", "line 1", "unknown column 'colour'"),
    ("file,actuator,condition,trial\n{good},a,1,1\nmissing.csv,a,1,2\n", "line 3", "'missing.csv' not found"),
    ("file,actuator,condition,trial\n{good},a,1,1\n{other},a,1,1\n", "line 3", "is listed twice (first at line 2)"),
    ("file,actuator,condition,trial\n{good},a,1,1\n{good},b,1,1\n", "line 3", "is listed twice"),
])
def test_bad_manifests_exit_3_before_any_work_naming_the_line(small_dir, tmp_path, capsys, body, where, words):
    good, other = sorted(small_dir.glob("*.csv"))[:2]
    manifest = tmp_path / "manifest.csv"
    manifest.write_text(body.format(good=good, other=other), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["study", str(manifest), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert f"{manifest}: {where}: " in err and words in err
    assert not out.exists()


def test_toml_manifest_and_its_line_numbers(small_dir, tmp_path, capsys):
    good = sorted(small_dir.glob("*isometric*.csv"))
    manifest = tmp_path / "study.toml"
    text = "".join(f'[[recording]]\nfile = "{p}"\nactuator = "{p.name.split("_")[0]}"\n'
                   f'condition = "{p.name.split("_")[1]}"\ntrial = "iso"\n\n' for p in good)
    manifest.write_text(text, encoding="utf-8")
    result = ad.study(manifest, lo=LO_M)
    assert [r["entry"]["line"] for r in result.records] == [1 + 6 * i for i in range(len(good))]
    assert all(g.fit.force_length is not None and g.fit.force_velocity is None for g in result.groups)
    manifest.write_text(text + '[[recording]]\nfile = "nowhere.csv"\nactuator = "x"\n', encoding="utf-8")
    assert main(["study", str(manifest), "-o", str(tmp_path / "out")]) == 3
    assert f"line {1 + 6 * len(good)}:" in capsys.readouterr().err


def test_workers_without_dask_exit_2_naming_the_extra(small_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["study", str(small_dir), "--workers", "2", "-o", str(tmp_path / "out")]) == 2
    assert "actuator_design[dask]" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_overlapping_sources_are_refused_before_any_work(small_dir, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["study", str(small_dir), str(small_dir / "*.csv"), "-o", str(out)]) == 3
    assert "listed twice (the sources overlap)" in capsys.readouterr().err
    assert not out.exists()


def test_the_scheduler_address_comes_from_the_environment(small_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://127.0.0.1:8786")
    assert main(["study", str(small_dir), "-o", str(tmp_path / "out")]) == 2
    assert "actuator_design[dask]" in capsys.readouterr().err


def test_the_pdf_summary_ranks_the_groups_like_the_html(small_dir, tmp_path, monkeypatch):
    """study.pdf holds the ranking the HTML and JSON give, and is byte-reproducible under SOURCE_DATE_EPOCH."""
    pypdf = pytest.importorskip("pypdf")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    runs = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert main(["study", str(small_dir), "--pattern", "{actuator}_{condition}_{trial}.csv", "--lo", "200",
                     "-o", str(out), "--format", "pdf,html", "--quiet", "--no-resume"]) == 0
        runs.append((out / "study.pdf").read_bytes())
    assert runs[0] == runs[1] and runs[0].startswith(b"%PDF-")
    import io

    text = " ".join(page.extract_text() for page in pypdf.PdfReader(io.BytesIO(runs[0])).pages)
    html = (tmp_path / "a" / "study.html").read_text(encoding="utf-8")
    for actuator in ("pam-a", "pam-b"):
        assert actuator in text and actuator in html
    assert "Klute" in text and "Ranking" in text


@pytest.mark.parametrize("in_manifest", [False, True])
def test_a_fifo_is_refused_as_a_fifo_not_as_missing(tmp_path, capsys, in_manifest):
    import os

    fifo = tmp_path / "rig.csv"
    os.mkfifo(fifo)
    source = fifo
    if in_manifest:
        source = tmp_path / "manifest.csv"
        source.write_text("file,actuator\nrig.csv,pam\n", encoding="utf-8")
    assert main(["study", str(source), "-o", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert "named pipe (FIFO)" in err and "not found" not in err and err.count("\n") == 1
    assert ("line 2" in err) == in_manifest


@pytest.mark.parametrize("as_glob", [False, True])
def test_a_scanned_pipe_or_dangling_link_fails_as_a_recording_not_left_out(small_dir, tmp_path, as_glob):
    import os

    os.mkfifo(small_dir / "pam-c_200kPa_pipe.csv")
    os.symlink(tmp_path / "gone.csv", small_dir / "pam-c_200kPa_link.csv")
    source = f"{small_dir}/*.csv" if as_glob else small_dir
    result = ad.study(source, pattern="{actuator}_{condition}_{trial}.csv", lo=0.2)
    errors = {Path(r["entry"]["file"]).name: r["error"] for r in result.records if r["status"] != "ok"}
    assert set(errors) == {"pam-c_200kPa_pipe.csv", "pam-c_200kPa_link.csv"}
    assert "named pipe (FIFO), not a regular file; give an input file" in errors["pam-c_200kPa_pipe.csv"]
    assert f"symbolic link to a missing file ({tmp_path / 'gone.csv'})" in errors["pam-c_200kPa_link.csv"]
    assert sum(r["status"] == "ok" for r in result.records) == len(result.records) - 2
    unscored = [g for g in result.groups if g.score is None]
    assert {g.actuator for g in unscored} == {"pam-c"} and result.groups[-1].score is None  # ranked last


def test_an_unscored_group_has_no_rank_and_no_verdict_in_every_face(small_dir, tmp_path):
    (small_dir / "pam-z_200kPa_broken.csv").write_text("time [s],length [mm],force [N]\n0,200,1\n0.001,200,1\n",
                                                      encoding="utf-8")
    result = ad.study(small_dir, pattern="{actuator}_{condition}_{trial}.csv", lo=0.2)
    data = next(g for g in result.to_dict()["groups"] if g["actuator"] == "pam-z")
    ranking = result.ranking().set_index("actuator").loc["pam-z"]
    rows = result.to_frame().query("level == 'group' and actuator == 'pam-z'")
    text = next(row for row in result.presentation()[0].rows if row[1] == "pam-z")
    assert data["rank"] is None and data["verdict"] is None and data["score"] is None and data["error"]
    assert pd.isna(ranking["rank"]) and pd.isna(ranking["verdict"]) and ranking["error"] == data["error"]
    assert rows["rank"].isna().all() and (rows["error"] == data["error"]).all()
    assert text[0] == "—" and text[4] == "not assessed" and text[-1] == data["error"]
    scored = [g["rank"] for g in result.to_dict()["groups"] if g["score"] is not None]
    assert scored == list(range(1, len(scored) + 1))


def test_a_failed_group_names_its_failed_criteria(tmp_path, monkeypatch):
    """An actuator with a flat force-length and force-velocity curve (outside Klute's bands) beside one
    inside them; the study fixture's own actuators fail nothing once their releases are read as
    releases (they failed only while some were taken for ramps)."""
    monkeypatch.setitem(ACTUATORS, "pam-flat", {"k": (-1.0, 2.0, 0.0), "a_rel": 1.0, "f0_n": 300.0, "v0_m_s": 0.5})
    root = tmp_path / "rigs"
    write_study(root, repeats=1, actuators=("pam-a", "pam-flat"))
    (root / "manifest.csv").unlink()
    result = ad.study(root, pattern="{actuator}_{condition}_{trial}.csv", lo=0.2)
    table = result.presentation()[0]
    assert any(g.score is not None and g.score.failures for g in result.groups)
    for group, row in zip(result.groups, table.rows):
        if group.score is not None and group.score.failures:
            assert row[-1] == ", ".join(c.name for c in group.score.failures)


def _with_lo(manifest, lo_mm) -> None:
    """Add a ``lo_mm`` column to ``manifest``: ``lo_mm(actuator, line)`` gives each cell."""
    lines = manifest.read_text(encoding="utf-8").splitlines()
    rows = [f"{lines[0]},lo_mm"] + [f"{row},{lo_mm(row.split(',')[1], n)}" for n, row in enumerate(lines[1:], start=2)]
    manifest.write_text("\n".join(rows) + "\n", encoding="utf-8")


def test_a_manifest_gives_each_group_its_own_lo(tmp_path):
    manifest, rows = write_study(tmp_path / "rigs", repeats=1, actuators=("pam-a", "pam-b"))
    study_wide = ad.study(manifest, lo=LO_M)
    _with_lo(manifest, lambda actuator, n: "250" if actuator == "pam-a" else "")
    mixed = _groups(ad.study(manifest, lo=LO_M))
    only_a = tmp_path / "rigs" / "only_a.csv"
    only_a.write_text("file,actuator,condition,trial\n" + "".join(
        f"{r['file']},{r['actuator']},{r['condition']},{r['trial']}\n" for r in rows if r["actuator"] == "pam-a"),
        encoding="utf-8")
    at_250 = _groups(ad.study(only_a, lo=0.25))
    pam_a = mixed.loc[["pam-a"]]
    assert (pam_a["lo [m]"].dropna() == 0.25).all()
    pd.testing.assert_frame_equal(pam_a[FITTED], at_250[FITTED], check_exact=True)
    pd.testing.assert_frame_equal(mixed.loc[["pam-b"]][FITTED], _groups(study_wide).loc[["pam-b"]][FITTED],
                                  check_exact=True)


@pytest.mark.parametrize("cell, text", [
    (lambda a, n: "abc", "lo_mm 'abc' is not a positive length"),
    (lambda a, n: "-5", "lo_mm '-5' is not a positive length"),
    (lambda a, n: "nan", "lo_mm 'nan' is not a positive length"),
    (lambda a, n: "210" if n == 5 else "200", "lo_mm 210 differs from the 200 given for the group"),
])
def test_a_bad_or_conflicting_lo_is_refused_naming_the_line(tmp_path, capsys, cell, text):
    manifest, _ = write_study(tmp_path / "rigs", repeats=1, actuators=("pam-a",))
    _with_lo(manifest, cell)
    assert main(["study", str(manifest), "-o", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1 and ("line 5" in err and "at line 4" in err if "differs" in text else "line 2" in err)
    assert not (tmp_path / "out").exists()


def test_a_relabelled_or_moved_recording_reuses_its_cached_extraction_under_its_new_labels(tmp_path):
    root = tmp_path / "rigs"
    manifest, rows = write_study(root, repeats=1, actuators=("pam-a",))
    cache = tmp_path / "cache"
    ad.study(manifest, lo=LO_M, cache=cache)
    moved = root / "moved" / rows[0]["file"]
    moved.parent.mkdir()
    (root / rows[0]["file"]).rename(moved)
    text = manifest.read_text(encoding="utf-8").replace(rows[0]["file"], f"moved/{rows[0]['file']}", 1)
    manifest.write_text(text.replace("pam-a,", "unit-7,"), encoding="utf-8")
    resumed = ad.study(manifest, lo=LO_M, cache=cache)
    fresh = ad.study(manifest, lo=LO_M)
    assert all(r["cached"] for r in resumed.records)
    assert [r["entry"] for r in resumed.records] == [r["entry"] for r in fresh.records]
    assert {r["entry"]["actuator"] for r in resumed.records} == {"unit-7"}
    assert [p["source"] for r in resumed.records for p in r["points"]] == \
        [p["source"] for r in fresh.records for p in r["points"]]
    assert str(moved) in {p["source"] for p in resumed.records[0]["points"]}
    pd.testing.assert_frame_equal(_groups(resumed)[FITTED], _groups(fresh)[FITTED], check_exact=True)


@pytest.mark.parametrize("in_manifest", [True, False])
def test_a_copy_of_a_recording_under_another_name_is_refused_before_any_extraction(tmp_path, capsys, monkeypatch,
                                                                                    in_manifest):
    from actuator_design.work.study import run

    root = tmp_path / "rigs"
    manifest, rows = write_study(root, repeats=1, actuators=("pam-a",))
    copy = root / "pam-a_200kPa_isometric_copy.csv"
    copy.write_bytes((root / rows[0]["file"]).read_bytes())
    if in_manifest:
        manifest.write_text(manifest.read_text(encoding="utf-8") + f"{copy.name},pam-a,200 kPa,isometric-copy\n",
                            encoding="utf-8")
    else:
        manifest.unlink()
    calls = []
    monkeypatch.setattr(run, "study_record", lambda *a: calls.append(a))
    assert main(["study", str(manifest if in_manifest else root), "-o", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert "same content (SHA-256)" in err and err.count("\n") == 1 and not calls
    assert str(root / rows[0]["file"]) in err and copy.name in err
    assert (f"line {len(rows) + 2}" in err and "(line 2)" in err) if in_manifest else "line" not in err


def test_several_mapping_items_may_follow_one_map_as_in_fit(small_dir, tmp_path, capsys):
    """``--map a=b c=d``: the second item lands among the sources and joins the mapping."""
    pattern = ["--pattern", "{actuator}_{condition}_{trial}.csv", "--lo", "200", "--json", "--no-resume"]
    one = ["study", str(small_dir), "--map", "length=length [mm]", "force=force [N]", *pattern]
    two = ["study", str(small_dir), "--map", "length=length [mm]", "--map", "force=force [N]", *pattern]
    assert main(one + ["-o", str(tmp_path / "a")]) == 0
    first = json.loads(capsys.readouterr().out)
    assert main(two + ["-o", str(tmp_path / "b")]) == 0
    second = json.loads(capsys.readouterr().out)
    assert [g["fit"] for g in first["groups"]] == [g["fit"] for g in second["groups"]] and first["recordings"] == 12


def test_the_summary_tables_give_every_groups_fitted_constants(small_dir):
    from actuator_design.domain.study import CONSTANT_COLUMNS

    result = ad.study(small_dir, pattern="{actuator}_{condition}_{trial}.csv", lo=0.2)
    constants = result.presentation()[1]
    assert constants.columns == CONSTANT_COLUMNS and len(constants.rows) == len(result.groups)
    for group, row in zip(result.groups, constants.rows):
        fl, hill = group.fit.force_length, group.fit.force_velocity.refined
        assert row[1:3] == (group.actuator, group.condition)
        assert row[3:8] == (f"{fl.lo_m * 1e3:.4g}", f"{fl.f0_n:.4g}", f"{fl.k1:.3f}", f"{fl.k2:.3f}", f"{fl.k3:.3f}")
        assert row[8:11] == (f"{hill.a_rel:.3f}", f"{hill.b_rel:.3f}", f"{hill.v0_m_s * 1e3:.4g}")
    html = ad.study(small_dir, pattern="{actuator}_{condition}_{trial}.csv", lo=0.2)._repr_html_()
    assert "Fitted constants" in html and constants.rows[0][5] in html
