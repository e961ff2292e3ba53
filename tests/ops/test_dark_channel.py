"""Dark channel prior pieces: known values, the min filter oracle, recovery of a hazed scene."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from clearwater.ops import dark_channel as dc

RNG = np.random.default_rng(4)


def test_dark_channel_equals_scipy_min_filter_inside():
    img = RNG.random((40, 50, 3))
    ours = dc.dark_channel(img, patch=7)
    ref = ndimage.minimum_filter(img.min(axis=2), size=7, mode="nearest")
    np.testing.assert_array_equal(ours, ref)  # 'nearest' padding never lowers a min: equal everywhere


def test_dark_channel_uint8_dtype_and_value():
    img = np.full((9, 9, 3), 200, np.uint8)
    img[4, 4, 1] = 3
    d = dc.dark_channel(img, patch=3)
    assert d.dtype == np.uint8
    assert d[3:6, 3:6].max() == 3 and d[0, 0] == 200


def test_atmospheric_light_mean_and_brightest():
    img = np.full((100, 100, 3), 0.2)
    img[:2, :5] = [0.8, 0.9, 0.7]  # 10 pixels = 0.1 %
    img[0, 0] = [0.9, 0.95, 0.9]
    dark = dc.dark_channel(img, patch=1)
    np.testing.assert_allclose(dc.atmospheric_light(img, dark, mode="brightest"), [0.9, 0.95, 0.9])
    np.testing.assert_allclose(dc.atmospheric_light(img, dark, mode="mean"), img[:2, :5].reshape(-1, 3).mean(0))


def test_recovery_inverts_the_haze_model():
    J = RNG.random((30, 30, 3)) * 0.8 + 0.1
    A = np.array([0.7, 0.8, 0.9])
    t = np.full((30, 30), 0.6)
    hazy = J * t[..., None] + A * (1 - t[..., None])
    np.testing.assert_allclose(dc.recover(hazy, t, A, t0=0.1), J, atol=1e-12)


def test_transmission_formula():
    img = RNG.random((20, 20, 3)) * 0.5 + 0.25
    A = np.array([0.9, 0.8, 0.85])
    t = dc.transmission(img, A, omega=0.95, patch=5)
    np.testing.assert_allclose(t, 1 - 0.95 * dc.dark_channel(img / A, patch=5), atol=1e-12)


def test_dehaze_restores_contrast_of_synthetic_haze():
    yy, xx = np.mgrid[0:120, 0:160]
    J = np.stack([0.1 + 0.6 * ((xx // 20 + yy // 20) % 2), 0.2 + 0.3 * (xx / 160), 0.15 + 0.5 * (yy / 120)], axis=-1)
    A = np.array([0.8, 0.85, 0.9])
    t = 0.5
    hazy = J * t + A * (1 - t)
    out = dc.dehaze(hazy, patch=5, radius=20, eps=1e-3)
    assert np.abs(out - J).mean() < 0.5 * np.abs(hazy - J).mean()


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: dc.dark_channel(np.zeros((4, 4, 3)), patch=0), "patch must be a positive integer"),
        (lambda: dc.atmospheric_light(np.zeros((4, 4, 3)), np.zeros((4, 4)), mode="max"), "mode must be one of"),
        (lambda: dc.atmospheric_light(np.zeros((4, 4, 3)), np.zeros((4, 4)), top_fraction=0), "top_fraction"),
        (lambda: dc.transmission(np.zeros((4, 4, 3)), np.zeros(3)), "atmospheric must be three positive"),
        (lambda: dc.recover(np.zeros((4, 4, 3)), np.ones((4, 4)), np.ones(3), t0=0), "t0 must lie"),
        (lambda: dc.dark_channel(np.zeros((4, 4))), r"image must be RGB \(H, W, 3\)"),
    ],
)
def test_errors_name_the_parameter(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()
