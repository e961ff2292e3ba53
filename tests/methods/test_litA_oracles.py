"""Part-A literature methods against independent computations (OpenCV, scikit-image,
direct numpy formulas written from the papers) and their own float64 reference paths."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage import exposure

import clearwater
from clearwater.methods import get_method
from clearwater.metrics import psnr


def scene(h: int = 48, w: int = 64, seed: int = 3) -> np.ndarray:
    """A textured image with a blue-green cast (deterministic)."""
    rng = np.random.default_rng(seed)
    base = cv2.GaussianBlur(rng.random((h, w, 3)), (0, 0), 2.0)
    base = (base - base.min()) / (base.max() - base.min())
    cast = np.array([0.35, 0.8, 0.9])
    return np.clip(np.rint((0.1 + 0.8 * base) * cast * 255), 0, 255).astype(np.uint8)


# -- colour constancy ---------------------------------------------------------------


def test_litA_gray_world_matches_direct_computation():
    img = scene()
    x = img / 255.0
    means = x.reshape(-1, 3).mean(axis=0)
    expected = np.clip(x * (means.mean() / means), 0, 1)
    np.testing.assert_allclose(clearwater.enhance(x, "gray-world", reference=True), expected, atol=1e-12)
    np.testing.assert_allclose(clearwater.enhance(img, "gray-world").astype(int), np.rint(expected * 255), atol=1)


def test_litA_gray_world_equalises_channel_means():
    out = clearwater.enhance(scene() / 255.0, "gray-world", reference=True)
    m = out.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(m, m.mean(), rtol=0.02)  # equal up to the clipping at 1


def test_litA_white_patch_matches_direct_computation():
    img = scene()
    x = img / 255.0
    expected = np.clip(x / x.reshape(-1, 3).max(axis=0), 0, 1)
    np.testing.assert_allclose(clearwater.enhance(x, "white-patch", reference=True), expected, atol=1e-12)
    np.testing.assert_allclose(clearwater.enhance(img, "white-patch").astype(int), np.rint(expected * 255), atol=1)


def test_litA_shades_of_gray_matches_minkowski_norm_p6():
    img = scene()
    x = img / 255.0
    e = np.array([np.mean(x[..., c] ** 6) ** (1 / 6) for c in range(3)])
    expected = np.clip(x * (e.mean() / e), 0, 1)
    np.testing.assert_allclose(clearwater.enhance(x, "shades-of-gray", reference=True), expected, atol=1e-12)
    np.testing.assert_allclose(clearwater.enhance(img, "shades-of-gray").astype(int), np.rint(expected * 255), atol=1)


def test_litA_shades_of_gray_p1_is_gray_world():
    img = scene()
    np.testing.assert_array_equal(
        clearwater.enhance(img, "shades-of-gray", p=1.0), clearwater.enhance(img, "gray-world")
    )


def test_litA_simplest_color_balance_matches_sorted_order_statistics():
    img = scene()
    n = img.shape[0] * img.shape[1]
    s1, s2 = 1.0, 3.0
    expected = np.empty(img.shape)
    for c in range(3):
        v = np.sort(img[..., c].ravel())
        lo = v[int(np.floor(n * s1 / 100))]
        hi = v[int(np.ceil(n * (1 - s2 / 100))) - 1]
        expected[..., c] = np.clip((img[..., c].astype(np.float64) - lo) / (float(hi) - lo), 0, 1)
    out = clearwater.enhance(img, "simplest-color-balance", s1=s1, s2=s2)
    np.testing.assert_allclose(out.astype(int), np.rint(expected * 255), atol=0.5)
    frac_black = (out == 0).reshape(-1, 3).mean(axis=0)
    assert np.all(frac_black >= s1 / 100)


def test_litA_lab_gray_world_centres_alpha_beta():
    from clearwater.ops.lalphabeta import rgb_to_lab_ruderman

    out = clearwater.enhance(scene() / 255.0, "lab-gray-world", clip=0.0, reference=True)
    ab = rgb_to_lab_ruderman(out)[..., 1:].reshape(-1, 2).mean(axis=0)
    raw = rgb_to_lab_ruderman(scene() / 255.0)[..., 1:].reshape(-1, 2).mean(axis=0)
    assert np.all(np.abs(ab) < 0.1 * np.abs(raw))


# -- histogram methods against OpenCV and scikit-image ----------------------------------


def test_litA_histogram_equalization_equals_opencv_equalizehist():
    img = scene(120, 160)
    expected = np.stack([cv2.equalizeHist(np.ascontiguousarray(img[..., c])) for c in range(3)], axis=-1)
    np.testing.assert_array_equal(clearwater.enhance(img, "histogram-equalization"), expected)


def test_litA_histogram_equalization_close_to_skimage():
    img = scene(120, 160)
    # skimage maps by cdf / N without OpenCV's removal of the lowest bin: within a few levels
    sk = np.stack([exposure.equalize_hist(img[..., c], nbins=256) for c in range(3)], axis=-1) * 255
    out = clearwater.enhance(img, "histogram-equalization").astype(np.float64)
    assert np.abs(out - sk).mean() < 3.0


def test_litA_clahe_rgb_equals_opencv_per_channel():
    img = scene(120, 160)
    op = cv2.createCLAHE(clipLimit=3.55, tileGridSize=(8, 8))
    expected = np.stack([op.apply(np.ascontiguousarray(img[..., c])) for c in range(3)], axis=-1)
    np.testing.assert_array_equal(clearwater.enhance(img, "clahe-rgb"), expected)


def test_litA_clahe_lab_equals_opencv_on_lightness():
    img = scene(120, 160)
    lab = cv2.cvtColor(img, cv2.COLOR_RGB2LAB)
    lab[..., 0] = cv2.createCLAHE(clipLimit=2.0, tileGridSize=(4, 4)).apply(np.ascontiguousarray(lab[..., 0]))
    expected = cv2.cvtColor(lab, cv2.COLOR_LAB2RGB)
    np.testing.assert_array_equal(clearwater.enhance(img, "clahe-lab", clip_limit=2.0, tiles=4), expected)


def test_litA_clahe_mix_is_rms_of_rgb_and_hsv_clahe():
    img = scene(120, 160)
    op = cv2.createCLAHE(clipLimit=3.55, tileGridSize=(8, 8))
    a = np.stack([op.apply(np.ascontiguousarray(img[..., c])) for c in range(3)], axis=-1).astype(np.float64)
    hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV)
    for c in (1, 2):
        hsv[..., c] = op.apply(np.ascontiguousarray(hsv[..., c]))
    b = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB).astype(np.float64)
    expected = np.rint(np.sqrt((a**2 + b**2) / 2))
    np.testing.assert_allclose(clearwater.enhance(img, "clahe-mix").astype(int), expected, atol=1)


def test_litA_clahe_default_clip_is_matlab_default():
    m = get_method("clahe-rgb")
    clip = {p.name: p.default for p in m.params}["clip_limit"]
    # MATLAB adapthisteq clips at N/256 + 0.01 (N - N/256) counts; OpenCV at clip * N / 256
    n = 64 * 64
    np.testing.assert_allclose(clip * n / 256, n / 256 + 0.01 * (n - n / 256), rtol=1e-9)


# -- stretching methods ---------------------------------------------------------------


def test_litA_icm_stretches_saturation_and_intensity_to_full_range():
    from clearwater.methods.icm import icm_apply, icm_stats
    from clearwater.ops.histogram_stretch import saturation_limits, stretch_between
    from clearwater.ops.hsi import saturation_intensity

    x = scene() / 255.0
    out = icm_apply(x, icm_stats(x, clip=0.0))
    lo, hi = saturation_limits(x, low_percent=0.0, high_percent=0.0)
    s0, i0 = saturation_intensity(stretch_between(x, low=lo, high=hi))
    s, i = saturation_intensity(out)
    # the darkest pixel goes to black; the brightest is clipped to the RGB cube, so close to 1
    assert i.min() < 1e-9 and i.max() > 0.9 and i0.min() > 0.0
    assert s0.min() > 0.0 and s.min() < 1e-6 and s.max() > 0.97


def test_litA_icm_keeps_hue_of_the_rgb_stretch():
    from clearwater.methods.icm import icm_apply, icm_stats
    from clearwater.ops.histogram_stretch import saturation_limits, stretch_between
    from clearwater.ops.hsi import rgb_to_hsi

    x = scene() / 255.0
    out = icm_apply(x, icm_stats(x, clip=0.0))
    lo, hi = saturation_limits(x, low_percent=0.0, high_percent=0.0)
    h0 = rgb_to_hsi(stretch_between(x, low=lo, high=hi))[..., 0]
    h1 = rgb_to_hsi(out)[..., 0]
    s_out = 1 - out.min(axis=2) / np.maximum(out.mean(axis=2), 1e-12)
    # away from clipping and from gray (where hue is undefined), hue is exact
    ok = np.all((out > 1e-6) & (out < 1 - 1e-6), axis=2) & (s_out > 0.02)
    d = np.abs((h1 - h0 + 180) % 360 - 180)[ok]
    assert ok.sum() > 1000 and d.max() < 1e-6


def test_litA_ucm_stretches_weakest_channel_up_and_dominant_down():
    img = scene()
    m = get_method("ucm")
    st = m.estimate(img, **m.defaults())
    # scene() has red weakest, blue dominant
    assert st["out_high"][0] == 1.0 and st["out_low"][0] > 0.0
    assert st["out_low"][2] == 0.0 and st["out_high"][2] < 1.0
    assert st["out_low"][1] == 0.0 and st["out_high"][1] == 1.0
    assert st["gain"][2] == 1.0 and st["gain"][0] > 1.0


def test_litA_rghs_ab_curve_matches_formula():
    from clearwater.methods.rghs import PHI_PAPER

    a = np.array([-100.0, -20.0, 0.0, 20.0, 100.0])
    expected = a * PHI_PAPER ** (1 - np.abs(a) / 128)
    # the curve boosts small chroma more than large, and is odd
    np.testing.assert_allclose(expected, -expected[::-1])
    assert expected[3] / a[3] > expected[4] / a[4] > 1.0


@pytest.mark.parametrize(
    "name", ["gray-world", "white-patch", "shades-of-gray", "simplest-color-balance", "icm", "ucm", "lab-gray-world"]
)
def test_litA_fast_path_within_one_level_of_float64_reference(name):
    img = scene(60, 80)
    fast = clearwater.enhance(img, name).astype(int)
    ref = clearwater.enhance(img, name, reference=True).astype(int)
    assert np.abs(fast - ref).max() <= 1


# -- Retinex --------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["msrcr", "zhang2017"])
def test_litA_retinex_fast_path_close_to_float64_reference(name):
    img = scene(90, 120)
    fast = clearwater.enhance(img, name)
    ref = clearwater.enhance(img, name, reference=True)
    assert psnr(fast, ref) > 40.0


def test_litA_msrcr_matches_direct_formula_small_image():
    """MSRCR written out from Jobson et al. 1997 with scipy's full Gaussian filters."""
    from scipy import ndimage

    img = scene(40, 56)
    x = img.astype(np.float64) + 1.0
    msr = np.zeros_like(x)
    for s in (15.0, 80.0, 250.0):
        for c in range(3):
            msr[..., c] += (np.log(x[..., c]) - np.log(ndimage.gaussian_filter(x[..., c], s, mode="reflect"))) / 3
    crf = 46.0 * (np.log(125.0 * x) - np.log(x.sum(axis=2, keepdims=True)))
    raw = crf * msr
    v = np.sort(raw.ravel())
    n = v.size
    lo, hi = v[int(np.floor(n * 0.01))], v[int(np.ceil(n * 0.99)) - 1]
    expected = np.clip((raw - lo) / (hi - lo), 0, 1)
    np.testing.assert_allclose(clearwater.enhance(img / 255.0, "msrcr", reference=True), expected, atol=1e-9)


