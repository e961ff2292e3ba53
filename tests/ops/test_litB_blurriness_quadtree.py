"""Ops of ibla: blurriness map (Peng and Cosman 2017, Eq. 7-8) and the quadtree search."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from scipy import ndimage

from clearwater.ops.blurriness import blurriness_init, blurriness_max, close_holes
from clearwater.ops.quadtree import quadtree_region


def test_litB_blurriness_init_is_the_mean_of_four_scales():
    g = np.random.default_rng(0).random((70, 80))
    direct = np.mean(
        [np.abs(g - cv2.GaussianBlur(g, (r, r), r, borderType=cv2.BORDER_REFLECT_101)) for r in (9, 17, 33, 65)], axis=0
    )
    np.testing.assert_allclose(blurriness_init(g), direct, atol=1e-12)


def test_litB_blurriness_is_larger_where_the_image_is_sharp():
    rng = np.random.default_rng(1)
    g = np.full((64, 64), 0.5)
    g[:, :32] += 0.3 * rng.random((64, 32))  # textured (sharp) left half
    g[:, 32:] = cv2.GaussianBlur(0.5 + 0.3 * rng.random((64, 32)), (0, 0), 6)  # smooth right half
    p = blurriness_init(g)
    assert p[:, 4:28].mean() > 2 * p[:, 36:60].mean()


def test_litB_blurriness_max_and_closing_match_scipy():
    p = np.random.default_rng(2).random((20, 25))
    np.testing.assert_allclose(blurriness_max(p, patch=7), ndimage.maximum_filter(p, size=7, mode="nearest"))
    holes = np.ones((15, 15))
    holes[7, 7] = 0.0
    np.testing.assert_array_equal(close_holes(holes, patch=3), np.ones((15, 15)))


def test_litB_quadtree_finds_the_flat_corner_and_stops():
    rng = np.random.default_rng(3)
    m = rng.random((64, 64))
    m[40:, :24] = 0.5  # a flat patch at the bottom-left
    top, bottom, left, right = quadtree_region(m, statistic="var", min_side=8)
    # 64 -> bottom-left 32 -> its bottom-left 16 (all flat) -> four flat 8s: the first wins
    assert (top, bottom, left, right) == (48, 56, 0, 8)
    assert m[top:bottom, left:right].var() == 0.0


def test_litB_quadtree_tiny_and_errors():
    assert quadtree_region(np.zeros((1, 1)), min_side=1) == (0, 1, 0, 1)
    assert quadtree_region(np.zeros((3, 1)), min_side=1) == (0, 3, 0, 1)
    with pytest.raises(ValueError, match="statistic"):
        quadtree_region(np.zeros((4, 4)), statistic="max")
    with pytest.raises(ValueError, match="min_side"):
        quadtree_region(np.zeros((4, 4)), min_side=0)
    with pytest.raises(ValueError, match="p_init"):
        blurriness_max(np.zeros((2, 2, 3)))
