"""``clearwater bench`` end to end on a tiny dataset, and the report in a real browser."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from clearwater import write_image

CLI = [sys.executable, "-m", "clearwater"]


def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _scene(seed: int) -> np.ndarray:
    import cv2

    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, (12, 16, 3), dtype=np.uint8)
    return cv2.GaussianBlur(cv2.resize(base, (128, 96), interpolation=cv2.INTER_NEAREST), (3, 3), 0)


@pytest.fixture(scope="module")
def bench_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    data = root / "tiny"
    for k in range(3):
        clean = _scene(k)
        write_image(data / "reference" / f"im{k}.png", clean)
        hazy = (clean * np.array([0.35, 0.8, 0.9]) + np.array([10, 60, 70])).clip(0, 255).astype(np.uint8)
        write_image(data / "raw" / f"im{k}.png", hazy)
    out = root / "out"
    cmd = CLI + ["bench", str(data), "--methods", "identity,gray-world", "-o", str(out), "--workers", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    return data, out, proc, cmd


def test_bench_writes_every_file(bench_run):
    _, out, proc, _ = bench_run
    assert proc.returncode == 0, proc.stderr
    for name in (
        "results.csv",
        "summary.csv",
        "report.html",
        "timing.csv",
        "timing.md",
        "quality_originals.csv",
        "quality_originals.md",
        "quality_enhanced.csv",
        "quality_enhanced.md",
    ):
        assert (out / name).is_file(), name
    assert "report:" in proc.stdout and "gray-world" in proc.stdout


def test_results_are_tidy_and_full_reference_metrics_present(bench_run):
    _, out, _, _ = bench_run
    rows = _read_csv(out / "results.csv")
    assert set(rows[0]) == {"dataset", "image", "method", "metric", "value"}
    metrics = {r["metric"] for r in rows}
    assert {"uiqm", "uicm", "uism", "uiconm", "uciqe", "psnr", "ssim", "ciede2000", "ms", "orb_matches"} <= metrics
    methods = {r["method"] for r in rows}
    assert methods == {"input", "identity", "gray-world"}
    # identity scores exactly as the input does

    def get(m, k):
        return sorted(float(r["value"]) for r in rows if r["method"] == m and r["metric"] == k)

    np.testing.assert_allclose(get("identity", "psnr"), get("input", "psnr"))
    assert len(get("gray-world", "psnr")) == 3


def test_summary_has_the_documented_columns(bench_run):
    _, out, _, _ = bench_run
    rows = _read_csv(out / "summary.csv")
    assert list(rows[0]) == ["dataset", "method", "metric", "mean", "std", "median", "count", "left_out"]
    psnr = [r for r in rows if r["method"] == "gray-world" and r["metric"] == "psnr"][0]
    assert psnr["count"] == "3" and psnr["left_out"] == "0"


def test_second_run_is_served_from_the_cache_and_new_methods_only_run_what_is_new(bench_run):
    data, out, _, cmd = bench_run
    cache = sorted(p for p in (out / "cache").rglob("*.json"))
    stamps = {p: p.stat().st_mtime_ns for p in cache}
    cmd2 = [c if c != "identity,gray-world" else "identity,gray-world,white-patch" for c in cmd]
    proc = subprocess.run(cmd2, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items()), "cached records were recomputed"
    new = [p for p in (out / "cache").rglob("*.json") if p not in stamps]
    assert len(new) == 3 and all("white-patch" in str(p) for p in new)


def test_bench_rejects_unknown_method_and_output_inside_data(bench_run, tmp_path):
    data, _, _, _ = bench_run
    proc = subprocess.run(
        CLI + ["bench", str(data), "--methods", "nope", "-o", str(tmp_path / "o")], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "unknown method 'nope'" in proc.stderr
    proc = subprocess.run(
        CLI + ["bench", str(data), "--methods", "identity", "-o", str(data / "out")], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "inside the dataset" in proc.stderr


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.browser
def test_report_loads_in_headless_chromium_with_every_image_and_no_console_error(bench_run, tmp_path):
    exe = _chromium()
    if exe is None:
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    _, out, proc, _ = bench_run
    assert proc.returncode == 0
    errors: list[str] = []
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
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("requestfailed", lambda r: errors.append(f"failed: {r.url}"))
            page.goto((out / "report.html").as_uri())
            page.wait_for_load_state("load")
            images = page.evaluate(
                "Array.from(document.images).filter(i => i.getAttribute('src')).map(i => [i.getAttribute('src'), "
                "i.complete && i.naturalWidth > 0])"
            )
            assert len(images) >= 3 * 4  # 3 images x (input, 2 methods, reference)
            broken = [src for src, ok in images if not ok]
            assert not broken, broken
            assert page.locator("td.best").count() > 0
            # sorting by a column reorders rows; the lightbox opens on click
            page.locator("table.sortable th", has_text="PSNR").first.click()
            page.locator(".grid img").first.click()
            page.wait_for_function("document.querySelector('#lightbox img').naturalWidth > 0")
            assert page.locator("#lightbox.open").count() == 1
            page.keyboard.press("Escape")
            page.screenshot(path=str(out / "report-screenshot.png"), full_page=True)
        finally:
            browser.close()
    assert not errors, errors
    assert (out / "report-screenshot.png").stat().st_size > 10_000


def _bench(*args):
    from typer.testing import CliRunner

    from clearwater.cli import app

    return CliRunner().invoke(app, ["bench", *map(str, args)])


def test_an_unreadable_file_is_named_once_with_its_reason(tmp_path):
    data = tmp_path / "data"
    write_image(data / "good.png", _scene(0))
    (data / "empty.jpg").write_bytes(b"")
    r = _bench(data, "--methods", "identity", "--no-features", "-o", tmp_path / "out")
    assert r.exit_code == 1, r.output
    lines = [ln.strip() for ln in r.stderr.splitlines() if "empty.jpg" in ln]
    # one line per bad file (not one per method), the path written once
    assert lines == [f"{data / 'empty.jpg'}: is empty (0 bytes)"], r.stderr
    assert "1 failure(s)" in r.stderr


def test_a_failing_method_is_named_in_the_failure_line(tmp_path, monkeypatch):
    import clearwater

    real = clearwater.enhance

    def broken(image, method="clearwater", **kw):
        if method == "gray-world":
            raise RuntimeError("kernel exploded")
        return real(image, method=method, **kw)

    monkeypatch.setattr(clearwater, "enhance", broken)
    data = tmp_path / "data"
    write_image(data / "good.png", _scene(0))
    r = _bench(data, "--methods", "identity,gray-world", "--no-features", "-o", tmp_path / "out")
    assert r.exit_code == 1, r.output
    # "[gray-world]" was eaten as rich markup, leaving "good.png : kernel exploded"
    assert f"{data / 'good.png'} [gray-world]: kernel exploded" in r.stderr, r.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--methods", ""], "--methods"),
        (["--methods", " , "], "--methods"),
        (["--methods", "identity", "--uiqm-variant", "x"], "--uiqm-variant"),
        (["--methods", "identity", "--uciqe-variant", "x"], "--uciqe-variant"),
    ],
)
def test_empty_method_list_and_bad_variants_are_usage_errors_naming_the_option(tmp_path, args, message):
    data = tmp_path / "data"
    write_image(data / "good.png", _scene(0))
    r = _bench(data, *args, "-o", tmp_path / "out")
    assert r.exit_code == 2, r.output
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_every_file_written_is_readable_like_a_plainly_created_one(bench_run, tmp_path):
    # cache records, thumbnails, tables: a shared results folder must not be owner-only
    _, out, proc, _ = bench_run
    assert proc.returncode == 0
    plain = tmp_path / "plain"
    plain.write_text("x")
    expected = plain.stat().st_mode & 0o777
    modes = {p.relative_to(out).as_posix(): p.stat().st_mode & 0o777 for p in out.rglob("*") if p.is_file()}
    wrong = {k: oct(v) for k, v in modes.items() if v != expected}
    assert not wrong, wrong
