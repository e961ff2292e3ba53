"""The report's stylesheet in a real browser: row names readable in the image grid."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import clearwater.bench

CSS = Path(clearwater.bench.__file__).with_name("report.css")


@pytest.mark.browser
@pytest.mark.parametrize("n_columns", [1, 28], ids=["one-method", "all-methods"])
def test_grid_row_names_break_between_words_not_inside_them(tmp_path, n_columns):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    page_file = tmp_path / "grid.html"
    # with --methods all the grid is wider than the page: the name column must not collapse
    cells = '<td><img width="130" height="98"></td>' * n_columns
    # the grid as report.py writes it; "colour-chart.png" is a synth scene's name
    page_file.write_text(
        f'<html><head><link rel="stylesheet" href="{CSS.as_uri()}"></head><body><div class="grid"><table>'
        '<tr><td class="rowname" id="n">colour-chart.png</td>' + f"{cells}</tr>"
        "</table></div></body></html>"
    )
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=exe,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 600})
            page.goto(page_file.as_uri())
            # line boxes of the words "colour-" and "chart.png": each on one line
            rects = page.evaluate(
                """() => { const t = document.getElementById('n').firstChild, r = document.createRange();
                   const lines = (a, b) => { r.setStart(t, a); r.setEnd(t, b); return r.getClientRects().length; };
                   return [lines(0, 7), lines(7, 16)]; }"""
            )
        finally:
            browser.close()
    assert rects == [1, 1], f"a word of the row name is split across lines: {rects}"