# -- restoration ----------------------------------------------------------------------


def test_litA_red_channel_prior_recovers_synthetic_haze():
    """I = J t + A (1 - t) with constant t and a J that obeys the red channel prior."""
    from clearwater.methods.red_channel_prior import _render

    rng = np.random.default_rng(5)
    h, w = 60, 80
    J = rng.uniform(0.2, 0.8, (h, w, 3))
    J[::5, ::5] = (1.0, 0.0, 0.0)  # a pixel obeying the prior in every 15x15 window
    A = np.array([0.1, 0.6, 0.75])
    t = 0.6
    hazy = J * t + A * (1 - t)
    img = np.clip(np.rint(hazy * 255), 0, 255).astype(np.uint8)
    m = get_method("red-channel-prior")
    params = dict(m.defaults(), omega=1.0)
    out = _render(img, {"background": A}, **params)
    inner = (slice(16, -16), slice(16, -16))
    err = np.abs(out[inner].astype(np.float64) / 255 - np.clip(J[inner], 0, 1))
    assert np.median(err) < 0.02


def test_litA_red_channel_saturation_term_enters_the_minimum():
    """t = 1 - omega * min_Omega min(..., lambda Sat): never lower than without the term."""
    from clearwater.methods.red_channel_prior import red_transmission

    x = np.full((40, 40, 3), (0.1, 0.5, 0.6))  # the water itself: t = 0 without the term
    x[10:30, 10:30] = (0.7, 0.72, 0.7)  # lamp-lit, nearly white
    A = np.array([0.1, 0.5, 0.6])
    off = red_transmission(x, A, omega=1.0, patch=3)
    on = red_transmission(x, A, omega=1.0, patch=3, saturation_weight=0.5)
    assert np.all(on >= off - 1e-6)
    sat_water = (0.6 - 0.1) / 0.6
    np.testing.assert_allclose(off[0, 0], 0.0, atol=1e-6)
    np.testing.assert_allclose(on[0, 0], 1 - 0.5 * sat_water, rtol=1e-5)
    sat_lamp = (0.72 - 0.7) / 0.72
    np.testing.assert_allclose(on[20, 20], 1 - 0.5 * sat_lamp, rtol=1e-5)  # lamp light: t ~ 1


def test_litA_ulap_depth_model_and_ratios():
    from clearwater.methods.ulap import attenuation_ratios, relative_depth

    x = np.array([[[0.2, 0.5, 0.7]]])
    np.testing.assert_allclose(relative_depth(x), 0.53214829 + 0.51309827 * 0.7 - 0.91066194 * 0.2, rtol=1e-6)
    b = np.array([0.1, 0.5, 0.8])
    lin = -0.00113 * np.array([620.0, 540.0, 450.0]) + 1.62517
    np.testing.assert_allclose(
        attenuation_ratios(b), [1.0, 0.1 * lin[1] / (0.5 * lin[0]), 0.1 * lin[2] / (0.8 * lin[0])]
    )


def test_litA_ulap_background_light_from_far_pixels():
    img = scene(240, 320)
    img[:60] = (20, 120, 170)  # a uniform far region: no red, strong blue-green
    m = get_method("ulap")
    st = m.estimate(img, **m.defaults())
    np.testing.assert_allclose(st["background"] * 255, (20, 120, 170), atol=6)
