"""Kernels of the ``clearwater`` method that must equal numpy to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops._clearwater_kernels import channel_means


@pytest.mark.parametrize("shape", [(135, 240, 3), (256, 256, 3), (1, 300, 3), (300, 1, 3), (1, 1, 3), (7, 5, 4), (9, 11, 1)])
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
