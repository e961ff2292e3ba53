"""Guided filter: a direct window-by-window computation vs the box-filter formula."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.ops.guided_filter import box_mean, fast_guided_filter, guided_filter

RNG = np.random.default_rng(9)


def _direct_guided_filter(guide, p, r, eps):
    """He et al. Eq. 7-9 literally: a linear model per window, then averaging over windows."""
    h, w = guide.shape
    a = np.zeros((h, w))
    b = np.zeros((h, w))
    for y in range(h):
        for x in range(w):
            win_i = guide[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1]
            win_p = p[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1]
            mu, var = win_i.mean(), win_i.var()
            a[y, x] = ((win_i * win_p).mean() - mu * win_p.mean()) / (var + eps)
            b[y, x] = win_p.mean() - a[y, x] * mu
    q = np.zeros((h, w))
    for y in range(h):
        for x in range(w):
            sa = a[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1].mean()
            sb = b[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1].mean()
            q[y, x] = sa * guide[y, x] + sb
    return q


def test_box_formula_equals_direct_windows():
    guide = RNG.random((23, 19))
    p = RNG.random((23, 19))
    np.testing.assert_allclose(
        guided_filter(guide, p, radius=3, eps=1e-3), _direct_guided_filter(guide, p, 3, 1e-3), atol=1e-10
    )


def test_box_mean_borders_use_window_inside_image():
    x = RNG.random((6, 7))
    np.testing.assert_allclose(box_mean(x, radius=1)[0, 0], x[:2, :2].mean())


def test_self_guided_constant_image_is_unchanged():
    guide = np.full((20, 20), 0.4)
    np.testing.assert_allclose(guided_filter(guide, guide, radius=4, eps=1e-4), guide, atol=1e-12)


def test_multichannel_src_equals_per_channel():
    guide = RNG.random((30, 25))
    p = RNG.random((30, 25, 3))
    q = guided_filter(guide, p, radius=5, eps=1e-2)
    for c in range(3):
        np.testing.assert_allclose(q[..., c], guided_filter(guide, p[..., c], radius=5, eps=1e-2), atol=1e-12)


def test_fast_guided_filter_close_to_full_on_smooth_input():
    yy, xx = np.mgrid[0:120, 0:160] / 160.0
    guide = 0.5 + 0.3 * np.sin(3 * xx) * np.cos(2 * yy)
    p = 0.2 + 0.5 * xx
    full = guided_filter(guide, p, radius=16, eps=1e-3)
    fast = fast_guided_filter(guide, p, radius=16, eps=1e-3, scale=4)
    assert np.sqrt(np.mean((full - fast) ** 2)) < 5e-3
    np.testing.assert_allclose(fast_guided_filter(guide, p, radius=16, eps=1e-3, scale=1), full, atol=1e-12)


def test_float32_in_float32_out():
    guide = RNG.random((10, 10)).astype(np.float32)
    assert guided_filter(guide, guide, radius=2, eps=1e-3).dtype == np.float32


@pytest.mark.parametrize(
    "kwargs, match", [({"radius": 0}, "radius must be a positive integer"), ({"eps": 0}, "eps must be")]
)
def test_errors_name_the_parameter(kwargs, match):
    guide = np.zeros((8, 8))
    with pytest.raises(ValueError, match=match):
        guided_filter(guide, guide, **{"radius": 2, "eps": 1e-3, **kwargs})


def test_shape_mismatch():
    with pytest.raises(ValueError, match="src must be"):
        guided_filter(np.zeros((8, 8)), np.zeros((8, 9)), radius=2)
