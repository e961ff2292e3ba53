"""The fast SSIM and CIEDE2000 give scikit-image's values (the definitions we state)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage.color import deltaE_ciede2000, rgb2lab
from skimage.metrics import structural_similarity

from clearwater import read_image
from clearwater.metrics import ciede2000, ssim
from clearwater.metrics.full_reference import SSIM_PARAMETERS


def _skimage_ssim(img, ref):
    return structural_similarity(ref.astype(np.float64), img.astype(np.float64), **SSIM_PARAMETERS)


def _skimage_de(img, ref):
    a = rgb2lab(img / 255.0, illuminant="D65", observer="2")
    b = rgb2lab(ref / 255.0, illuminant="D65", observer="2")
    return float(np.mean(deltaE_ciede2000(b, a)))


def _pairs():
    rng = np.random.default_rng(3)
    noise = rng.integers(0, 256, (61, 83, 3), dtype=np.uint8)
    yield "noise-vs-blur", noise, cv2.GaussianBlur(noise, (5, 5), 0)
    grey = np.full((9, 7, 3), 128, np.uint8)
    yield "flat-vs-flat", grey, grey.copy()
    # greys and colours whose chroma is 0 on one side exercise the hue special cases
    a = np.zeros((8, 8, 3), np.uint8)
    b = rng.integers(0, 256, (8, 8, 3), dtype=np.uint8)
    b[:4] = b[:4, :, :1]
    yield "black-vs-mixed", a, b
    yield (
        "saturated",
        np.dstack([np.full((8, 8), 255, np.uint8), np.zeros((8, 8), np.uint8), np.zeros((8, 8), np.uint8)]),
        b,
    )


@pytest.mark.parametrize("name,img,ref", list(_pairs()), ids=[p[0] for p in _pairs()])
def test_fast_ssim_and_ciede2000_equal_scikit_image(name, img, ref):
    np.testing.assert_allclose(ssim(img, ref), _skimage_ssim(img, ref), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ciede2000(img, ref), _skimage_de(img, ref), rtol=1e-10, atol=1e-10)


def test_fast_metrics_equal_scikit_image_on_a_real_pair(datasets):
    raw = read_image(datasets / "uieb_t90_subset" / "raw" / "807.png")
    ref = read_image(datasets / "uieb_t90_subset" / "reference" / "807.png")
    np.testing.assert_allclose(ssim(raw, ref), _skimage_ssim(raw, ref), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ciede2000(raw, ref), _skimage_de(raw, ref), rtol=1e-10, atol=1e-10)
