"""MATLAB-style bicubic imresize: Pillow's Keys a = -0.5 in the interior, mirror borders, order of dimensions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from clearwater.metrics._bicubic import cubic_kernel, imresize_bicubic


def _keys(x: float) -> float:
    x = abs(x)
    if x <= 1:
        return 1.5 * x**3 - 2.5 * x**2 + 1
    if x <= 2:
        return -0.5 * x**3 + 2.5 * x**2 - 4 * x + 2
    return 0.0


def _resize_1d_by_hand(signal: np.ndarray, out_len: int) -> np.ndarray:
    """One output sample at a time: MATLAB's mapping, 6 taps, mirrored indices, normalised weights."""
    n = signal.size
    scale = out_len / n
    shrink = scale < 1
    out = np.empty(out_len)
    for x in range(1, out_len + 1):
        u = x / scale + 0.5 * (1 - 1 / scale)
        width = 4 / scale if shrink else 4
        left = math.floor(u - width / 2)
        taps = [left + k for k in range(math.ceil(width) + 2)]
        w = [scale * _keys(scale * (u - j)) if shrink else _keys(u - j) for j in taps]
        total = sum(w)
        mirror = list(range(1, n + 1)) + list(range(n, 0, -1))
        out[x - 1] = sum(wi / total * signal[mirror[(j - 1) % (2 * n)] - 1] for wi, j in zip(w, taps, strict=True))
    return out


@pytest.mark.parametrize("out_len", [5, 9, 13, 26, 3])
def test_one_dimension_matches_sample_by_sample_definition(out_len):
    sig = np.random.default_rng(out_len).random(8) * 255
    got = imresize_bicubic(sig[:, None], size=(out_len, 1))[:, 0]
    np.testing.assert_allclose(got, _resize_1d_by_hand(sig, out_len), rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("size", [(28, 41), (12, 20), (23, 74)])
def test_interior_matches_pillow_bicubic(size):
    # Pillow's BICUBIC is Keys a = -0.5 with the same pixel-centre mapping (and antialiasing when
    # shrinking); only the borders differ (Pillow renormalises, MATLAB mirrors). Pillow stores float32.
    a = np.random.default_rng(0).random((23, 37)) * 255
    pil = np.asarray(Image.fromarray(a.astype(np.float32)).resize(size[::-1], Image.Resampling.BICUBIC), np.float64)
    got = imresize_bicubic(a, size=size)
    np.testing.assert_allclose(got[3:-3, 3:-3], pil[3:-3, 3:-3], rtol=0, atol=1e-4)


def test_constant_stays_constant_and_same_size_is_identity():
    a = np.full((13, 17, 3), 77.0)
    np.testing.assert_allclose(imresize_bicubic(a, size=(15, 20)), 77.0, rtol=1e-14)
    b = np.random.default_rng(1).random((9, 11))
    assert np.array_equal(imresize_bicubic(b, size=(9, 11)), b)


def test_kernel_values():
    np.testing.assert_allclose(cubic_kernel(np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])), [1, 0.5625, 0, -0.0625, 0, 0])


def test_channels_are_resized_independently():
    a = np.random.default_rng(2).random((10, 12, 3))
    out = imresize_bicubic(a, size=(15, 15))
    for c in range(3):
        np.testing.assert_array_equal(out[..., c], imresize_bicubic(a[..., c], size=(15, 15)))


def test_bad_size_raises():
    with pytest.raises(ValueError, match="size must be two positive integers"):
        imresize_bicubic(np.zeros((4, 4)), size=(0, 4))


@pytest.mark.parametrize(
    "shape, size",
    [((23, 37, 3), (25, 40)), ((24, 41, 3), (25, 45)), ((7, 5, 1), (10, 10)), ((1, 1, 3), (5, 5))],
    ids=["rows-last", "cols-last", "7x5", "1x1"],
)
@pytest.mark.parametrize("dtype", [np.uint8, np.int16, np.float64])
def test_fused_block_extrema_equal_resize_then_reduce(shape, size, dtype):
    from clearwater.metrics._bicubic import imresize_bicubic_block_extrema

    a = (np.random.default_rng(3).random(shape) * 200).astype(dtype)
    full = imresize_bicubic(a, size=size)
    rows, cols = size[0] // 5, size[1] // 5
    blocks = full[: rows * 5, : cols * 5].reshape(rows, 5, cols, 5, shape[2])
    bmax, bmin = imresize_bicubic_block_extrema(a, size=size, side=5, rows=rows, cols=cols)
    np.testing.assert_array_equal(bmax, blocks.max(axis=(1, 3)))
    np.testing.assert_array_equal(bmin, blocks.min(axis=(1, 3)))
