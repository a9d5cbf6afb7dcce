"""The HTML report in headless Chromium: no console error, no failed or external request; screenshots.

Skipped when Chromium is absent, except under CI (``CI=true``), where its absence is a failure.
"""

from __future__ import annotations

import os
import struct

import pytest

from actuator_design.cli.main import main
from cdp_browser import Browser, find_chromium
from report_inputs import write_tidy_table


@pytest.fixture(scope="module")
def chromium():
    binary = find_chromium()
    if binary is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("Chromium is required in CI (apt-get install chromium)")
        pytest.skip("Chromium is not installed")
    return binary


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_driver_reports_console_errors_and_failed_requests(chromium, tmp_path):
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html lang="en"><head><title>t</title></head><body>'
                    '<img src="missing.png" alt="x"><script>console.error("boom")</script></body></html>',
                    encoding="utf-8")
    with Browser(chromium, tmp_path / "profile") as browser:
        browser.open(page.as_uri())
        problems = browser.problems()
    assert any("boom" in p for p in problems)
    assert any("ERR_FILE_NOT_FOUND" in p for p in problems)


@pytest.mark.parametrize("width, height", [(1280, 900), (390, 844)])
def test_report_opens_cleanly_and_is_screenshotted(chromium, tmp_path, width, height):
    table = write_tidy_table(tmp_path / "bench.csv")
    assert main(["report", str(table), "-o", str(tmp_path / "r"), "--format", "html"]) == 0
    report = tmp_path / "r.html"
    with Browser(chromium, tmp_path / "profile", width=width, height=height) as browser:
        browser.open(report.as_uri())
        assert browser.problems() == []
        assert browser.requests() == [report.as_uri()]
        # Nothing wider than the viewport: tables scroll inside their wrapper, figures scale.
        assert browser.evaluate("document.documentElement.scrollWidth") <= width
        shots = {name: browser.screenshot(tmp_path / f"{name}-{width}.png", selector)
                 for name, selector in (("summary", "#summary"), ("force-length", "#fig-force-length"),
                                        ("force-velocity", "#fig-force-velocity"))}
        svg_width = browser.evaluate("document.querySelector('#fig-force-length svg').getBoundingClientRect().width")
    assert 0.5 * min(width, 736) < svg_width <= width
    for path in shots.values():
        w, h = _png_size(path)
        assert w > 200 and h > 150
