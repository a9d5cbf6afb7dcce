"""Hostile input, side-input overwrites, terminal escapes, CSV injection, hangs, exit codes, exclusive
creation, permissions and signals: every example of the red-team pass (issue 17) as a real process.

Each run checks what a user sees: the exit code, exactly one ``error:`` line on stderr (or none),
no control character from the input on the terminal, the inputs byte-identical afterwards, and no
hang: every run has a subprocess timeout of 10 s past its start-up (a hang fails the test with
``TimeoutExpired``; reports, which render for several seconds, get 60 s).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "corpus"))
import make_corpus as C  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DESIGNS = REPO / "data" / "designs"
SHARED = Path(__file__).resolve().parents[2] / "shared" / "rig-samples" / "aurora-dmc"
HANG = 10.0      # seconds: no command may take longer on a hostile input
REPORT = 60.0    # seconds: a report that renders completely
ESC = "\x1b"
PAYLOADS = {"title": ESC + "]0;PWNED" + "\x07", "clear": ESC + "[2J", "clipboard": ESC + "]52;c;cHduZWQ=" + "\x07"}
_RAW_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069]")
PROFILE = '[columns.force]\nchannel = "force"\n'
LITERATURE = "id,label,k1,k2,k3,citation_key,l_min,l_max\nu-1,{label},-6.0,12.0,-5.0,mine2024,0.7,1.2\n"


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("ACTUATOR_DESIGN_DEBUG", "SOURCE_DATE_EPOCH")}
    return env | extra


def run(*argv, cwd: Path, timeout: float = HANG, env: dict | None = None, **kwargs):
    """Run the CLI as a user would; bytes in and out (file names need not be UTF-8)."""
    args = [sys.executable, "-m", "actuator_design", *[os.fsencode(a) if isinstance(a, Path) else a
                                                        for a in argv]]
    return subprocess.run(args, cwd=cwd, capture_output=True, timeout=timeout, env=env or _env(), **kwargs)


def digests(*paths: Path) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def assert_clean_terminal(proc) -> None:
    """No control character (other than line feeds and tabs) from input reaches the terminal."""
    for stream in (proc.stdout, proc.stderr):
        text = stream.decode("utf-8", errors="strict")
        assert not _RAW_CONTROL.search(text), text[:500]


def assert_error(proc, code: int, *words: str) -> str:
    """The exit code, one ``error:`` line on stderr holding ``words``, and a clean terminal."""
    assert_clean_terminal(proc)
    err = proc.stderr.decode("utf-8")
    assert proc.returncode == code, f"exit {proc.returncode}, expected {code}: {err}"
    lines = err.strip("\n").split("\n")
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and "internal error" not in err, err
    for word in words:
        assert word.lower() in lines[0].lower(), f"{word!r} not in {lines[0]}"
    return lines[0]


@pytest.fixture()
def work(tmp_path):
    """A rig table, a candidate and a profile in a fresh folder."""
    (tmp_path / "rig.csv").write_text(C.rig_table(), encoding="utf-8")
    (tmp_path / "cand.toml").write_text(C.candidate_toml(), encoding="utf-8")
    (tmp_path / "p.toml").write_text(PROFILE, encoding="utf-8")
    return tmp_path


# -- 1. side inputs are never overwritten -----------------------------------------------------------

SIDE_INPUTS = {
    "fit-profile": (["fit", "rig.csv", "--law", "force-length", "--profile", "side.toml", "-o", "side.toml"],
                    "side.toml", PROFILE),
    "import-profile": (["import", "rig.csv", "--profile", "side.csv", "-o", "side.csv"], "side.csv", PROFILE),
    "extract-profile": (["extract", "rig.csv", "--profile", "side.csv", "-o", "side.csv"], "side.csv", PROFILE),
    "report-literature": (["report", "cand.toml", "--literature", "side.html", "-o", "side", "--format", "html"],
                          "side.html", LITERATURE.format(label="Mine")),
    "design-search-literature": (["design", "search", str(DESIGNS / "search_space.toml"), "--budget", "16",
                                  "--literature", "side.csv", "-o", "side.csv"], "side.csv",
                                 LITERATURE.format(label="Mine")),
}


@pytest.mark.parametrize("case", SIDE_INPUTS)
def test_no_output_replaces_a_side_input_even_with_force(work, case):
    argv, name, content = SIDE_INPUTS[case]
    side = work / name
    side.write_text(content, encoding="utf-8")
    before = digests(side, work / "rig.csv", work / "cand.toml")
    proc = run(*argv, "--force", cwd=work, timeout=REPORT)
    assert_error(proc, 5, name, "over an input")
    assert digests(side, work / "rig.csv", work / "cand.toml") == before


# -- 2. terminal escape sequences are shown escaped ---------------------------------------------------

@pytest.mark.parametrize("payload", PAYLOADS)
def test_escape_sequences_from_input_never_reach_the_terminal(work, payload):
    seq = PAYLOADS[payload]
    rig = work / "esc-rig.csv"
    rig.write_text(C.rig_table(header=C.HEADER + f",temp{seq} [K]", rows=[r + (300.0,) for r in C.recording_rows()]),
                   encoding="utf-8")
    cand = work / "esc-cand.toml"
    in_toml = "".join(f"\\u{ord(ch):04x}" if ord(ch) < 32 else ch for ch in seq)  # TOML escapes
    cand.write_text(C.candidate_toml().replace('name = "corpus"', f'name = "m{in_toml}"'), encoding="utf-8")
    lit = work / "esc-lit.csv"
    lit.write_text(LITERATURE.format(label=f"L{seq}"), encoding="utf-8")
    design = work / "esc-design.toml"
    design.write_text(C.DESIGN.format(rest_length_mm=300.0).replace('"corpus-design"', f'"d{in_toml}"'), encoding="utf-8")
    named = work / f"f{seq}.csv"          # a file name with the sequence, in an error message
    before = digests(rig, cand, lit, design)
    runs = [run("inspect", rig, cwd=work), run("extract", rig, cwd=work),
            run("check", cand, "--literature", lit, cwd=work), run("literature", "list", "--literature", lit, cwd=work),
            run("design", "predict", design, cwd=work), run("check", cand, "--json", cwd=work)]
    for proc in runs:
        assert proc.returncode in (0, 1), proc.stderr
        assert_clean_terminal(proc)
    assert "\\x1b" in runs[0].stdout.decode() and "\\x1b" in runs[3].stdout.decode()
    assert json.loads(runs[5].stdout)["schema_version"] == 1
    assert_error(run("inspect", named, cwd=work), 3, "not found", "\\x1b")
    assert digests(rig, cand, lit, design) == before


# -- 3. formula cells in CSV outputs ----------------------------------------------------------------

def test_strings_that_would_run_as_formulas_are_neutralized_in_csv_outputs(work):
    formula = "=HYPERLINK(\"http://x\",\"y\")"
    rig = work / "=1+1.csv"
    rig.write_text(C.rig_table(), encoding="utf-8")
    proc = run("extract", rig.name, "-o", "pts.csv", cwd=work)
    assert proc.returncode == 0, proc.stderr
    cells = [line.split(",")[0] for line in (work / "pts.csv").read_text().splitlines()[1:]]
    header = (work / "pts.csv").read_text().splitlines()[0].split(",")
    column = header.index("source") if "source" in header else None
    assert column is not None, header
    values = [line.split(",")[column] for line in (work / "pts.csv").read_text().splitlines()[1:]]
    assert values and all(v.strip('"').startswith("'=") for v in values), values
    assert cells
    if not SHARED.is_dir():
        pytest.skip("the DMC sample recordings are not beside the checkout")
    ddf = work / "commented.ddf"
    ddf.write_text((SHARED / "twitch.ddf").read_text().replace("Test Comments:\n", f"Test Comments:\n{formula}\n", 1))
    for out in ("t.csv", "t.parquet"):
        assert run("import", ddf, "-o", out, cwd=work).returncode == 0
    first = (work / "t.csv").read_text().splitlines()[0]
    assert not re.search(r'"[^"]*[=+@][^"]*"', first.split(":", 1)[1]), first
    stored = json.loads(first.split(":", 1)[1])
    assert stored["header"]["Test Comments"] == formula
    import pyarrow.parquet as pq

    meta = json.loads(pq.read_schema(work / "t.parquet").metadata[b"actuator_design"])
    assert meta["header"]["Test Comments"] == formula


# -- 4. internal errors where the input is at fault ---------------------------------------------------

def _deep_toml(depth: int) -> str:
    return "x = " + "[" * depth + "]" * depth + "\n"


def _deep_json(depth: int) -> str:
    return '{"k1": ' + "[" * depth + "]" * depth + "}"


DEEP = {
    "profile": (["inspect", "rig.csv", "--profile", "deep.toml"], "deep.toml", _deep_toml(5000)),
    "design": (["design", "predict", "deep.toml"], "deep.toml", "[muscle]\n" + _deep_toml(5000)),
    "candidate-toml": (["check", "deep.toml"], "deep.toml", _deep_toml(5000)),
    "candidate-json": (["check", "deep.json"], "deep.json", _deep_json(100000)),
    "fit-json": (["report", "deep.json", "-o", "r"], "deep.json", '{"kind": "fit", "x": ' + "[" * 100000 + "]" * 100000 + "}"),
}


@pytest.mark.parametrize("case", DEEP)
def test_deeply_nested_documents_are_bad_input(work, case):
    argv, name, content = DEEP[case]
    (work / name).write_text(content, encoding="utf-8")
    before = digests(work / name)
    assert_error(run(*argv, cwd=work), 3, name)
    assert digests(work / name) == before


SPECIAL_FILES = {
    "candidate": ["check", "{path}"],
    "literature": ["envelope", "derive", "--literature", "{path}"],
    "profile": ["inspect", "rig.csv", "--profile", "{path}"],
    "design": ["design", "predict", "{path}"],
    "rig": ["import", "{path}", "-o", "out.csv"],
}


# Rig files stream and have no size limit, so the 5 GB sparse file is a case for the small inputs only.
SPECIAL_CASES = [(family, kind) for kind in ("fifo", "dev-zero", "sparse-5gb", "symlink-loop")
                 for family in SPECIAL_FILES if not (family == "rig" and kind == "sparse-5gb")]


@pytest.mark.parametrize(("family", "kind"), SPECIAL_CASES, ids=[f"{k}-{f}" for f, k in SPECIAL_CASES])
def test_special_and_huge_files_are_refused_before_reading(work, family, kind):
    suffix = {"candidate": ".toml", "literature": ".csv", "profile": ".toml", "design": ".toml", "rig": ".csv"}[family]
    path = work / f"special{suffix}"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dev-zero":
        path = Path("/dev/zero")
    elif kind == "sparse-5gb":
        with open(path, "wb") as handle:
            handle.truncate(5 * 2 ** 30)
    else:
        os.symlink(work / "loop-b", work / "loop-a")
        os.symlink(work / "loop-a", work / "loop-b")
        path = work / "loop-a"
    argv = [a.format(path=path) for a in SPECIAL_FILES[family]]
    words = {"fifo": ("FIFO",), "dev-zero": ("character device",), "sparse-5gb": ("MiB", "at most"),
             "symlink-loop": ("link loop",)}[kind]
    assert_error(run(*argv, cwd=work), 3, str(path), *words)
    assert sorted(p.name for p in work.iterdir() if p.name.startswith("out")) == []


def test_overlong_header_fields_and_headers_are_bad_input_or_read(work):
    wide = work / "wide.csv"
    wide.write_text(",".join(f"c{i} [mm]" for i in range(20000)) + "\n" + ",".join("1" for _ in range(20000)) + "\n")
    assert_error(run("inspect", wide, cwd=work), 3, "20000 cells")
    long_field = work / "long-field.csv"
    long_field.write_text(f'# note: "{"x" * 131_100}"\n' + C.rig_table())
    proc = run("import", long_field, "-o", "t.parquet", cwd=work)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.skipif(not SHARED.is_dir(), reason="the DMC sample recordings are not beside the checkout")
@pytest.mark.parametrize(("old", "new"), [("Offset (volts)\t0.000000", "Offset (volts)\tNaN"),
                                          ("Scale (units/V)\t1.000000", "Scale (units/V)\tinf")])
def test_dmc_calibration_that_is_not_finite_is_bad_input(work, old, new):
    ddf = work / "cal.ddf"
    ddf.write_text((SHARED / "twitch.ddf").read_text().replace(old, new, 1))
    assert_error(run("import", ddf, "-o", "t.csv", cwd=work), 3, "calibration", "not finite")
    assert not (work / "t.csv").exists()


def test_non_utf8_file_names_and_titles_are_shown_escaped(work):
    folder = work / os.fsdecode(b"\xff")
    folder.mkdir()
    cand = folder / os.fsdecode(b"c\xfe.toml")
    cand.write_text(C.candidate_toml())
    proc = run("report", cand, "-o", "r", "--title", os.fsdecode(b"T\xff") + PAYLOADS["title"], cwd=work,
               timeout=REPORT)
    assert proc.returncode == 0, proc.stderr
    assert_clean_terminal(proc)
    html = (work / "r.html").read_text("utf-8")
    assert "\\xff" in html and ESC not in html
    assert_error(run("check", folder / os.fsdecode(b"missing\xfd.toml"), cwd=work), 3, "\\xfd", "not found")


def test_mathtext_like_and_unprintable_labels_render_with_one_note(work):
    for label in ("$x_{1", "Muskel \u7b4b\u8089"):
        (work / "lit.csv").write_text(LITERATURE.format(label=label), encoding="utf-8")
        proc = run("report", "cand.toml", "--rows", "t1-rat1,u-1", "--literature", "lit.csv", "-o", "r", "--force",
                   cwd=work, timeout=REPORT)
        assert proc.returncode == 0, proc.stderr
        err = proc.stderr.decode().strip().splitlines()
        assert all(line.startswith("note: ") for line in err), err
    assert len(err) == 1 and "U+7B4B, U+8089" in err[0] and "\ufffd" in err[0], err


def test_source_date_epoch_beyond_year_9999_is_a_usage_error(work):
    proc = run("report", "cand.toml", "-o", "r", cwd=work, env=_env(SOURCE_DATE_EPOCH="99999999999999999"))
    assert_error(proc, 2, "SOURCE_DATE_EPOCH", "9999")


def test_output_directories_that_exist_as_files_are_output_errors(work):
    (work / "reports").write_text("not a directory")
    assert_error(run("report", "cand.toml", cwd=work), 5, "reports", "not a directory")
    (work / "demo-out").write_text("not a directory")
    assert_error(run("demo", "-o", "demo-out", cwd=work), 5, "demo-out", "not a directory")
    assert (work / "reports").read_text() == "not a directory"


def _limit_file_size() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_FSIZE, (50_000, 50_000))


def test_a_file_size_limit_is_an_output_error_and_leaves_no_partial_file(work):
    proc = run("report", "cand.toml", "-o", "r", cwd=work, timeout=REPORT, preexec_fn=_limit_file_size)
    assert_error(proc, 5, "r.", "file-size")
    assert sorted(p.name for p in work.iterdir()) == ["cand.toml", "p.toml", "rig.csv"]


# -- 5. hangs: big literature files ---------------------------------------------------------------------

def test_a_literature_file_of_a_million_rows_is_refused_at_once(work):
    lit = work / "big.csv"
    with open(lit, "w") as handle:
        handle.write("id,label,k1,k2,k3,citation_key\n")
        handle.writelines(f"u-{i},Mine,-6.0,12.0,-5.0,mine2024\n" for i in range(1_000_000))
    assert_error(run("envelope", "derive", "--literature", lit, cwd=work), 3, "MiB", "at most 4")


def test_twenty_thousand_literature_rows_with_unique_ids_are_read(work):
    lit = work / "many.csv"
    lit.write_text("id,label,k1,k2,k3,citation_key\n"
                   + "".join(f"u-{i},Mine,-6.0,12.0,-5.0,mine2024\n" for i in range(20_000)))
    proc = run("envelope", "derive", "--literature", lit, "--json", cwd=work)
    assert proc.returncode == 0, proc.stderr


# -- 6. no raw library warnings on stderr -----------------------------------------------------------

def test_truncated_tdms_gives_one_line_and_no_raw_library_warning(work):
    import numpy as np
    from nptdms import ChannelObject, TdmsWriter

    path = work / "cut.tdms"
    with TdmsWriter(path) as writer:
        for k in range(3):
            writer.write_segment([ChannelObject("g", "length", np.linspace(0.1, 0.2, 200), properties={"unit_string": "m"}),
                                  ChannelObject("g", "force", np.linspace(1, 2, 200), properties={"unit_string": "N"})])
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 700])
    proc = run("import", path, "-o", "t.csv", cwd=work)
    err = proc.stderr.decode().strip().splitlines()
    assert_clean_terminal(proc)
    assert all(line.startswith(("error: ", "note: ")) for line in err), err
    assert sum(line.startswith("error: ") for line in err) == (proc.returncode != 0)


# -- 7. option values are usage errors ----------------------------------------------------------------

@pytest.mark.parametrize("argv", [["check", "cand.toml", "--tolerance", "nan"],
                                  ["check", "cand.toml", "--eccentric-range", "2", "1"],
                                  ["check", "cand.toml", "--min-coverage", "5"],
                                  ["fit", "rig.csv", "--lo", "inf"],
                                  ["report", "cand.toml", "--lo", "inf"]], ids=lambda a: " ".join(a[1:]))
def test_invalid_option_values_exit_2(work, argv):
    assert_error(run(*argv, cwd=work), 2)


# -- 8. races and signals ---------------------------------------------------------------------------

def test_concurrent_imports_without_force_one_wins_the_others_exit_5(work):
    big = work / "big.csv"
    rows = C.recording_rows() * 40
    big.write_text(C.rig_table(rows=[(i / 100.0, *r[1:]) for i, r in enumerate(rows)]))
    procs = [subprocess.Popen([sys.executable, "-m", "actuator_design", "import", str(big), "-o", "out.parquet"],
                              cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env()) for _ in range(8)]
    results = [(p.wait(timeout=120), p.stderr.read().decode()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0] + [5] * 7, results
    assert all(len(err.strip().splitlines()) == 1 for code, err in results if code == 5)
    import pandas as pd

    assert len(pd.read_parquet(work / "out.parquet")) == len(rows)
    assert [p.name for p in work.iterdir() if p.name.endswith(".tmp")] == []


def _worker_pids(parent: int) -> list[int]:
    import psutil

    try:
        return [c.pid for c in psutil.Process(parent).children(recursive=True)]
    except psutil.Error:
        return []


def test_demo_workers_stop_with_the_parent_on_sigterm(tmp_path):
    import psutil

    out = tmp_path / "reports"
    out.mkdir()
    old = {name: f"old {name}".encode() for name in ("demo-mckibben-bare.html", "demo-mckibben-damped.html")}
    for name, data in old.items():
        (out / name).write_bytes(data)
    process = subprocess.Popen([sys.executable, "-m", "actuator_design", "demo", "-o", str(out)], cwd=tmp_path,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env())
    deadline = time.monotonic() + 60
    while len(_worker_pids(process.pid)) < 2 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    workers = _worker_pids(process.pid)
    if len(workers) < 2:
        process.kill()
        pytest.skip("demo rendered in one process (one core): no workers to stop")
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=HANG)
    assert process.returncode == 143, stderr
    assert stderr.decode().strip() == "error: terminated (SIGTERM); no output was replaced"
    gone, alive = psutil.wait_procs([psutil.Process(p) for p in workers if psutil.pid_exists(p)], timeout=HANG)
    assert not alive, f"workers still running: {alive}"
    # the message is true: nothing was replaced, and nothing will be (the workers are gone)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old


# -- 9. permissions -------------------------------------------------------------------------------------

def test_new_outputs_respect_the_umask_and_replaced_ones_keep_their_mode(work):
    proc = subprocess.run(["sh", "-c", f"umask 077 && exec {sys.executable} -m actuator_design import rig.csv -o t.csv"],
                          cwd=work, capture_output=True, timeout=HANG * 3, env=_env())
    assert proc.returncode == 0, proc.stderr
    assert (work / "t.csv").stat().st_mode & 0o777 == 0o600
    (work / "t.csv").chmod(0o640)
    assert run("import", "rig.csv", "-o", "t.csv", "--force", cwd=work).returncode == 0
    assert (work / "t.csv").stat().st_mode & 0o777 == 0o640


# -- 10. more reading faults ------------------------------------------------------------------------

def test_xlsx_zip_bomb_is_refused_before_inflating(work):
    import io
    import zipfile

    import pandas as pd

    buf = io.BytesIO()
    pd.DataFrame(C.recording_rows(), columns=C.HEADER.split(",")).to_excel(buf, index=False)
    source = zipfile.ZipFile(io.BytesIO(buf.getvalue()))
    bomb = work / "bomb.xlsx"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as archive:
        for info in source.infolist():
            data = source.read(info.filename)
            if info.filename == "xl/styles.xml":
                data = data.replace(b"</styleSheet>", b"<!--" + b" " * (200 * 2 ** 20) + b"--></styleSheet>")
            archive.writestr(info, data)
    assert bomb.stat().st_size < 2 ** 20
    assert_error(run("inspect", bomb, cwd=work), 3, "unpacks to 200 MiB", "xl/styles.xml")


@pytest.mark.skipif(not SHARED.is_dir(), reason="the DMC sample recordings are not beside the checkout")
@pytest.mark.parametrize(("old", "new"), [("Test Comments:\n", 'Test Comments:\n"unclosed comment\n'),
                                          ("\tStimulator\t", '\t"Stimulator\t')], ids=["comment", "protocol"])
def test_an_unclosed_quote_above_the_dmc_data_does_not_swallow_it(work, old, new):
    ddf = work / "quote.ddf"
    ddf.write_text((SHARED / "twitch.ddf").read_text().replace(old, new, 1))
    reference = work / "twitch.ddf"
    reference.write_text((SHARED / "twitch.ddf").read_text())
    for name, path in (("q.parquet", ddf), ("r.parquet", reference)):
        assert run("import", path, "-o", name, cwd=work).returncode == 0
    import pandas as pd

    pd.testing.assert_frame_equal(pd.read_parquet(work / "q.parquet"), pd.read_parquet(work / "r.parquet"))


def test_trial_numbers_beyond_float_precision_are_refused(work):
    rows = [(*r[:4], r[4] * 10 ** 19) for r in C.recording_rows()]
    (work / "trials.csv").write_text(C.rig_table(rows=rows))
    assert_error(run("import", "trials.csv", "-o", "t.csv", cwd=work), 3, "trial id", "2**53")


@pytest.mark.parametrize("target", ["/etc/passwd", "../outside.csv", "notes.txt.toml"])
def test_a_candidate_cannot_read_files_outside_its_folder(work, target):
    (work / "outside.csv").write_text("secret-line,x\n1,2\n")
    inner = work / "inner"
    inner.mkdir()
    (inner / "c.toml").write_text(f'[force_length]\nsamples = "{target}"\n')
    line = assert_error(run("check", inner / "c.toml", cwd=work), 3, "samples")
    assert "root:" not in line and "secret-line" not in line


def test_stale_temporaries_of_a_killed_run_are_removed_by_the_next(work):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = work / f".t.csv.actuator-design-{dead.pid}-0123abcd.tmp"
    stale.write_text("half")
    foreign = work / ".t.csv.a1b2c3d4.tmp"   # not ours: never touched
    foreign.write_text("someone else's")
    assert run("import", "rig.csv", "-o", "t.csv", cwd=work).returncode == 0
    assert not stale.exists() and foreign.read_text() == "someone else's"


# -- 11. HTML attributes ------------------------------------------------------------------------------

def test_ids_built_from_input_use_a_safe_alphabet(work):
    lit = work / "lit.csv"
    lit.write_text("id,label,k1,k2,k3,citation_key,l_min,l_max\n"
                   "javascript:alert(1),JS,-6.0,12.0,-5.0,\"javascript:alert(2)\",0.7,1.2\n")
    proc = run("report", "cand.toml", "--literature", lit, "--rows", "t1-rat1,javascript:alert(1)", "-o", "r",
               "--format", "html", cwd=work, timeout=REPORT)
    assert proc.returncode in (0, 1), proc.stderr
    html = (work / "r.html").read_text("utf-8")
    ids = re.findall(r'\b(?:id|aria-labelledby|aria-describedby)="([^"]*)"', html)
    fragments = re.findall(r'href="#([^"]*)"', html)
    assert ids and all(re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", i) for i in ids + fragments), \
        [i for i in ids + fragments if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", i)]
    assert "javascript:" not in " ".join(ids + fragments)
