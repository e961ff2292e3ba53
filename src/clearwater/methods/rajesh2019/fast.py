"""The fast path of the three methods: uint8 at full resolution, the dark channel prior
on grids (:mod:`clearwater.ops.grid_dehaze`) behind the thesis' stretch and unsharp
mask, fused per-pixel passes (:mod:`.kernels`). See the package's
docstring for what it computes."""

from __future__ import annotations

import functools
import threading
from typing import Any

import cv2
import numba
import numpy as np

from ...ops import _srgb_polynomials
from ...ops.chromatic_adaptation import matrix_rgb_adaptation
from ...ops.clahe import clahe_lab_continuous
from ...ops.colour_spaces import srgb_to_linear
from ...ops.contrast_stretch import stretch_lut
from ...ops.grid_dehaze import (
    MEAN_GRID,
    FirstPass,
    dehaze_after_first_pass,
    dehazed_grid,
    first_pass_buffers,
    frame_blocks,
    grid_light,
    grids,
    pool_first_pass,
)
from ...ops.unsharp_mask import gaussian_ksize
from . import kernels
from .params import MIN_WHITE
from .white import _white, _white_from_hist

_WORKSPACE = threading.local()


def _buffer(name: str, shape: tuple[int, ...], dtype) -> np.ndarray:
    """A per-thread working buffer, reused from frame to frame while the shape holds
    (fresh pages cost a page fault each: at 1080p, several ms per frame). Never returned
    to the caller."""
    bufs = getattr(_WORKSPACE, "bufs", None)
    if bufs is None:
        bufs = _WORKSPACE.bufs = {}
    buf = bufs.get(name)
    if buf is None or buf.shape != shape or buf.dtype != dtype:
        buf = bufs[name] = np.empty(shape, dtype)
    return buf


#: The grid of the white estimate, in render grids (see :func:`_grid_estimate`).
WHITE_GRID = MEAN_GRID


def _limits_from_hist(hist: np.ndarray, clip_percent: float) -> tuple[np.ndarray, np.ndarray]:
    """The exact order statistics of :func:`stretch_limits` from a (3, 256) histogram."""
    n = int(hist[0].sum())
    k = int(np.floor(n * clip_percent / 100.0))
    lo = np.empty(3)
    hi = np.empty(3)
    for c in range(3):
        cum = np.cumsum(hist[c])
        lo[c] = np.searchsorted(cum, k, side="right") / 255.0
        hi[c] = np.searchsorted(cum, n - 1 - k, side="right") / 255.0
    return lo, hi


def _histogram_limits(frame: np.ndarray, clip_percent: float) -> tuple[np.ndarray, np.ndarray]:
    """The percentile limits of :func:`stretch_limits` (``clip_percent > 0``), exactly, from
    the full-resolution histogram (one fused pass)."""
    h, w = frame.shape[:2]
    hist = np.zeros((max(1, min(h, 16)), 768), np.int64)
    kernels.histogram3(frame.reshape(-1), h, w, hist)
    return _limits_from_hist(hist.sum(axis=0).reshape(3, 256), clip_percent)


@functools.lru_cache(maxsize=16)
def _gaussian_taps(sigma: float) -> np.ndarray:
    """The Gaussian of :func:`~clearwater.ops.unsharp_mask.unsharp_mask` as separable
    float32 taps (OpenCV's ``getGaussianKernel``, the kernel ``GaussianBlur`` uses): with
    ``sepFilter2D`` the 1080p blur takes 4.6 ms instead of 5.6 (``GaussianBlur``'s
    bit-exact 8-bit path), the same to within one level."""
    taps = cv2.getGaussianKernel(gaussian_ksize(sigma), sigma).astype(np.float32)
    taps.flags.writeable = False
    return taps


