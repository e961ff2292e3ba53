"""Ops of udcp and fusion2018: G-B dark channel and transmission, normalised unsharp mask."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from clearwater.ops.normalized_unsharp import normalized_unsharp_mask
from clearwater.ops.underwater_dark_channel import underwater_dark_channel, underwater_transmission


@pytest.mark.parametrize("patch", [1, 3, 15])
def test_litB_underwater_dark_channel_is_a_min_filter_of_green_and_blue(patch):
    img = np.random.default_rng(0).integers(0, 256, (21, 30, 3), dtype=np.uint8)
    img[..., 0] = 0  # red must not count
    direct = ndimage.minimum_filter(np.minimum(img[..., 1], img[..., 2]), size=patch, mode="nearest")
    np.testing.assert_array_equal(underwater_dark_channel(img, patch=patch), direct)


def test_litB_underwater_transmission_formula():
    x = np.random.default_rng(1).random((12, 13, 3))
    A = np.array([0.2, 0.8, 0.9])
    direct = 1 - 0.95 * ndimage.minimum_filter(np.minimum(x[..., 1] / 0.8, x[..., 2] / 0.9), size=5, mode="nearest")
    np.testing.assert_allclose(underwater_transmission(x, A, omega=0.95, patch=5), direct, atol=1e-12)
    u8 = np.clip(np.rint(x * 255), 0, 255).astype(np.uint8)
    np.testing.assert_allclose(
        underwater_transmission(u8, A, patch=5), underwater_transmission(u8 / 255.0, A, patch=5), atol=1e-12
    )


def test_litB_underwater_ops_errors():
    with pytest.raises(ValueError, match="atmospheric"):
        underwater_transmission(np.zeros((3, 3, 3)), np.array([0.5, 0.0, 0.5]))
    with pytest.raises(ValueError, match="patch"):
        underwater_dark_channel(np.zeros((3, 3, 3)), patch=0)
    with pytest.raises(ValueError, match="omega"):
        underwater_transmission(np.zeros((3, 3, 3)), np.ones(3), omega=1.5)


def test_litB_normalized_unsharp_matches_direct_formula():
    x = np.random.default_rng(2).random((25, 31, 3))
    blur = np.stack([ndimage.gaussian_filter(x[..., c], 3.0, mode="mirror", truncate=3.0) for c in range(3)], -1)
    high = x - blur
    lo, hi = high.reshape(-1, 3).min(0), high.reshape(-1, 3).max(0)
    direct = (x + (high - lo) / (hi - lo)) / 2
    np.testing.assert_allclose(normalized_unsharp_mask(x, sigma=3.0), direct, atol=1e-6)


def test_litB_normalized_unsharp_flat_and_range():
    np.testing.assert_allclose(normalized_unsharp_mask(np.full((4, 5, 3), 0.2)), 0.35, atol=1e-12)
    y = normalized_unsharp_mask(np.random.default_rng(3).random((9, 8)).astype(np.float32), sigma=1.0)
    assert y.dtype == np.float32 and y.min() >= 0 and y.max() <= 1
