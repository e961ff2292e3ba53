"""Kernels of the ``clearwater`` method that must equal numpy to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops._channel_means import channel_means
from clearwater.ops._compensated_planes import compensated_planes
from clearwater.ops._halve import halve_u8_to_f32


@pytest.mark.parametrize(
    "shape", [(135, 240, 3), (256, 256, 3), (1, 300, 3), (300, 1, 3), (1, 1, 3), (7, 5, 4), (9, 11, 1)]
)
def test_channel_means_equal_numpy_mean_over_the_two_leading_axes_bitwise(shape):
    rng = np.random.default_rng(sum(shape))
    x = rng.random(shape) ** 3  # values of many magnitudes: rounding differs with the summation order
    np.testing.assert_array_equal(channel_means(x), x.mean(axis=(0, 1)))


def test_channel_means_differ_from_a_pairwise_sum_so_the_order_is_tested():
    """numpy's pairwise summation along one contiguous axis rounds otherwise: a check
    that the bitwise equality above is not trivially true."""
    x = np.random.default_rng(3).random((256, 256, 3)) ** 3
    planar = [np.ascontiguousarray(x[:, :, c]).ravel().sum() / x[:, :, 0].size for c in range(3)]
    assert not np.array_equal(channel_means(x), np.array(planar))


@pytest.mark.parametrize("shape", [(540, 960, 3), (541, 963, 3), (3, 3, 3), (2, 2, 3), (2, 9, 3), (9, 2, 3)])
def test_halve_u8_to_f32_equals_opencv_halving_of_the_float32_frame_bitwise(shape):
    import cv2

    x = np.random.default_rng(sum(shape)).integers(0, 256, shape, dtype=np.uint8)
    h, w = shape[0] // 2, shape[1] // 2
    expected = cv2.resize(x[: 2 * h, : 2 * w].astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
    out = np.empty((h, w, 3), np.float32)
    halve_u8_to_f32(x.reshape(shape[0], shape[1] * 3), out.reshape(h, w * 3))
    np.testing.assert_array_equal(out, expected.reshape(h, w, 3))


@pytest.mark.parametrize("gains", [(0.0, 0.0), (0.37, 0.05), (1.9, 2.5)])
def test_compensated_planes_equal_compensate_channels_bitwise(gains):
    from clearwater.ops.channel_compensation import compensate_channels

    x = np.random.default_rng(5).random((135, 240, 3))
    g = np.array(gains)
    planes = compensated_planes(x, g)
    expected = compensate_channels(x, gains=g)
    np.testing.assert_array_equal(np.moveaxis(planes.reshape(3, 135, 240), 0, -1), expected)
    if gains != (0.0, 0.0):
        assert not np.array_equal(expected, x)  # the compensation did something to compare
