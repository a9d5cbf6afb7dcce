"""The HTML and PDF documents: strict HTML5, content found in both, determinism, atomic writing, exit codes."""

from __future__ import annotations

import io
import re
from pathlib import Path

import html5lib
import pytest
from pypdf import PdfReader

from actuator_design.cli.main import main
from actuator_design.resources import data_file
from report_inputs import MCKIBBEN, write_candidate, write_tidy_table

EPOCH = "1700000000"  # 2023-11-14 22:13:20 UTC
PARAMETERS = ("k1", "k2", "k3", "a_rel", "b_rel")
NS = {"h": "http://www.w3.org/1999/xhtml", "svg": "http://www.w3.org/2000/svg"}


def _report(tmp_path: Path, inputs, name="rep", extra=()) -> dict:
    out = tmp_path / name
    rc = main(["report", *map(str, inputs), "-o", str(out), *extra])
    assert rc == 0
    return {"html": out.with_name(name + ".html"), "pdf": out.with_name(name + ".pdf")}


@pytest.fixture(scope="module")
def candidate_report(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", EPOCH)
        tmp = tmp_path_factory.mktemp("cand")
        path = write_candidate(tmp / "pam.toml", MCKIBBEN, name="PAM-3")
        return _report(tmp, [path], extra=["--title", "PAM-3 <draft> & notes"])


@pytest.fixture(scope="module")
def bench_report(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", EPOCH)
        tmp = tmp_path_factory.mktemp("bench")
        return _report(tmp, [write_tidy_table(tmp / "bench.csv")])


def _strict_tree(path: Path):
    parser = html5lib.HTMLParser(strict=True, namespaceHTMLElements=True)
    return parser.parse(path.read_bytes())


def _text(element) -> str:
    return " ".join("".join(element.itertext()).split())


def test_html_is_strict_html5_with_verdict_parameters_and_figures(candidate_report):
    tree = _strict_tree(candidate_report["html"])
    verdict = tree.find(".//h:div[@id='verdict']", NS)
    assert "FAIL" in _text(verdict) and "score" in _text(verdict)
    params = tree.find(".//h:table[@id='table-parameters']", NS)
    cells = [[_text(td) for td in tr.findall("h:td", NS)] for tr in params.findall(".//h:tbody/h:tr", NS)]
    assert [row[0] for row in cells] == list(PARAMETERS)
    assert [row[1] for row in cells] == ["-3", "6.5", "-2.6", "0.6", "0.6"]
    assert all(row[-1] == "fail" for row in cells)
    figures = {f.get("id"): f for f in tree.findall(".//h:figure", NS)}
    assert {"fig-force-length", "fig-force-velocity"} <= set(figures)
    for fid, figure in figures.items():
        svg = figure.find("svg:svg", NS)
        assert svg is not None and svg.get("role") == "img"
        desc = svg.find("svg:desc", NS)
        assert svg.get("aria-describedby") == desc.get("id") and len(_text(desc)) > 80
    # The title is escaped text, not markup.
    assert _text(tree.find(".//h:h1", NS)) == "PAM-3 <draft> & notes"


def test_html_is_self_contained(candidate_report, bench_report):
    for report in (candidate_report, bench_report):
        text = report["html"].read_text("utf-8")
        assert "<script" not in text and "<link" not in text and "@import" not in text
        assert not re.search(r"""(src|href)\s*=\s*["'](?!#)""", text), "only in-page links are allowed"
        assert "url(http" not in text and "xlink:href=\"http" not in text
        ids = re.findall(r'\sid="([^"]+)"', text)
        assert len(ids) == len(set(ids)), "element ids must be unique across the inline SVGs"


def test_html_has_responsive_and_print_css(candidate_report):
    text = candidate_report["html"].read_text("utf-8")
    assert 'name="viewport"' in text and "@media print" in text and "@media (max-width" in text
    assert not re.search(r'<svg[^>]*\swidth="', text), "inline SVGs must scale with the page"


def _pdf_text(path: Path) -> tuple[str, int]:
    reader = PdfReader(io.BytesIO(path.read_bytes()))
    return " ".join(" ".join((page.extract_text() or "").split()) for page in reader.pages), len(reader.pages)


def test_pdf_carries_the_same_content(candidate_report):
    text, pages = _pdf_text(candidate_report["pdf"])
    assert 4 <= pages <= 8
    assert "FAIL" in text and "score" in text
    for param, value in zip(PARAMETERS, ("-3", "6.5", "-2.6", "0.6", "0.6")):
        assert re.search(rf"{param} {re.escape(value)} \[", text), param
    for title in ("Figure 1. Force-length", "Figure 2. Force-velocity and power", "1. Summary",
                  "6. References", "7. Reproducibility", "Erratum"):
        assert title in text
    # Figure text is real text (vector SVG embedded with its labels), not a raster image.
    assert "normalized length L/Lo" in text and "Rat1" in text
    reader = PdfReader(io.BytesIO(candidate_report["pdf"].read_bytes()))
    assert not any(page.images for page in reader.pages), "figures must be vector, not images"
    assert reader.metadata.creation_date.year == 2023


def test_bench_report_shows_fit_quality_and_provenance(bench_report):
    tree = _strict_tree(bench_report["html"])
    fit = _text(tree.find(".//h:table[@id='table-fit-force-length']", NS))
    assert "R²" in fit and "residual RMS" in fit and "95 % interval of k1" in fit
    provenance = _text(tree.find(".//h:table[@id='table-provenance']", NS))
    import hashlib

    digest = hashlib.sha256(bench_report["html"].with_name("bench.csv").read_bytes()).hexdigest()
    assert digest in provenance
    units = _text(tree.find(".//h:table[@id='table-units']", NS))
    assert "mm/s" in units
    text, _ = _pdf_text(bench_report["pdf"])
    assert digest[:40] in text.replace(" ", "") and "bench.csv" in text


def test_only_cited_references_are_listed(candidate_report):
    tree = _strict_tree(candidate_report["html"])
    keys = {li.get("id")[4:] for li in tree.findall(".//h:ol[@class='refs']/h:li", NS)}
    assert "klute2002" in keys and "hill1938" in keys and "bahler1968" in keys
    assert not keys & {"chou1996", "tondu2000", "zajac1989"}


def test_reproducibility_section_uses_source_date_epoch(candidate_report):
    text = candidate_report["html"].read_text("utf-8")
    assert "2023-11-14 22:13:20 UTC (SOURCE_DATE_EPOCH)" in text
    assert "actuator-design report " in text and "actuator-design 0.1.0" in text


def test_two_runs_are_byte_identical(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", EPOCH)
    path = write_candidate(tmp_path / "pam.toml", MCKIBBEN)
    first = {k: p.read_bytes() for k, p in _report(tmp_path, [path], "same").items()}
    second = {k: p.read_bytes() for k, p in _report(tmp_path, [path], "same", ["--force"]).items()}
    assert first == second
    monkeypatch.setenv("SOURCE_DATE_EPOCH", str(int(EPOCH) + 86400))
    third = {k: p.read_bytes() for k, p in _report(tmp_path, [path], "same", ["--force"]).items()}
    assert third["pdf"] != first["pdf"] and third["html"] != first["html"]


def test_existing_report_is_kept_when_the_run_fails(tmp_path, capsys):
    good = write_candidate(tmp_path / "pam.toml", MCKIBBEN)
    paths = _report(tmp_path, [good], "keep")
    before = {k: p.read_bytes() for k, p in paths.items()}
    bad = tmp_path / "bad.toml"
    bad.write_text("[force_length]\nk1 = -6\nk2 = 12\n", encoding="utf-8")
    rc = main(["report", str(bad), "-o", str(tmp_path / "keep"), "--force"])
    assert rc == 3
    assert "bad.toml" in capsys.readouterr().err
    assert {k: p.read_bytes() for k, p in paths.items()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "keep.html", "keep.pdf", "pam.toml"]


def test_infeasible_fit_exits_4_and_writes_nothing(tmp_path, capsys):
    # Isometric points rising monotonically with length: not concave, so Lo cannot be found.
    table = tmp_path / "monotonic.csv"
    table.write_text("length [mm],force [N]\n" + "".join(f"{150 + 5 * i},{10 + 3 * i + 0.1 * i * i}\n"
                                                          for i in range(10)), encoding="utf-8")
    rc = main(["report", str(table), "-o", str(tmp_path / "none")])
    assert rc == 4
    assert "not concave" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["monotonic.csv"]


@pytest.mark.parametrize("args, code", [
    (["--format", "docx"], 2),
    ([], 5),  # the report exists and --force is missing
])
def test_usage_and_output_errors(tmp_path, args, code):
    path = write_candidate(tmp_path / "pam.toml", MCKIBBEN)
    (tmp_path / "x.html").write_text("old", encoding="utf-8")
    rc = main(["report", str(path), "-o", str(tmp_path / "x"), *args])
    assert rc == code
    assert (tmp_path / "x.html").read_text("utf-8") == "old" and not (tmp_path / "x.pdf").exists()


def test_html_only_format(tmp_path):
    path = write_candidate(tmp_path / "pam.toml", MCKIBBEN)
    assert main(["report", str(path), "-o", str(tmp_path / "h"), "--format", "html"]) == 0
    assert (tmp_path / "h.html").exists() and not (tmp_path / "h.pdf").exists()


def test_strict_exits_1_on_a_failing_verdict(tmp_path):
    path = write_candidate(tmp_path / "pam.toml", MCKIBBEN)
    assert main(["report", str(path), "-o", str(tmp_path / "s"), "--strict"]) == 1
    assert (tmp_path / "s.html").exists()


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    if not data_file("bench", "truth.json").is_file():
        pytest.skip("the bundled example campaign data/bench/ is not present")
    out = tmp_path_factory.mktemp("demo")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", EPOCH)
        assert main(["demo", "-o", str(out)]) == 0
        first = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
        assert main(["demo", "-o", str(out)]) == 0
    return out, first


def test_demo_is_rerunnable_and_byte_identical(demo_dir):
    out, first = demo_dir
    second = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
    assert set(first) == {"demo-mckibben-bare.html", "demo-mckibben-bare.pdf",
                          "demo-mckibben-damped.html", "demo-mckibben-damped.pdf"}
    assert first == second


def test_demo_report_shows_extraction_and_provenance(demo_dir):
    out, _ = demo_dir
    tree = _strict_tree(out / "demo-mckibben-bare.html")
    ids = {f.get("id") for f in tree.findall(".//h:figure", NS)}
    assert {"fig-force-length", "fig-force-velocity", "fig-trials-1", "fig-trials-2"} <= ids
    extraction = _text(tree.find(".//h:table[@id='table-extraction']", NS))
    assert "isometric, active" in extraction and "isometric, passive" in extraction
    provenance = _text(tree.find(".//h:table[@id='table-provenance']", NS))
    assert "data/bench/mckibben_bare_isometric.csv" in provenance
    assert "bluehill_csv" in provenance and "tdms" in provenance
    text, pages = _pdf_text(out / "demo-mckibben-bare.pdf")
    assert "Trials of data/bench/mckibben_bare_isometric.csv" in text and pages >= 6
