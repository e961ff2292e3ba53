"""Block pooling onto the grid of the fast dark channel prior."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops.block_pool import block_pool, grid_shape


def test_block_pool_reduces_each_block_with_clipped_edges():
    x = np.arange(5 * 7, dtype=np.float64).reshape(5, 7)
    out = block_pool(x, factor=3, reduce="min")
    assert out.shape == grid_shape(5, 7, 3) == (2, 3)
    np.testing.assert_array_equal(out, [[0, 3, 6], [21, 24, 27]])
    np.testing.assert_array_equal(block_pool(x, factor=3, reduce="max"), [[16, 19, 20], [30, 33, 34]])
    # the last block of the last row holds two pixels (rows 3 and 4 of column 6)
    np.testing.assert_allclose(block_pool(x, factor=3, reduce="mean")[1, 2], (27 + 34) / 2)


def test_block_pool_of_colour_image_is_per_channel_and_factor_one_is_identity():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (9, 8, 3), dtype=np.uint8)
    np.testing.assert_array_equal(block_pool(img, factor=1, reduce="min"), img.astype(np.float64))
    out = block_pool(img, factor=4, reduce="mean")
    assert out.shape == (3, 2, 3)
    np.testing.assert_allclose(out[0, 1], img[:4, 4:8].reshape(-1, 3).mean(axis=0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"factor": 0}, "factor must be a positive integer"),
        ({"factor": 2, "reduce": "median"}, "reduce must be one of"),
    ],
)
def test_block_pool_rejects_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        block_pool(np.zeros((4, 4)), **kwargs)
