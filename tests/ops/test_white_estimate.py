"""White estimates: known values, dtype handling, errors."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops.white_estimate import estimate_white

RNG = np.random.default_rng(3)


def test_known_values_float():
    img = RNG.random((20, 30, 3))
    np.testing.assert_allclose(estimate_white(img, method="gray-world"), img.reshape(-1, 3).mean(0), rtol=1e-12)
    np.testing.assert_allclose(estimate_white(img, method="white-patch"), img.reshape(-1, 3).max(0), rtol=1e-12)
    np.testing.assert_allclose(
        estimate_white(img, method="percentile", percentile=90), np.percentile(img.reshape(-1, 3), 90, axis=0)
    )
    p6 = (img.reshape(-1, 3) ** 6).mean(0) ** (1 / 6)
    np.testing.assert_allclose(estimate_white(img, method="shades-of-gray", p=6), p6, rtol=1e-12)


def test_uint8_is_on_the_unit_scale():
    img = RNG.integers(0, 256, (10, 10, 3), dtype=np.uint8)
    np.testing.assert_allclose(estimate_white(img), img.reshape(-1, 3).mean(0) / 255.0, rtol=1e-12)
    np.testing.assert_allclose(
        estimate_white(img, method="shades-of-gray"), estimate_white(img / 255.0, method="shades-of-gray")
    )


def test_shades_of_gray_p1_is_gray_world():
    img = RNG.random((8, 9, 3))
    np.testing.assert_allclose(estimate_white(img, method="shades-of-gray", p=1), estimate_white(img), rtol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": "grey"}, "method must be one of gray-world"),
        ({"method": "percentile", "percentile": 0}, "percentile must lie in"),
        ({"method": "shades-of-gray", "p": 0.5}, "p must be a finite number >= 1"),
    ],
)
def test_bad_parameters_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        estimate_white(np.ones((2, 2, 3)), **kwargs)
