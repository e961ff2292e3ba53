"""The saturation matrix against OpenCV's BT.601 grey and the identity."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from clearwater.ops.saturation_matrix import saturation_matrix


def test_zero_saturation_gives_opencv_grey_in_every_channel():
    rgb = np.random.default_rng(0).random((6, 9, 3)).astype(np.float32)
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    out = rgb @ saturation_matrix(saturation=0.0).T.astype(np.float32)
    for c in range(3):
        np.testing.assert_allclose(out[..., c], grey, atol=1e-6)


def test_unit_saturation_is_the_identity():
    np.testing.assert_allclose(saturation_matrix(saturation=1.0), np.eye(3), atol=1e-15)


def test_luma_is_preserved_at_any_saturation():
    rgb = np.random.default_rng(1).random((10, 3))
    luma = rgb @ np.array([0.299, 0.587, 0.114])
    for s in (0.3, 0.76, 1.7):
        np.testing.assert_allclose(
            (rgb @ saturation_matrix(saturation=s).T) @ np.array([0.299, 0.587, 0.114]), luma, rtol=1e-12
        )


def test_negative_saturation_is_rejected():
    with pytest.raises(ValueError, match="saturation"):
        saturation_matrix(saturation=-0.1)
