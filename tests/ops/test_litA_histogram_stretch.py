"""Order-statistic stretch limits (Limare et al. 2011) and the clipped affine stretch."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops.channel_lut import affine_luts, apply_channel_luts
from clearwater.ops.contrast_stretch import stretch_limits
from clearwater.ops.histogram_stretch import saturation_limits, stretch_between, stretch_luts


def _sorted_limits(x, s1, s2):
    n = x.shape[0] * x.shape[1]
    v = np.sort(x.reshape(n, -1), axis=0)
    return v[int(np.floor(n * s1 / 100))], v[int(np.ceil(n * (1 - s2 / 100))) - 1]


@pytest.mark.parametrize("s1, s2", [(0.0, 0.0), (1.0, 1.0), (0.5, 3.0), (10.0, 0.0)])
def test_litA_limits_match_sorted_values_uint8_and_float(s1, s2):
    img = np.random.default_rng(4).integers(0, 256, (37, 23, 3), dtype=np.uint8)
    lo, hi = _sorted_limits(img, s1, s2)
    a, b = saturation_limits(img, low_percent=s1, high_percent=s2)
    np.testing.assert_array_equal(a, lo)
    np.testing.assert_array_equal(b, hi)
    f = np.random.default_rng(5).normal(size=(37, 23))  # any real range (Retinex outputs)
    lo, hi = _sorted_limits(f, s1, s2)
    a, b = saturation_limits(f, low_percent=s1, high_percent=s2)
    np.testing.assert_allclose(a, lo)
    np.testing.assert_allclose(b, hi)


def test_litA_symmetric_limits_agree_with_thesis_stretch_limits():
    img = np.random.default_rng(6).integers(0, 256, (40, 50, 3), dtype=np.uint8)
    a, b = saturation_limits(img, low_percent=1.5, high_percent=1.5)
    c, d = stretch_limits(img, clip_percent=1.5)
    np.testing.assert_allclose(a / 255, c)
    np.testing.assert_allclose(b / 255, d)


def test_litA_limits_reject_bad_percentages():
    img = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ValueError, match="low_percent"):
        saturation_limits(img, low_percent=60.0, high_percent=50.0)


def test_litA_stretch_between_formula_and_flat_channel():
    x = np.random.default_rng(7).random((10, 12, 3))
    lo, hi = np.array([0.2, 0.1, 0.5]), np.array([0.8, 0.1, 0.9])
    y = stretch_between(x, low=lo, high=hi)
    np.testing.assert_allclose(y[..., 0], np.clip((x[..., 0] - 0.2) / 0.6, 0, 1))
    np.testing.assert_allclose(y[..., 1], x[..., 1])  # flat limits: unchanged
    np.testing.assert_allclose(y[..., 2], np.clip((x[..., 2] - 0.5) / 0.4, 0, 1))


def test_litA_stretch_between_float32_fast_path_matches_float64():
    x = np.random.default_rng(8).random((30, 20, 3))
    kw = dict(
        low=np.array([0.1, 0.2, 0.3]),
        high=np.array([0.7, 0.9, 0.95]),
        out_low=np.array([0.0, 0.1, 0.0]),
        out_high=np.array([1.0, 1.0, 0.8]),
    )
    y32 = stretch_between(x.astype(np.float32), **kw)
    assert y32.dtype == np.float32
    np.testing.assert_allclose(y32, stretch_between(x, **kw), atol=1e-6)


def test_litA_stretch_luts_and_apply_match_numpy_indexing():
    img = np.random.default_rng(9).integers(0, 256, (13, 17, 3), dtype=np.uint8)
    luts = stretch_luts(low=np.array([10.0, 0.0, 50.0]), high=np.array([200.0, 255.0, 60.0]))
    out = apply_channel_luts(img, luts)
    expected = np.stack([np.clip(np.rint(luts[c][img[..., c]]), 0, 255) for c in range(3)], axis=-1)
    np.testing.assert_array_equal(out, expected)
    gains = apply_channel_luts(img, affine_luts(gain=np.array([1.5, 1.0, 0.5])))
    np.testing.assert_array_equal(gains, np.clip(np.rint(img * np.array([1.5, 1.0, 0.5])), 0, 255))


def test_litA_apply_channel_luts_rejects_bad_input():
    with pytest.raises(ValueError, match="luts"):
        apply_channel_luts(np.zeros((2, 2, 3), np.uint8), np.zeros((256, 3)))
    with pytest.raises(ValueError, match="image"):
        apply_channel_luts(np.zeros((2, 2), np.uint8), np.zeros((3, 256)))
