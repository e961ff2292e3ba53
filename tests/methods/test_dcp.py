"""dcp: fast path vs reference on real images, and the reference against the ops."""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.io.image import read_image
from clearwater.methods import get_method
from clearwater.metrics import psnr
from clearwater.ops.dark_channel import dehaze


@pytest.mark.parametrize("folder", ["uieb_challenging60/raw", "lsui_test_sample/raw", "oceandark_lowlight/raw"])
def test_dcp_fast_path_within_40db_of_reference(datasets, folder):
    path = sorted((datasets / folder).iterdir())[5]
    img = read_image(path)
    fast = clearwater.enhance(img, method="dcp")
    ref = clearwater.enhance(img, method="dcp", reference=True)
    assert psnr(fast, ref) >= 40.0, path.name


def test_reference_is_the_plain_dehaze_op():
    img = np.random.default_rng(0).random((40, 50, 3))
    p = get_method("dcp").defaults()
    ours = get_method("dcp").reference(img, **p)
    plain = dehaze(img, patch=p["patch"], omega=p["omega"], t0=p["t0"], radius=p["radius"], eps=p["eps"])
    np.testing.assert_allclose(ours, plain, atol=1e-12)


def test_dcp_restores_a_synthetic_haze():
    yy, xx = np.mgrid[0:96, 0:128]
    j = np.stack([0.1 + 0.6 * ((xx // 16 + yy // 16) % 2), 0.2 + 0.3 * xx / 128, 0.15 + 0.5 * yy / 96], -1)
    a = np.array([0.8, 0.85, 0.9])
    hazy = (j * 0.5 + a * 0.5 * 255 / 255).astype(np.float64)
    hazy_u8 = np.clip(np.rint(hazy * 255), 0, 255).astype(np.uint8)
    out = clearwater.enhance(hazy_u8, method="dcp", radius=16, eps=1e-3, patch=5) / 255.0
    assert np.abs(out - j).mean() < 0.5 * np.abs(hazy - j).mean()


def test_estimate_gives_atmospheric_light():
    m = get_method("dcp")
    img = np.full((64, 64, 3), 40, np.uint8)
    img[:8, :8] = (200, 210, 220)
    stats = m.estimate(img, **m.defaults())
    assert set(stats) == {"atmospheric"}
    assert stats["atmospheric"].shape == (3,) and np.all(stats["atmospheric"] > 40 / 255)
