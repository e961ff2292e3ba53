"""Unsharp mask against an OpenCV blur computed here, and the threshold."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from clearwater.ops.unsharp_mask import gaussian_ksize, unsharp_mask

RNG = np.random.default_rng(11)


def test_float_matches_formula_with_opencv_gaussian():
    img = RNG.random((40, 50, 3))
    out = unsharp_mask(img, sigma=1.5, amount=0.7, threshold=0.0)
    k = gaussian_ksize(1.5)
    blur = cv2.GaussianBlur(img, (k, k), 1.5)
    np.testing.assert_allclose(out, np.clip(img + 0.7 * (img - blur), 0, 1), atol=1e-12)


def test_threshold_leaves_small_differences_alone():
    img = np.full((21, 21), 100, np.uint8)
    img[10, 10] = 103  # a bump of 3 < threshold 5
    np.testing.assert_array_equal(unsharp_mask(img, threshold=5.0), img)
    img[10, 10] = 160
    out = unsharp_mask(img, threshold=5.0)
    assert out[10, 10] > 160


def test_uint8_close_to_float():
    img = RNG.integers(0, 256, (64, 64, 3), dtype=np.uint8)
    a = unsharp_mask(img, threshold=0.0).astype(np.float64)
    b = unsharp_mask(img / 255.0, threshold=0.0) * 255.0
    np.testing.assert_allclose(a, b, atol=1.5)


def test_ksize_rule():
    assert gaussian_ksize(1.0) == 7 and gaussian_ksize(0.4) == 5


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"sigma": 0}, "sigma must be a positive"),
        ({"ksize": 4}, "ksize must be 0 or a positive odd"),
        ({"amount": -1}, "amount must be"),
        ({"threshold": -1}, "threshold must be"),
    ],
)
def test_errors_name_the_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        unsharp_mask(np.zeros((8, 8, 3), np.uint8), **kwargs)