def _stretch_affine(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 6.1 as ``P = gain I + offset`` on the 0..255 scale, per channel; a channel with
    ``high - low <= 1e-6`` passes unchanged (gain 1, offset 0)."""
    lo = np.asarray(low, dtype=np.float64)
    span = np.asarray(high, dtype=np.float64) - lo
    ok = span > 1e-6
    gain = np.where(ok, 1.0 / np.where(ok, span, 1.0), 1.0)
    return gain, np.where(ok, -255.0 * lo * gain, 0.0)


def _grid_estimate(frame: np.ndarray, p: dict, *, stretch: bool, want_white: bool) -> dict[str, np.ndarray]:
    """Limits, A and (optionally) the white of the stretched frame P, from one read of it.

    Limits (Eq. 6.1): the frame's per-channel extremes, exact (of P itself when
    ``clip_percent > 0``, whose limits need the histogram). One fused pass gives the
    minimum of each channel over the blocks of the dark-channel grid ``s_d`` and the
    sums over the white's blocks (:func:`frame_blocks`). The stretch is monotone per
    channel, so P's block minima are the stretched block minima, exactly, and without
    clipping P's block means are the stretched block means. A: the mean of P's block
    means over the brightest cells of the grid dark channel (the block minima eroded
    over ``kd`` cells; :func:`~clearwater.ops._grid_dark_channel.top_mean_blocks`), the definition
    both paths share (:func:`grid_atmospheric_light`). The white: the estimator on P dehazed on the
    coarse grid (:func:`_grid_transmission`, the grid guided filter on the block means),
    as the render step does for the sharpened frame.

    In two halves: :func:`_estimate_limits` (the reads of the frame and the limits, all
    the render's first pass needs) and :func:`_estimate_grids` (the grid work).
    """
    return _estimate_grids(frame, p, _estimate_limits(frame, p, stretch=stretch), want_white=want_white)


def _estimate_limits(
    frame: np.ndarray, p: dict, *, stretch: bool, blocks: dict | None = None, extremes: tuple | None = None
) -> dict[str, Any]:
    """The first half of :func:`_grid_estimate`: the block statistics of the frame on the
    dark-channel grid and the stretch limits (``low``, ``high``, 0..1, and as the affine
    ``gain``, ``offset`` on 0..255) when ``stretch``; ``pmin`` is P's block minima once
    ``pmin_of_p``, else the frame's. ``blocks`` (:func:`frame_blocks`) and ``extremes``
    (:func:`_frame_limits`): the frame's, when known already."""
    if stretch and p["clip_percent"] > 0.0:
        lo, hi = _histogram_limits(frame, p["clip_percent"])
        lim = frame_blocks(_stretch_u8(frame, lo, hi, _buffer("rgb_a", frame.shape, np.uint8)), p)
        lim["low"], lim["high"] = lo, hi
        return lim
    lim = frame_blocks(frame, p) if blocks is None else blocks
    if stretch:
        lim.update(_frame_limits(frame)[0] if extremes is None else _extreme_limits(*extremes))
        lim["pmin_of_p"] = False  # stretched in the grid half: the values P takes there, exactly
    return lim


def _extreme_limits(lo8: np.ndarray, hi8: np.ndarray) -> dict[str, np.ndarray]:
    """Eq. 6.1's limits from the frame's per-channel extremes (uint8): ``low``, ``high``
    (0..1) and the stretch as ``gain``, ``offset`` (:func:`_stretch_affine`)."""
    lo, hi = lo8 / 255.0, hi8 / 255.0
    gain, offset = _stretch_affine(lo, hi)
    return {"low": lo, "high": hi, "gain": gain, "offset": offset}


def _frame_limits(frame: np.ndarray) -> tuple[dict[str, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Eq. 6.1's limits straight from the frame's extremes (one read, no block
    statistics): ``(limits, (lo8, hi8))``."""
    lo8, hi8 = np.empty(3, np.uint8), np.empty(3, np.uint8)
    flat = np.ascontiguousarray(frame).reshape(-1)
    kernels.channel_extremes(flat, frame.shape[1] * 3, lo8, hi8)
    return _extreme_limits(lo8, hi8), (lo8, hi8)


def _estimate_grids(frame: np.ndarray, p: dict, lim: dict[str, Any], *, want_white: bool) -> dict[str, np.ndarray]:
    """The second half of :func:`_grid_estimate`: A and the white from the block
    statistics of :func:`_estimate_limits` (the grids, and the frame's pixels in the few
    blocks that give A)."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    pmin = lim["pmin"].reshape(ghd, gwd, 3)
    if not lim["pmin_of_p"]:
        pmin = _stretch_u8(pmin, lim["low"], lim["high"])
    stats: dict[str, np.ndarray] = {}
    if "low" in lim:
        stats["low"], stats["high"] = lim["low"], lim["high"]
    atm, eroded = grid_light(frame.shape, p, lim, pmin)
    stats["atmospheric"] = atm
    if want_white:
        # the white is one mean over the frame: a grid WHITE_GRID times coarser than the
        # render's serves it
        j, means = dehazed_grid(frame.shape, p, lim, eroded, atm)
        if p["white"] == "gray-world":  # the mean, already summed in float64 by the kernel
            stats["white"] = np.maximum(srgb_to_linear(means), MIN_WHITE)
        else:
            stats["white"] = _white(j, p)
    return stats


def _fast_dehaze(
    frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool, matrix: np.ndarray | None
) -> np.ndarray:
    """Fast path from the frame to the recovered (and colour-corrected) uint8 image."""
    first = _first_pass(frame, stats, p, stretch=stretch, sharpen=sharpen)
    return dehaze_after_first_pass(frame, first, stats, p, matrix)


def _chain_first_pass(frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool) -> FirstPass:
    """The first pass as a chain (any sigma; or no stretch, or no sharpening): the
    stretched uint8 frame, OpenCV's separable blur, the combine with pooling
    (:func:`~clearwater.ops.grid_dehaze.pool_first_pass`)."""
    src = _stretch_u8(frame, stats["low"], stats["high"], _buffer("rgb_a", frame.shape, np.uint8)) if stretch else frame
    if not sharpen:
        return pool_first_pass(src, p)
    g = _gaussian_taps(float(p["sigma"]))
    blur = cv2.sepFilter2D(
        src, -1, g, g, dst=_buffer("rgb_b", frame.shape, np.uint8), borderType=cv2.BORDER_REFLECT_101
    )
    return pool_first_pass(src, p, blur=blur, amount=p["amount"], threshold=p["threshold"])


def _stretch_u8(frame: np.ndarray, low: np.ndarray, high: np.ndarray, dst: np.ndarray | None = None) -> np.ndarray:
    """Eq. 6.1 on uint8 (saturating, rounded half up) as a per-channel affine map in one
    parallel pass (:func:`~clearwater.methods.rajesh2019.kernels.affine_u8`). A channel with
    ``high - low <= 1e-6`` passes unchanged."""
    gain, offset = _stretch_affine(low, high)
    a = np.ascontiguousarray(frame)
    out = np.empty_like(a) if dst is None else dst
    w = a.shape[1]
    kernels.affine_u8(
        a.reshape(-1),
        out.reshape(-1),
        3 * w,
        np.tile(gain.astype(np.float32), w),
        np.tile(offset.astype(np.float32), w),
    )
    return out


def _first_pass(frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool) -> FirstPass:
    """The render's one pass over the frame before the grid work: the sharpened frame
    and its statistics on the grids."""
    if stretch and sharpen and _fuses(frame, p):
        call, nbands, first = _fused_first_pass(frame, stats, p)
        call(0, nbands)
        return first
    return _chain_first_pass(frame, stats, p, stretch=stretch, sharpen=sharpen)


def _fuses(frame: np.ndarray, p: dict) -> bool:
    """Whether stretch, blur and unsharp combine go as one pass (:func:`_fused_first_pass`):
    the Gaussian has the kernel's 7 taps and the frame is larger than 3 x 3."""
    return _gaussian_taps(float(p["sigma"])).shape[0] == kernels.FUSED_BLUR_TAPS and min(frame.shape[:2]) > 3


def _fused_first_pass(frame: np.ndarray, stats: dict, p: dict, nbands: int = 0, within: bool = False):
    """Stretch, blur and combine in one pass over the frame (P of Eq. 6.1 unrounded, as
    the reference blurs it), pooled onto the grids: ``(call, nbands, outputs)``, where
    ``call(lo, hi)`` works bands ``lo .. hi - 1`` (``nbands`` default: 4 per numba
    thread) and ``outputs`` (a :class:`~clearwater.ops.grid_dehaze.FirstPass`) are
    complete once every band is done.
    ``within``: the limits are the frame's own extremes, so the stretch does not clip
    (the faster form of :func:`~clearwater.methods.rajesh2019.kernels.stretch_sharpen_pool`)."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    graysum, gray2sum, smin = first_pass_buffers(frame, p)
    gain, offset = _stretch_affine(stats["low"], stats["high"])
    dst = np.empty(frame.shape, np.uint8)  # S, then the output over it (the final pass works row by row)
    nbands = min(gh, nbands or 4 * numba.get_num_threads())  # (bands of the coarse grid's rows)
    job = kernels.StretchSharpenPool(
        img=np.ascontiguousarray(frame).reshape(-1),
        dst=dst.reshape(-1),
        h=h,
        w=w,
        s=s_d,
        gh=ghd,
        gw=gwd,
        f=f,
        grow=np.tile(gain.astype(np.float32), w),
        orow=np.tile(offset.astype(np.float32), w),
        taps=_gaussian_taps(float(p["sigma"])).reshape(-1),
        amount=np.float32(p["amount"]),
        threshold=np.float32(p["threshold"]),
        graysum=graysum,
        bmin=smin,
        gray2sum=gray2sum,
        nbands=nbands,
    )

    def call(lo: int, hi: int) -> None:
        kernels.stretch_sharpen_pool(*job, lo, hi, within)

    return call, nbands, FirstPass(dst, graysum, gray2sum, smin, True)


_ENC = _srgb_polynomials.encode_lut()
_DEC8 = srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)


def _fast_balance(out: np.ndarray, clip_percent: float) -> np.ndarray:
    h, w = out.shape[:2]
    hist = np.zeros((max(1, min(h, 8)), 768), np.int64)
    kernels.histogram3(out.reshape(-1), h, w, hist)
    lo, hi = _limits_from_hist(hist.sum(axis=0).reshape(3, 256), clip_percent)
    lut = stretch_lut(lo, hi, channels=3)
    return cv2.LUT(out, np.ascontiguousarray(lut.reshape(1, 256, 3)), dst=out)


def _estimate(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return _grid_estimate(frame, p, stretch=True, want_white=True)


def _render(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    return _finish(frame, _first_pass(frame, stats, p, stretch=True, sharpen=True), stats, p)


def _adaptation(stats: dict, p: dict) -> np.ndarray:
    """The von Kries adaptation from the estimated white, one 3x3 on linear RGB."""
    return matrix_rgb_adaptation(np.maximum(np.asarray(stats["white"], dtype=np.float64), MIN_WHITE), cat=p["cat"])


def _finish(frame: np.ndarray, first: FirstPass, stats: dict, p: dict, m: np.ndarray | None = None) -> np.ndarray:
    """The render after its first pass: dehazing, the adaptation (``m``, else from the
    white), the optional balance."""
    out = dehaze_after_first_pass(frame, first, stats, p, _adaptation(stats, p) if m is None else m)
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out


def _estimate_clahe(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return _grid_estimate(frame, p, stretch=True, want_white=False)


def _render_clahe(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    out = _fast_dehaze(frame, stats, p, stretch=True, sharpen=True, matrix=None)
    res = clahe_lab_continuous(out, clip_limit=p["clip_limit"], tile_grid=(p["tiles"], p["tiles"]))
    return np.clip(np.rint(res * 255.0), 0, 255).astype(np.uint8)


def _estimate_cc(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    h, w = frame.shape[:2]
    hist = np.zeros((max(1, min(h, 8)), 768), np.int64)
    kernels.histogram3(frame.reshape(-1), h, w, hist)
    return {"white": _white_from_hist(hist.sum(axis=0).reshape(3, 256), p)}


def _render_cc(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    m = _adaptation(stats, p)
    h, w = frame.shape[:2]
    out = np.empty_like(frame)
    kernels.colour_matrix_u8(frame.reshape(-1), out.reshape(-1), h, w, m.astype(np.float32).reshape(-1), _DEC8, _ENC)
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out
