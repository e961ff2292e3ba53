"""The fused numba kernels against plain numpy / OpenCV computations of the same thing."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest

from clearwater._threads import get_threads, set_threads
from clearwater.methods.rajesh2019 import kernels
from clearwater.ops import _grid_dark_channel, _grid_guided_filter, _grid_pooling, _grid_recover, _srgb_polynomials
from clearwater.ops.block_pool import block_pool
from clearwater.ops.colour_spaces import linear_to_srgb, srgb_to_linear
from clearwater.ops.unsharp_mask import gaussian_ksize

RNG = np.random.default_rng(21)
H, W, S = 37, 53, 4  # sides that do not divide by the grid factor
GH, GW = -(-H // S), -(-W // S)
F = 3  # the guide's grid: F times coarser (the last coarse cells hold fewer fine ones)
GHC, GWC = -(-GH // F), -(-GW // F)


def _frame(h=H, w=W):
    return cv2.GaussianBlur(RNG.integers(0, 256, (h, w, 3), dtype=np.uint8), (0, 0), 1.5)


def test_histogram3_equals_bincount():
    img = _frame()
    hist = np.zeros((5, 768), np.int64)
    kernels.histogram3(img.reshape(-1), H, W, hist)
    ref = np.concatenate([np.bincount(img[..., c].ravel(), minlength=256) for c in range(3)])
    np.testing.assert_array_equal(hist.sum(0), ref)


def _block_reduce(x3d, fn, s=S):
    gh, gw = -(-x3d.shape[0] // s), -(-x3d.shape[1] // s)
    return np.array(
        [
            [fn(x3d[i * s : (i + 1) * s, j * s : (j + 1) * s].reshape(-1, x3d.shape[2]), axis=0) for j in range(gw)]
            for i in range(gh)
        ]
    )


def test_sharpen_and_pool_matches_unsharp_formula():
    src = _frame()
    k = gaussian_ksize(1.0)
    blur = cv2.GaussianBlur(src, (k, k), 1.0)
    dst = np.empty_like(src)
    graysum = np.empty(GHC * GWC, np.float32)
    gray2sum = np.empty(GHC * GWC, np.float32)
    bmin = np.empty(GH * GW * 3, np.uint8)
    _grid_pooling.sharpen_and_pool(
        src.reshape(-1),
        blur.reshape(-1),
        dst.reshape(-1),
        H,
        W,
        S,
        GH,
        GW,
        F,
        np.float32(0.8),
        np.float32(5.0),
        True,
        graysum,
        bmin,
        gray2sum,
    )
    d = src.astype(np.float64) - blur
    sharp = np.clip(np.rint(src + np.where(np.abs(d) >= 5, 0.8 * d, 0.0)), 0, 255)
    assert np.abs(dst - sharp).max() <= 1  # float32 vs float64 rounding at .5
    assert (dst != sharp).mean() < 0.01
    _assert_block_statistics(dst, graysum, gray2sum, bmin)


def _assert_block_statistics(img, graysum, gray2sum, bmin, s=S, f=F):
    """The grid statistics of the render's first pass, against block reductions of its
    output: the minima on the ``s`` grid, the guide's sums on the ``s f`` one."""
    gh, gw = -(-img.shape[0] // s), -(-img.shape[1] // s)
    ghc, gwc = -(-gh // f), -(-gw // f)
    luma = (img.astype(np.float64) @ [0.299, 0.587, 0.114])[..., None]
    np.testing.assert_allclose(graysum.reshape(ghc, gwc), _block_reduce(luma, np.sum, s * f)[..., 0], rtol=1e-5)
    np.testing.assert_allclose(gray2sum.reshape(ghc, gwc), _block_reduce(luma**2, np.sum, s * f)[..., 0], rtol=1e-5)
    np.testing.assert_array_equal(bmin.reshape(gh, gw, 3), _block_reduce(img, np.min, s))


@pytest.mark.parametrize("within", [False, True])
@pytest.mark.parametrize("s, f", [(1, 3), (2, 4), (3, 4), (4, 1), (4, 3)])
def test_stretch_sharpen_pool_is_the_unsharp_mask_of_the_float_stretch(s, f, within):
    img = _frame()
    if within:  # Eq. 6.1 from the frame's own extremes: nothing clips, the kernel's fast form
        # spans of prime length: no P falls on a half level (float32 and float64 would
        # round such ties apart; a span of 96 gave 2 % of values one level apart)
        lo, span = np.array([20, 35, 50]), np.array([197, 181, 163])
        img = np.clip(img, lo, lo + span).astype(np.uint8)
        img[0, 0], img[-1, -1] = lo, lo + span
        gain = 255.0 / span
        offset = -lo * gain
    else:
        gain = np.array([1.7, 1.2, 2.5])
        offset = np.array([-30.0, 4.0, -80.0])  # clips at both ends in the third channel
    p = np.clip(img * gain + offset, 0, 255)  # Eq. 6.1 on 0..255, not rounded (as the reference)
    taps = cv2.getGaussianKernel(gaussian_ksize(1.0), 1.0).astype(np.float32).reshape(-1)
    assert taps.shape[0] == kernels.FUSED_BLUR_TAPS
    blur = cv2.GaussianBlur(p, (7, 7), 1.0, borderType=cv2.BORDER_REFLECT_101)
    d = p - blur
    sharp = np.clip(np.floor(p + np.where(np.abs(d) >= 5, 0.8 * d, 0.0) + 0.5), 0, 255)  # the kernels round half up
    gh, gw = -(-H // s), -(-W // s)
    ghc, gwc = -(-gh // f), -(-gw // f)
    outs = []
    # bands (of coarse rows) recompute their border rows: any split, the same output; and
    # the bands may be worked in separate calls, in any order (as two threads share them
    # in `process`)
    for nbands, calls in ((1, [(0, 1)]), (3, [(0, 3)]), (ghc, [(0, ghc)]), (5, [(4, 5), (1, 4), (0, 1)])):
        dst = np.empty_like(img)
        graysum = np.full(ghc * gwc, np.nan, np.float32)  # (every cell must be written)
        gray2sum = np.full(ghc * gwc, np.nan, np.float32)
        bmin = np.empty(gh * gw * 3, np.uint8)
        for b0, b1 in calls:
            kernels.stretch_sharpen_pool(
                img.reshape(-1),
                dst.reshape(-1),
                H,
                W,
                s,
                gh,
                gw,
                f,
                np.tile(gain.astype(np.float32), W),
                np.tile(offset.astype(np.float32), W),
                taps,
                np.float32(0.8),
                np.float32(5.0),
                graysum,
                bmin,
                gray2sum,
                nbands,
                b0,
                b1,
                within,
            )
        assert np.abs(dst.astype(int) - sharp).max() <= 1  # float32 against float64 at the rounding and the gate
        assert (dst != sharp).mean() < 0.01
        _assert_block_statistics(dst, graysum, gray2sum, bmin, s, f)
        outs.append(dst)
    for other in outs[1:]:
        np.testing.assert_array_equal(outs[0], other)


def test_sharpen_and_pool_without_sharpening_pools_the_input():
    src = _frame()
    graysum = np.empty(GHC * GWC, np.float32)
    gray2sum = np.empty(GHC * GWC, np.float32)
    bmin = np.empty(GH * GW * 3, np.uint8)
    _grid_pooling.sharpen_and_pool(
        src.reshape(-1),
        src.reshape(-1),
        src.reshape(-1),
        H,
        W,
        S,
        GH,
        GW,
        F,
        np.float32(0.8),
        np.float32(5.0),
        False,
        graysum,
        bmin,
        gray2sum,
    )
    _assert_block_statistics(src, graysum, gray2sum, bmin)


def _block_sums(img, s):
    gh, gw = -(-img.shape[0] // s), -(-img.shape[1] // s)
    pad = np.zeros((gh * s, gw * s, 3))
    pad[: img.shape[0], : img.shape[1]] = img
    return pad.reshape(gh, s, gw, s, 3).sum(axis=(1, 3))


@pytest.mark.parametrize("h, w", [(H, W), (38, 53), (39, 52), (3, 4)])  # last blocks of every size
@pytest.mark.parametrize("s, f", [(1, 3), (1, 5), (2, 8), (3, 8), (4, 2), (16, 1)])
def test_block_min_sums_equal_block_pool(h, w, s, f):
    img = _frame(h, w)
    img[1, 2, 1] = 0  # isolated extremes in one channel only
    img[-1, -1, 2] = 255
    gh, gw = -(-h // s), -(-w // s)
    gh2, gw2 = -(-h // (s * f)), -(-w // (s * f))
    bmin = np.empty(gh * gw * 3, np.uint8)
    wsum = np.empty(gh2 * gw2 * 3, np.float32)
    _grid_pooling.block_min_sums(img.reshape(-1), h, w, s, gw, f, bmin, wsum)
    np.testing.assert_array_equal(bmin.reshape(gh, gw, 3), block_pool(img, factor=s, reduce="min"))
    np.testing.assert_array_equal(wsum.reshape(gh2, gw2, 3), _block_sums(img, s * f))  # integer sums: exact


@pytest.mark.parametrize("s", [1, 2, 3])
def test_top_mean_blocks_is_the_mean_of_the_brightest_cells(s):
    img = _frame(38, 53)
    gh, gw = -(-38 // s), -(-53 // s)
    means = _block_sums(img, s) / (_block_sums(np.ones_like(img), s) * 255.0)
    cases = [
        RNG.permutation(np.arange(gh * gw) % 200).astype(np.uint8),  # values repeat: ties
        np.full(gh * gw, 77, np.uint8),  # every cell tied
        (np.arange(gh * gw) // 70 % 3 * 100).astype(np.uint8),
    ]  # long runs: whole chunks above, others below
    for dark, n in itertools.product(cases, (1, 7, 40, 150, gh * gw)):
        out = np.empty(3)
        _grid_dark_channel.top_mean_blocks(dark, img.reshape(-1), 38, 53, s, n, out)
        order = np.argsort(-dark.astype(int), kind="stable")
        thr = dark[order[n - 1]]
        above, tied = dark > thr, dark == thr
        # the cells above the threshold, and the tied ones with equal weight for the rest
        ref = (means.reshape(-1, 3)[above].sum(0) + means.reshape(-1, 3)[tied].mean(0) * (n - above.sum())) / n
        np.testing.assert_allclose(out, ref, rtol=1e-12)


def test_block_mean_norm_min_is_the_pooled_dark_channel_of_i_over_a():
    img = _frame()
    eroded = cv2.erode(img, np.ones((7, 7), np.uint8))
    atm = np.array([0.8, 0.6, 0.9])
    pooled = np.empty(GH * GW, np.float32)
    _grid_dark_channel.block_mean_norm_min(
        eroded.reshape(-1), (1 / (255 * atm)).astype(np.float32), H, W, S, GH, GW, pooled
    )
    ref = cv2.erode((img / 255.0 / atm).min(axis=2), np.ones((7, 7), np.uint8))  # dark(I / A)
    np.testing.assert_allclose(pooled.reshape(GH, GW), block_pool(ref, factor=S, reduce="mean"), rtol=1e-5)


def _grid_args(a, b):
    ry0, ry1, rwy = _grid_recover.grid_axis(H, S, GH)
    cx0, cx1, cwx = _grid_recover.grid_axis(W, S, GW)
    return (a.astype(np.float32).reshape(-1), b.astype(np.float32).reshape(-1), ry0, ry1, rwy, cx0, cx1, cwx)


def test_recovery_kernels_match_formula_with_constant_coefficients():
    src = _frame()
    atm = np.array([0.8, 0.75, 0.85], np.float32)
    a = np.full((GH, GW), 0.5)
    b = np.full((GH, GW), 0.2)
    gray = src.astype(np.float64) @ [0.299, 0.587, 0.114] / 255
    t = np.maximum(0.5 * gray + 0.2, 0.1)
    j = np.clip((src / 255.0 - atm) / t[..., None] + atm, 0, 1)
    out = np.empty_like(src)
    _grid_recover.recover_u8(src.reshape(-1), out.reshape(-1), H, W, GW, *_grid_args(a, b), atm, np.float32(0.1))
    assert np.abs(out.astype(int) - np.rint(j * 255)).max() <= 1
    m = np.array([[1.1, -0.05, -0.05], [0.0, 0.9, 0.1], [0.02, 0.03, 0.95]])
    pdec, penc = _srgb_polynomials.curve_polynomials()
    _grid_recover.recover_and_colour(
        src.reshape(-1),
        out.reshape(-1),
        H,
        W,
        GW,
        *_grid_args(a, b),
        atm,
        np.float32(0.1),
        m.astype(np.float32).reshape(-1),
        pdec,
        penc,
    )
    ref = np.rint(255 * linear_to_srgb(np.clip(srgb_to_linear(j) @ m.T, 0, 1)))
    assert np.abs(out.astype(int) - ref).max() <= 1
    # the render writes the output over S: in place, the same values
    inplace = src.copy()
    _grid_recover.recover_and_colour(
        inplace.reshape(-1),
        inplace.reshape(-1),
        H,
        W,
        GW,
        *_grid_args(a, b),
        atm,
        np.float32(0.1),
        m.astype(np.float32).reshape(-1),
        pdec,
        penc,
    )
    np.testing.assert_array_equal(inplace, out)
    _grid_recover.recover_u8(src.reshape(-1), out.reshape(-1), H, W, GW, *_grid_args(a, b), atm, np.float32(0.1))
    inplace = src.copy()
    _grid_recover.recover_u8(
        inplace.reshape(-1), inplace.reshape(-1), H, W, GW, *_grid_args(a, b), atm, np.float32(0.1)
    )
    np.testing.assert_array_equal(inplace, out)


def test_grid_axis_interpolates_between_block_centres():
    i0, i1, wt = _grid_recover.grid_axis(16, 4, 4)
    pos = i0 + wt * (i1.astype(int) - i0)
    centres = np.arange(16) - 1.5
    np.testing.assert_allclose(pos[2:14], np.clip(centres / 4, 0, 3)[2:14], atol=1e-6)
    assert i0[0] == 0 and wt[0] == 0 and i1[-1] == 3


def test_curve_polynomials_error_bound():
    pdec, penc = _srgb_polynomials.curve_polynomials()
    v = np.linspace(0.04045, 1, 5001)
    assert np.abs(np.polynomial.polynomial.polyval(v, pdec.astype(np.float64)) - srgb_to_linear(v)).max() * 255 < 0.01
    x = np.linspace(0.0031308, 1, 5001)
    q = np.sqrt(x)
    enc = np.where(
        q > _srgb_polynomials.ENCODE_SPLIT,
        np.polynomial.polynomial.polyval(q, penc[1].astype(np.float64)),
        np.polynomial.polynomial.polyval(q, penc[0].astype(np.float64)),
    )
    assert np.abs(enc - linear_to_srgb(x)).max() * 255 < 0.01
    # the pieces meet: no step in the curve at the split
    at = np.float64(_srgb_polynomials.ENCODE_SPLIT)
    assert (
        abs(
            np.polynomial.polynomial.polyval(at, penc[0].astype(np.float64))
            - np.polynomial.polynomial.polyval(at, penc[1].astype(np.float64))
        )
        * 255
        < 0.01
    )


def test_set_threads_sets_both_pools_and_validates():
    before = get_threads()
    try:
        assert set_threads(1) == 1
        assert get_threads() == (1, 1)
    finally:
        set_threads(before[1])
    with pytest.raises(ValueError, match="threads must be a non-negative integer"):
        set_threads(-1)


def test_grid_recover_equals_numpy_and_means():
    p = RNG.random((50, 3)).astype(np.float32)
    a = RNG.random(50).astype(np.float32)
    b = (RNG.random(50) * 0.3).astype(np.float32)
    g = RNG.random(50).astype(np.float32)
    atm = np.array([0.8, 0.7, 0.9], np.float32)
    out = np.empty((50, 3), np.float32)
    means = np.empty(3)
    _grid_recover.grid_recover(p.reshape(-1), a, b, g, atm, np.float32(0.1), out.reshape(-1), means)
    t = np.maximum(a.astype(float) * g + b, 0.1)[:, None]
    ref = np.clip((p - atm.astype(float)) / t + atm, 0, 1)
    np.testing.assert_allclose(out, ref, atol=1e-5)
    np.testing.assert_allclose(means, ref.mean(0), atol=1e-5)


def test_guide_means_are_sums_over_counts():
    n = 37
    graysum = RNG.uniform(0, 16 * 255, n).astype(np.float32)
    gray2sum = RNG.uniform(0, 16 * 255**2, n).astype(np.float32)
    counts = RNG.uniform(1, 64, n).astype(np.float32) * 255
    gray = np.empty(n, np.float32)
    gray2 = np.empty(n, np.float32)
    _grid_guided_filter.guide_means(graysum, gray2sum, counts, gray, gray2)
    np.testing.assert_allclose(gray, graysum / counts.astype(np.float64), rtol=1e-6)
    np.testing.assert_allclose(gray2, gray2sum / counts.astype(np.float64) / 255, rtol=1e-6)


def test_channel_extremes_are_the_per_channel_min_and_max():
    img = _frame(38, 53)
    img[5, 7, 1], img[37, 52, 2], img[0, 0, 0] = 3, 251, 250  # isolated extremes in single channels
    lo, hi = np.empty(3, np.uint8), np.empty(3, np.uint8)
    kernels.channel_extremes(img.reshape(-1), 53 * 3, lo, hi)
    np.testing.assert_array_equal(lo, img.reshape(-1, 3).min(0))
    np.testing.assert_array_equal(hi, img.reshape(-1, 3).max(0))


def test_named_kernel_arguments_are_the_kernels_parameters_in_order():
    # the kernels take flat positional arguments; the named tuples built for them are
    # splatted (kernel(*job, ...)), so a field out of order would pass one array for another
    import inspect

    def params(kernel) -> tuple[str, ...]:
        return tuple(inspect.signature(kernel.py_func).parameters)

    assert kernels.StretchSharpenPool._fields == params(kernels.stretch_sharpen_pool)[:-3]
    assert params(kernels.stretch_sharpen_pool)[-3:] == ("band_lo", "band_hi", "within")
    assert _grid_recover.RecoverRows._fields == params(_grid_recover.recover_u8)
    assert params(_grid_recover.recover_and_colour) == _grid_recover.RecoverRows._fields + ("mat", "pdec", "penc")
