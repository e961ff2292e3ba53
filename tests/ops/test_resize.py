"""resize: default keeps the size, OpenCV oracle, errors."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from clearwater.ops.resize import resize


def test_default_keeps_size_and_copies():
    img = np.random.default_rng(0).integers(0, 256, (7, 9, 3), dtype=np.uint8)
    out = resize(img)
    np.testing.assert_array_equal(out, img)
    assert out is not img


def test_size_matches_opencv_area():
    img = np.random.default_rng(0).integers(0, 256, (400, 600, 3), dtype=np.uint8)
    np.testing.assert_array_equal(
        resize(img, size=(300, 200)), cv2.resize(img, (300, 200), interpolation=cv2.INTER_AREA)
    )


def test_scale_and_float_range():
    img = np.random.default_rng(0).random((40, 60, 3))
    out = resize(img, scale=1.5, interpolation="cubic")
    assert out.shape == (60, 90, 3) and out.dtype == np.float64
    assert out.min() >= 0 and out.max() <= 1


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"interpolation": "lanczos"}, "interpolation must be one of"),
        ({"size": (0, 4)}, "size must be two positive"),
        ({"size": (4, 4), "scale": 2.0}, "give size or scale"),
        ({"scale": -1.0}, "scale must be positive"),
    ],
)
def test_errors_name_the_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        resize(np.zeros((4, 4, 3), np.uint8), **kwargs)
