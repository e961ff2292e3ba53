"""``clearwater demo``: pages and images written, PSNR shown, the path to open printed."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
from skimage.metrics import peak_signal_noise_ratio
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io.image import read_image
from clearwater.synth.demo import DEMO_METHODS, DEMO_WATERS, build_demo, psnr


def test_demo_methods_are_the_thesis_pair_and_the_default():
    assert DEMO_METHODS == ("rajesh2019", "rajesh2019-clahe", "clearwater")
    assert set(DEMO_WATERS) == {"brown", "green", "blue"}


def test_psnr_matches_scikit_image():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, (20, 30, 3), dtype=np.uint8)
    b = np.clip(a.astype(int) + rng.integers(-9, 10, a.shape), 0, 255).astype(np.uint8)
    assert psnr(b, a) == pytest.approx(peak_signal_noise_ratio(a, b, data_range=255), rel=1e-12)


def test_demo_cli_writes_page_images_and_prints_the_path(tmp_path):
    out = tmp_path / "demo"
    r = CliRunner().invoke(app, ["demo", "-o", str(out), "--size", "64x48", "--method", "identity"])
    assert r.exit_code == 0, r.output
    index = out / "index.html"
    assert f"open {index.resolve().as_uri()}" in r.output
    page = index.read_text()
    for src in re.findall(r"<img src='([^']+)'", page):
        assert (out / src).is_file(), src
    n_rows = 3 * 3  # scenes x waters
    assert page.count("<b>raw</b>") == n_rows and page.count("<b>identity</b>") == n_rows
    assert page.count("<b>ground truth</b>") == n_rows
    # identity leaves the raw image as it is: the PSNR shown for both is the same number
    raw = read_image(out / "images" / "mine-wall_brown_raw.png")
    same = read_image(out / "images" / "mine-wall_brown_identity.png")
    np.testing.assert_array_equal(raw, same)
    expected = psnr(raw, read_image(out / "images" / "mine-wall_truth.png"))
    assert page.count(f"PSNR {expected:.2f} dB") >= 2


def test_unavailable_methods_are_named_not_fatal(tmp_path):
    result = build_demo(tmp_path, size=(32, 24), methods=("identity", "no-such-method"), waters={"blue": "ocean-II"})
    assert "no-such-method" in result.missing_methods
    assert "no-such-method" in result.index.read_text()
    assert ("tunnel", "blue", "identity") in result.scores


def test_unknown_demo_water_is_refused(tmp_path):
    with pytest.raises(ValueError, match="demo water 'grey': unknown water type 'lake'"):
        build_demo(tmp_path, size=(32, 24), methods=("identity",), waters={"grey": "lake"})


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.browser
@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_demo_page_loads_every_image_in_headless_chromium(tmp_path):
    build_demo(tmp_path / "demo", size=(48, 32), methods=("identity",))
    index = tmp_path / "demo" / "index.html"
    n_images = index.read_text().count("<figure")
    cmd = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--virtual-time-budget=5000",
        "--dump-dom",
        index.as_uri(),
    ]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    assert f'data-images-loaded="{n_images}"' in dom, dom[:500]
    assert 'data-images-broken="0"' in dom


def test_unknown_method_on_the_command_line_is_a_usage_error(tmp_path):
    out = tmp_path / "demo"
    r = CliRunner().invoke(app, ["demo", "-o", str(out), "--size", "32x24", "--method", "rajesh2091"])
    assert r.exit_code == 2, r.output
    assert "unknown method 'rajesh2091'" in r.output and "rajesh2019-clahe" in r.output
    assert not out.exists()  # refused before anything is rendered


def test_a_method_failing_while_rendering_exits_1_after_writing_the_page(tmp_path, monkeypatch):
    import clearwater.api

    real = clearwater.api.enhance

    def broken(image, method="clearwater", **kw):
        if method == "gray-world":
            raise TypeError("kernel signature changed")
        return real(image, method=method, **kw)

    monkeypatch.setattr(clearwater.api, "enhance", broken)
    out = tmp_path / "demo"
    r = CliRunner().invoke(app, ["demo", "-o", str(out), "--size", "32x24", "-m", "identity", "-m", "gray-world"])
    assert r.exit_code == 1, r.output
    assert "gray-world" in r.output and "kernel signature changed" in r.output
    page = (out / "index.html").read_text()
    assert page.count("<b>identity</b>") == 9 and "kernel signature changed" in page
    assert "not available in this build" not in page  # it is registered; it failed
    assert "failed while rendering" in page
