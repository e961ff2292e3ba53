"""CLAHE: the OpenCV oracle, the MATLAB clip-limit mapping, Lab handling."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from clearwater.ops.clahe import clahe, clahe_lab, matlab_clip_limit
from clearwater.ops.colour_spaces import srgb_to_lab

RNG = np.random.default_rng(2)


def test_clahe_channel_equals_opencv():
    ch = RNG.integers(40, 120, (120, 160), dtype=np.uint8)
    ref = cv2.createCLAHE(clipLimit=3.0, tileGridSize=(4, 6)).apply(ch)
    np.testing.assert_array_equal(clahe(ch, clip_limit=3.0, tile_grid=(4, 6)), ref)


def test_clahe_lab_changes_lightness_only_uint8():
    img = RNG.integers(0, 256, (96, 128, 3), dtype=np.uint8)
    out = clahe_lab(img, clip_limit=2.0)
    lab_in = cv2.cvtColor(img, cv2.COLOR_RGB2LAB)
    expected_l = cv2.createCLAHE(clipLimit=2.0, tileGridSize=(8, 8)).apply(lab_in[..., 0])
    lab_out = cv2.cvtColor(out, cv2.COLOR_RGB2LAB).astype(int)
    # a round trip through 8-bit Lab moves L by a few levels at most
    assert np.abs(lab_out[..., 0] - expected_l).mean() < 1.5


def test_clahe_lab_float_lightness_is_opencv_clahe_of_quantised_l():
    yy, xx = np.mgrid[0:96, 0:128]
    img = np.stack([0.2 + 0.3 * xx / 128, 0.3 + 0.2 * yy / 96, 0.4 + 0.1 * np.sin(xx / 9.0)], axis=-1)
    out = clahe_lab(img, clip_limit=2.0)
    assert out.dtype == np.float64 and out.shape == img.shape
    lab = srgb_to_lab(img)
    level = np.clip(np.rint(lab[..., 0] * 255 / 100), 0, 255).astype(np.uint8)
    expected_l = cv2.createCLAHE(clipLimit=2.0, tileGridSize=(8, 8)).apply(level) * (100 / 255)
    got = srgb_to_lab(out)
    inside = (out > 0).all(-1) & (out < 1).all(-1)  # pixels not clipped out of gamut
    assert inside.mean() > 0.9
    assert np.abs(expected_l - lab[..., 0]).mean() > 2.0  # CLAHE moves L* by several units here
    np.testing.assert_allclose(got[..., 0][inside], expected_l[inside], atol=1e-9)
    np.testing.assert_allclose(got[..., 1:][inside], lab[..., 1:][inside], atol=1e-9)


def test_matlab_mapping_known_values():
    np.testing.assert_allclose(matlab_clip_limit(0.53), 1 + 0.53 * 255)
    np.testing.assert_allclose(matlab_clip_limit(0.0), 1.0)
    np.testing.assert_allclose(matlab_clip_limit(0.01), 3.55)


def test_matlab_mapping_clips_same_count_as_matlab_formula():
    tile = 64 * 64
    m = 0.2
    matlab_count = tile / 256 + m * (tile - tile / 256)
    np.testing.assert_allclose(matlab_clip_limit(m) * tile / 256, matlab_count)


@pytest.mark.parametrize(
    "kwargs, match", [({"clip_limit": 0}, "clip_limit must be"), ({"tile_grid": (0, 8)}, "tile_grid must")]
)
def test_errors_name_the_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        clahe(np.zeros((16, 16), np.uint8), **kwargs)


def test_bad_matlab_limit():
    with pytest.raises(ValueError, match="MATLAB ClipLimit"):
        matlab_clip_limit(1.5)


@pytest.mark.parametrize(
    "shape, clip, grid", [((120, 160), 2.0, (8, 8)), ((300, 400), 136.15, (8, 8)), ((101, 157), 3.0, (4, 6))]
)
def test_tile_luts_reproduce_opencv_clahe(shape, clip, grid):
    from clearwater.ops.clahe import clahe_apply, clahe_tile_luts

    ch = cv2.GaussianBlur(RNG.integers(0, 256, shape, dtype=np.uint8), (0, 0), 3)
    ref = cv2.createCLAHE(clipLimit=clip, tileGridSize=grid).apply(ch).astype(int)
    luts, th, tw = clahe_tile_luts(ch, clip_limit=clip, tile_grid=grid)
    # OpenCV rounds its tables to uint8 before interpolating: do the same to compare
    ours = np.rint(clahe_apply(ch, np.clip(np.rint(luts), 0, 255), th, tw)).astype(int)
    assert np.abs(ours - ref).max() <= 1  # float32 (OpenCV) vs float64 interpolation
    assert (ours != ref).mean() < 0.01


def test_clahe_apply_is_continuous_between_levels():
    from clearwater.ops.clahe import clahe_apply, clahe_tile_luts

    ch = cv2.GaussianBlur(RNG.integers(0, 256, (64, 96), dtype=np.uint8), (0, 0), 2)
    luts, th, tw = clahe_tile_luts(ch, clip_limit=4.0, tile_grid=(4, 4))
    level = ch.astype(np.float64) + 0.3
    step = np.abs(clahe_apply(level + 1e-3, luts, th, tw) - clahe_apply(level, luts, th, tw))
    slope = np.diff(luts, axis=2).max()  # the steepest transfer function, levels per level
    assert step.max() <= slope * 1e-3 + 1e-12
    # and at integer levels it is the unrounded OpenCV table value (one tile: no interpolation)
    one, h1, w1 = clahe_tile_luts(ch, clip_limit=4.0, tile_grid=(1, 1))
    np.testing.assert_allclose(clahe_apply(ch.astype(np.float64), one, h1, w1), one[0, 0][ch], atol=1e-12)
