"""The thesis pipeline (V. Rajesh, "Image Enhancement for Underwater Mining
Applications", MSc thesis, ISEP / LSA, 2019) and its parts.

``rajesh2019``
    contrast stretch (Eq. 6.1) -> unsharp mask -> dark channel prior dehazing with a
    guided-filter transmission -> von Kries adaptation in LMS (Eq. 6.2) -> optional
    simple colour balance.
``rajesh2019-clahe``
    the same, with CLAHE on L* of L*a*b* as the colour correction instead (CLAHE with a
    continuous transfer function, :func:`~clearwater.ops.clahe.clahe_lab_continuous`,
    in both paths; its fast path is fast up to the CLAHE, which runs in numpy).
``colour-correction``
    the thesis' real-time step alone: von Kries adaptation in LMS (+ optional balance).

Global statistics (what a stream smooths): the per-channel stretch limits, the
atmospheric light A and the white of the adaptation. They are defined on the
*stretched* frame, before sharpening: A from its dark channel, the white from its
dehazed version (sharpening is local and leaves both global colours alone, and this
lets the fast path estimate them from a small grid without sharpening twice).

The white (the thesis does not say which it adapts from): gray world by default,
the mean of the dehazed frame's sRGB values (Buchsbaum 1980), decoded to linear light. It is robust to the
lamp hot spots of a robot's own lights, which make white patch and high percentiles
pick the lamp colour. ``white-patch``, ``percentile`` and ``shades-of-gray`` are
options. The adaptation keeps the luminance of the estimated white and maps its
chromaticity to D65 (:func:`~clearwater.ops.chromatic_adaptation.matrix_rgb_adaptation`).

A is taken on the dark-channel grid in both paths (:func:`grid_atmospheric_light`): the
brightest ``top_fraction`` of the dark channel of the frame min-pooled onto blocks of
``s_d`` pixels (:func:`dark_grid_factor`), the mean of those blocks' colours. A
full-resolution A cost the fast path four reads of the frame; on the grid it comes
from the one read that also gives the limits.

Two paths compute the same method:

- ``reference``: float64 at full resolution (A on the grid, as defined above), plain
  numpy/OpenCV calls of :mod:`clearwater.ops`;
- ``estimate`` + ``render``: the fast path. uint8 at full resolution; the dark
  channel on the ``s_d`` grid, the transmission and guided-filter coefficients on the
  coarser grid ``s`` (MIN-pooled dark channel, area-pooled to ``s``; fast guided
  filter, He and Sun 2015, with the guide's variance inside each cell kept); the colour
  chain sRGB -> linear -> XYZ -> LMS -> adaptation -> XYZ -> linear -> sRGB folded
  into one 3x3 on linear light, applied with the recovery in one fused pass
  (:mod:`clearwater.ops._fused`). Tested to >= 40 dB PSNR against ``reference``.
"""

from __future__ import annotations

import functools
import itertools
import threading
from typing import Any, Callable, NamedTuple

import cv2
import numba
import numpy as np

from .._threads import helper_pool
from ..ops import _fused
from ..ops.block_pool import block_pool
from ..ops.chromatic_adaptation import CATS, matrix_rgb_adaptation
from ..ops.clahe import clahe_lab_continuous, matlab_clip_limit
from ..ops.colour_balance import colour_balance
from ..ops.colour_spaces import linear_to_srgb, srgb_to_linear
from ..ops.contrast_stretch import contrast_stretch, stretch_limits, stretch_lut
from ..ops.dark_channel import LUMA, atmospheric_light, dark_channel, recover, transmission
from ..ops.guided_filter import guided_filter
from ..ops.unsharp_mask import gaussian_ksize, unsharp_mask
from ..ops.white_estimate import WHITE_METHODS, estimate_white
from .registry import Method, Param

__all__ = ["METHODS", "dark_grid_factor", "grid_atmospheric_light", "grid_factor", "grid_patch"]

CITATION = (
    "V. Rajesh, 'Image Enhancement for Underwater Mining Applications', MSc thesis, ISEP/LSA, 2019; "
    "K. He, J. Sun, X. Tang, 'Single image haze removal using dark channel prior', TPAMI 2011; "
    "K. He, J. Sun, X. Tang, 'Guided image filtering', TPAMI 2013; K. He, J. Sun, 'Fast guided filter', 2015"
)

#: Smallest atmospheric light and white used (0..1): keeps divisions finite on black frames.
MIN_LIGHT = 1.0 / 255.0
MIN_WHITE = 1e-4
#: MATLAB adapthisteq ClipLimit of the thesis' CLAHE step (Rajesh 2019 Sec. 6), and
#: the same on OpenCV's scale (:func:`~clearwater.ops.clahe.matlab_clip_limit`): 136.15.
#: That is almost plain AHE: the transfer function's slope reaches 136, so noise and
#: any difference of its input are multiplied by up to 136. The method's default is
#: OpenCV's customary 2.0; ``--set clip_limit=136.15`` gives the thesis' value.
THESIS_CLAHE_CLIP = 0.53
THESIS_CLAHE_CLIP_OPENCV = matlab_clip_limit(THESIS_CLAHE_CLIP)

# --------------------------------------------------------------------------- params

P_STRETCH = (
    Param("clip_percent", 0.0, "percent of pixels saturated at each end by the stretch (0 = Eq. 6.1 min/max)", float, 0.0, 49.0),
)
P_SHARPEN = (
    Param("sigma", 1.0, "unsharp mask: Gaussian sigma in pixels", float, 0.3, 10.0),
    Param("amount", 0.8, "unsharp mask: detail gain", float, 0.0, 5.0),
    Param("threshold", 5.0, "unsharp mask: minimum |I - blur| sharpened, 0..255 scale", float, 0.0, 255.0),
)
P_DCP = (
    Param("patch", 15, "dark channel patch side in pixels", int, 1, 101),
    Param("omega", 0.95, "fraction of the haze removed (He et al. keep 1 - omega): t = 1 - omega * dark(I/A)", float, 0.0, 1.0),
    Param("t0", 0.1, "lower bound of the transmission", float, 0.01, 1.0),
    Param("radius", 60, "guided filter radius in pixels", int, 1, 500),
    Param("eps", 1e-4, "guided filter regularisation (0..1 guide)", float, 1e-8, 1.0),
    Param("top_fraction", 0.001, "fraction of the brightest dark-channel pixels that give A", float, 1e-5, 0.1),
    Param("grid", 0, "DCP grid factor s (0 = auto, H // 128 clipped to 1..8): A on the grid in both paths, the fast transmission too", int, 0, 16),
)
P_WHITE = (
    Param("white", "gray-world", "white estimate the adaptation starts from", str, choices=WHITE_METHODS),
    Param("white_percentile", 99.0, "percentile for white=percentile", float, 50.0, 100.0),
    Param("cat", "rajesh2019", "cone space of the von Kries step", str, choices=CATS),
)
P_BALANCE = (
    Param("balance", False, "apply the simple colour balance last", bool),
    Param("balance_clip", 0.5, "simple colour balance: percent saturated at each end", float, 0.0, 49.0),
)
P_CLAHE = (
    Param("clip_limit", 2.0, "CLAHE clip limit, OpenCV scale (the thesis' MATLAB 0.53 is 136.15)", float, 0.01, 1000.0),
    Param("tiles", 8, "CLAHE tile grid (tiles x tiles)", int, 1, 64),
)

# --------------------------------------------------------------------------- helpers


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


def grid_factor(height: int, grid: int = 0) -> int:
    """The DCP grid factor: ``grid`` if given, else ``H // 128`` clipped to 1..12 (8 at
    1080p, 12 at 4K, 5 at 720p, 3 at the thesis' 600x400). It was ``H // 256`` (1..8):
    with the guide's variance inside each cell kept (:func:`_fast_dehaze`) the coarser
    grid stays at 46.2 dB or more from the reference on 39 real images from every
    dataset folder (1080p colour charts: the same as grid 4; ``benchmarks/
    bench_fast_vs_reference.py``) and takes 3 ms less at 1080p."""
    return int(grid) if grid > 0 else max(1, min(12, int(height) // 128))


def grid_patch(patch: int, s: int) -> int:
    """The odd patch on the grid whose span ``k * s`` is nearest to ``patch`` pixels."""
    best = 1
    for k in range(1, patch + 2, 2):
        if abs(k * s - patch) < abs(best * s - patch):
            best = k
    return best


#: The grid of the white estimate, in render grids (see :func:`_grid_estimate`).
WHITE_GRID = 2


def dark_grid_factor(s: int) -> int:
    """The finer grid of the dark channel inside the guided-filter grid ``s``: 3 for a
    multiple of 3 from 9 (5 cells of 3 px: He's 15 px patch exactly), else 2 for an
    even ``s >= 4`` (7 cells of 2 px), else 1 (full resolution). The dark channel is
    MIN-pooled onto it, eroded there (:func:`grid_patch`), and
    area-pooled by ``f = s / s_d`` onto the coarse grid: min-pooling straight onto the
    coarse grid biased the transmission low (a 12 px square aligned to 4 px blocks for
    He's centred 15 px one) and lost 5 dB against the reference on lamp-lit frames.
    (``s / 2`` before: at grid 8 that is the same 12 px square on 4 px blocks; on 4K
    frames upscaled from real ones, 34-37 dB; now 43-49 at the automatic grid 12.)"""
    if s % 3 == 0 and s >= 9:
        return 3
    return 2 if s % 2 == 0 and s >= 4 else 1


def _white(encoded: np.ndarray, p: dict) -> np.ndarray:
    """The white in linear light: the estimator on the sRGB-encoded pixels, then decoded."""
    w = estimate_white(encoded, method=p["white"], percentile=p["white_percentile"])
    return np.maximum(srgb_to_linear(w), MIN_WHITE)


def _grid_geometry(h: int, w: int, s: int) -> tuple[int, int]:
    return -(-h // s), -(-w // s)


def _erode(x: np.ndarray, k: int, dst: np.ndarray | None = None) -> np.ndarray:
    if k == 1:
        return x
    return cv2.erode(x, np.ones((k, k), np.uint8), dst=dst) if dst is not None else cv2.erode(x, np.ones((k, k), np.uint8))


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
    _fused.histogram3(frame.reshape(-1), h, w, hist)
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


@functools.lru_cache(maxsize=16)
def _block_counts(h: int, w: int, s: int) -> np.ndarray:
    """Pixels per block, times 255 (the divisor of block means on the 0..1 scale), (gh, gw, 1)
    float32. A function of the frame geometry only: cached, read-only."""
    gh, gw = _grid_geometry(h, w, s)
    rows = np.minimum(np.arange(gh) * s + s, h) - np.arange(gh) * s
    cols = np.minimum(np.arange(gw) * s + s, w) - np.arange(gw) * s
    out = (rows[:, None] * cols[None, :] * 255.0).astype(np.float32)[..., None]
    out.flags.writeable = False
    return out


@functools.lru_cache(maxsize=16)
def _grid_taps(h: int, w: int, s: int) -> tuple[np.ndarray, ...]:
    """The bilinear taps of :func:`~clearwater.ops._fused.grid_axis` for rows and columns
    (a function of the frame geometry only: cached, read-only)."""
    gh, gw = _grid_geometry(h, w, s)
    taps = _fused.grid_axis(h, s, gh) + _fused.grid_axis(w, s, gw)
    for t in taps:
        t.flags.writeable = False
    return taps


def _stretch_affine(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 6.1 as ``P = gain I + offset`` on the 0..255 scale, per channel; a channel with
    ``high - low <= 1e-6`` passes unchanged (gain 1, offset 0)."""
    lo = np.asarray(low, dtype=np.float64)
    span = np.asarray(high, dtype=np.float64) - lo
    ok = span > 1e-6
    gain = np.where(ok, 1.0 / np.where(ok, span, 1.0), 1.0)
    return gain, np.where(ok, -255.0 * lo * gain, 0.0)


def _grid_transmission(fmin: np.ndarray, atm: np.ndarray, kd: int, f: int, gw: int, omega: float, g0: int, g1: int) -> np.ndarray:
    """``1 - omega * dark(I / A)`` on coarse rows ``g0 .. g1 - 1`` of the (gh, gw) grid
    from the min-pooled fine grid ``fmin`` (uint8, (ghd, gwd, 3)): the per-channel
    erosion over ``kd`` fine cells, ``min_c E_c / A_c``, area-pooled over ``f x f`` fine
    cells (erosion commutes with positive scaling and the channel minimum). The fine rows
    are eroded with the ``kd // 2`` rows beyond them that the erosion reads: the values
    of the whole grid's."""
    ghd = fmin.shape[0]
    a, b = g0 * f, min(g1 * f, ghd)  # the fine rows pooled
    d0, d1 = max(0, a - kd // 2), min(ghd, b + kd // 2)
    eroded = _erode(np.ascontiguousarray(fmin[d0:d1]), kd)[a - d0 : b - d0]
    return _pooled_transmission(eroded, atm, f, g1 - g0, gw, omega)


def _pooled_transmission(eroded: np.ndarray, atm: np.ndarray, f: int, gh: int, gw: int, omega: float) -> np.ndarray:
    """The second half of :func:`_grid_transmission`, from the eroded fine grid (the
    half that needs A)."""
    ghd, gwd = eroded.shape[:2]
    pooled = np.empty(gh * gw, np.float32)
    inv_a = (1.0 / (255.0 * np.asarray(atm, dtype=np.float64))).astype(np.float32)
    _fused.block_mean_norm_min(eroded.reshape(-1), inv_a, ghd, gwd, f, gh, gw, pooled)
    return np.float32(1.0) - np.float32(omega) * pooled.reshape(gh, gw)


def _grids(h: int, w: int, p: dict) -> tuple[int, int, int, int, int, int, int, int]:
    """``(s, gh, gw, s_d, ghd, gwd, kd, f)``: the guided-filter grid, the dark-channel
    grid, the patch in dark-grid cells and the pooling factor between the two grids."""
    s = grid_factor(h, p.get("grid", 0))
    s_d = dark_grid_factor(s)
    gh, gw = _grid_geometry(h, w, s)
    ghd, gwd = _grid_geometry(h, w, s_d)
    return s, gh, gw, s_d, ghd, gwd, grid_patch(int(p["patch"]), s_d), s // s_d


def _grid_estimate(frame: np.ndarray, p: dict, *, stretch: bool, want_white: bool) -> dict[str, np.ndarray]:
    """Limits, A and (optionally) the white of the stretched frame P, from one read of it.

    Limits (Eq. 6.1): the frame's per-channel extremes, exact (of P itself when
    ``clip_percent > 0``, whose limits need the histogram). One fused pass gives the
    minimum of each channel over the blocks of the dark-channel grid ``s_d`` and the
    sums over the white's blocks (:func:`_frame_blocks`). The stretch is monotone per
    channel, so P's block minima are the stretched block minima, exactly, and without
    clipping P's block means are the stretched block means. A: the mean of P's block
    means over the brightest cells of the grid dark channel (the block minima eroded
    over ``kd`` cells; :func:`~clearwater.ops._fused.top_mean_blocks`), the definition
    both paths share (:func:`grid_atmospheric_light`). The white: the estimator on P dehazed on the
    coarse grid (:func:`_grid_transmission`, the grid guided filter on the block means),
    as the render step does for the sharpened frame.

    In two halves: :func:`_estimate_limits` (the reads of the frame and the limits, all
    the render's first pass needs) and :func:`_estimate_grids` (the grid work).
    """
    return _estimate_grids(frame, p, _estimate_limits(frame, p, stretch=stretch), want_white=want_white)


def _estimate_limits(frame: np.ndarray, p: dict, *, stretch: bool, blocks: dict | None = None,
                     extremes: tuple | None = None) -> dict[str, Any]:
    """The first half of :func:`_grid_estimate`: the block statistics of the frame on the
    dark-channel grid and the stretch limits (``low``, ``high``, 0..1, and as the affine
    ``gain``, ``offset`` on 0..255) when ``stretch``; ``pmin`` is P's block minima once
    ``pmin_of_p``, else the frame's. ``blocks`` (:func:`_frame_blocks`) and ``extremes``
    (:func:`_frame_limits`): the frame's, when known already."""
    if stretch and p["clip_percent"] > 0.0:
        lo, hi = _histogram_limits(frame, p["clip_percent"])
        lim = _frame_blocks(_stretch_u8(frame, lo, hi, _buffer("rgb_a", frame.shape, np.uint8)), p)
        lim["low"], lim["high"] = lo, hi
        return lim
    lim = _frame_blocks(frame, p) if blocks is None else blocks
    if stretch:
        lim.update(_frame_limits(frame)[0] if extremes is None else _extreme_limits(*extremes))
        lim["pmin_of_p"] = False  # stretched in the grid half: the values P takes there, exactly
    return lim


def _frame_blocks(frame: np.ndarray, p: dict) -> dict[str, Any]:
    """The statistics of the grid estimate in one read of ``frame``
    (:func:`~clearwater.ops._fused.block_min_sums`): the per-channel block minima on the
    dark-channel grid (``pmin``) and the block sums on the white's grid (``wsum``), as
    the statistics of an unstretched frame (gain 1, offset 0); ``image``, the frame
    itself, gives A's block means (:func:`~clearwater.ops._fused.top_mean_blocks`): it
    may be a working buffer (:func:`_buffer`), read by :func:`_estimate_grids` of the
    same frame only."""
    h, w = frame.shape[:2]
    s, s_d, ghd, gwd = (_grids(h, w, p)[i] for i in (0, 3, 4, 5))
    ghw, gww = _grid_geometry(h, w, s * WHITE_GRID)
    img = np.ascontiguousarray(frame).reshape(-1)
    bmin = np.empty(ghd * gwd * 3, np.uint8)
    wsum = np.empty(ghw * gww * 3, np.float32)
    _fused.block_min_sums(img, h, w, s_d, gwd, s * WHITE_GRID // s_d, bmin, wsum)
    return {"gain": np.ones(3), "offset": np.zeros(3), "pmin": bmin, "wsum": wsum, "image": img, "pmin_of_p": True}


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
    _fused.channel_extremes(flat, frame.shape[1] * 3, lo8, hi8)
    return _extreme_limits(lo8, hi8), (lo8, hi8)


def _estimate_grids(frame: np.ndarray, p: dict, lim: dict[str, Any], *, want_white: bool) -> dict[str, np.ndarray]:
    """The second half of :func:`_grid_estimate`: A and the white from the block
    statistics of :func:`_estimate_limits` (the grids, and the frame's pixels in the few
    blocks that give A)."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = _grids(h, w, p)
    pmin = lim["pmin"].reshape(ghd, gwd, 3)
    if not lim["pmin_of_p"]:
        pmin = _stretch_u8(pmin, lim["low"], lim["high"])
    gain, offset = lim["gain"], lim["offset"]
    stats: dict[str, np.ndarray] = {}
    if "low" in lim:
        stats["low"], stats["high"] = lim["low"], lim["high"]
    # one per-channel erosion serves A and the white: the grid dark channel is its
    # channel minimum (erosion commutes with the minimum over the channels)
    eroded = _erode(np.ascontiguousarray(pmin), kd)
    dark = np.empty(ghd * gwd, np.uint8)
    _fused.channel_min(eroded.reshape(-1), dark)
    n = max(1, int(ghd * gwd * float(p["top_fraction"])))
    mean_i = np.empty(3)  # the mean block means over the brightest cells of the grid dark channel
    _fused.top_mean_blocks(dark, lim["image"], h, w, s_d, n, mean_i)
    atm = np.maximum(np.clip(mean_i * gain + offset / 255.0, 0.0, 1.0), MIN_LIGHT)  # P's, 0..1
    stats["atmospheric"] = atm
    if want_white:
        # the white is one mean over the frame: a grid WHITE_GRID times coarser than the
        # render's serves it (a quarter of the cells for the guided filter)
        sw = s * WHITE_GRID
        gh, gw = _grid_geometry(h, w, sw)
        pmean = np.empty((gh, gw, 3), np.float32)
        gray = np.empty((gh, gw), np.float32)
        _fused.grid_means(lim["wsum"], _block_counts(h, w, sw).reshape(-1), gain.astype(np.float32),
                          (offset / 255.0).astype(np.float32), pmean.reshape(-1), gray.reshape(-1))
        t = _pooled_transmission(eroded, atm, sw // s_d, gh, gw, p["omega"])
        a, b = _grid_guided_coefficients(gray, t, max(1, round(p["radius"] / sw)), p["eps"])
        j = np.empty((gh * gw, 3), np.float32)
        means = np.empty(3)
        _fused.grid_recover(
            np.ascontiguousarray(pmean, np.float32).reshape(-1), np.ascontiguousarray(a, np.float32).reshape(-1),
            np.ascontiguousarray(b, np.float32).reshape(-1), gray.reshape(-1), atm.astype(np.float32),
            np.float32(p["t0"]), j.reshape(-1), means,
        )
        if p["white"] == "gray-world":  # the mean, already summed in float64 by the kernel
            stats["white"] = np.maximum(srgb_to_linear(means), MIN_WHITE)
        else:
            stats["white"] = _white(j, p)
    return stats


def _grid_guided_coefficients(gray: np.ndarray, t: np.ndarray, radius: int, eps: float,
                               gray2: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_guided_rows` over the whole (small) grid, its kernels on one thread (2
    threads: the white's 68 x 120 grid at 1080p, 0.18 ms split over both, 0.10 like
    this). ``gray2``: the mean of the squared guide over each cell (default ``gray**2``,
    a guide without structure finer than the grid)."""
    if gray2 is None:
        gray2 = np.square(gray, dtype=np.float32)
    return _one_thread(_guided_rows, gray, gray2, t, int(radius), eps)


def _one_thread(fn, *args):
    """``fn(*args)`` with numba's kernels on one thread (the thread count is per thread;
    two halves at once each take one core)."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return fn(*args)
    finally:
        numba.set_num_threads(n)


def _guided_rows(gray: np.ndarray, gray2: np.ndarray, t: np.ndarray, radius: int, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`~clearwater.ops.guided_filter.guided_filter_coefficients` on the float32
    grid with two OpenCV box filters (4 and 2 channels) instead of six, the arithmetic
    in two small kernels: the same window means (clipped windows, He's
    ``boxfilter(.)/N``), equal up to float32 rounding."""
    from ..ops.guided_filter import _window_counts

    gh, gw = gray.shape
    r = int(radius)
    k = (2 * r + 1, 2 * r + 1)
    counts = _window_counts(gh, gw, r, np.dtype(np.float32).str).reshape(-1)
    stack = np.empty((gh, gw, 4), np.float32)
    _fused.gf_stack(np.ascontiguousarray(gray, np.float32).reshape(-1), np.ascontiguousarray(gray2, np.float32).reshape(-1),
                    np.ascontiguousarray(t, np.float32).reshape(-1), stack.reshape(-1))
    sums = cv2.boxFilter(stack, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    ab = np.empty((gh, gw, 2), np.float32)
    _fused.gf_coefficients(sums.reshape(-1), counts, np.float32(eps), ab.reshape(-1))
    sums2 = cv2.boxFilter(ab, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    mean_a = np.empty(gh * gw, np.float32)
    mean_b = np.empty(gh * gw, np.float32)
    _fused.gf_means(sums2.reshape(-1), counts, mean_a, mean_b)
    return mean_a.reshape(gh, gw), mean_b.reshape(gh, gw)


def _stretch_u8(frame: np.ndarray, low: np.ndarray, high: np.ndarray, dst: np.ndarray | None = None) -> np.ndarray:
    """Eq. 6.1 on uint8 (saturating, rounded half up) as a per-channel affine map in one
    parallel pass (:func:`~clearwater.ops._fused.affine_u8`). A channel with
    ``high - low <= 1e-6`` passes unchanged."""
    gain, offset = _stretch_affine(low, high)
    a = np.ascontiguousarray(frame)
    out = np.empty_like(a) if dst is None else dst
    w = a.shape[1]
    _fused.affine_u8(a.reshape(-1), out.reshape(-1), 3 * w, np.tile(gain.astype(np.float32), w),
                     np.tile(offset.astype(np.float32), w))
    return out


def _fast_dehaze(frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool, matrix: np.ndarray | None) -> np.ndarray:
    """Fast path from the frame to the recovered (and colour-corrected) uint8 image."""
    return _dehaze_rest(frame, _first_pass(frame, stats, p, stretch=stretch, sharpen=sharpen), stats, p, matrix)


def _first_pass(frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool) -> tuple[np.ndarray, ...]:
    """The render's one pass over the frame before the grid work: ``(S, graysum,
    gray2sum, smin, fresh)``, the sharpened frame and its statistics on the grids;
    ``fresh``: S is a new array of this call's own (the final pass then writes the
    output over it)."""
    if stretch and sharpen and _fuses(frame, p):
        call, nbands, first = _fused_first_pass(frame, stats, p)
        call(0, nbands)
        return first
    return _chain_first_pass(frame, stats, p, stretch=stretch, sharpen=sharpen)


def _fuses(frame: np.ndarray, p: dict) -> bool:
    """Whether stretch, blur and unsharp combine go as one pass (:func:`_fused_first_pass`):
    the Gaussian has the kernel's 7 taps and the frame is larger than 3 x 3."""
    return _gaussian_taps(float(p["sigma"])).shape[0] == _fused.FUSED_BLUR_TAPS and min(frame.shape[:2]) > 3


def _first_pass_buffers(frame: np.ndarray, p: dict) -> tuple[np.ndarray, ...]:
    """``(graysum, gray2sum, smin)``: the guide's sums on the guided-filter grid, the
    minima on the dark grid."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd = _grids(h, w, p)[:6]
    return np.empty(gh * gw, np.float32), np.empty(gh * gw, np.float32), np.empty(ghd * gwd * 3, np.uint8)


def _fused_first_pass(frame: np.ndarray, stats: dict, p: dict, nbands: int = 0, within: bool = False):
    """Stretch, blur and combine in one pass over the frame (P of Eq. 6.1 unrounded, as
    the reference blurs it), pooled onto the grids: ``(call, nbands, outputs)``, where
    ``call(lo, hi)`` works bands ``lo .. hi - 1`` (``nbands`` default: 4 per numba
    thread) and ``outputs`` = ``(S, graysum, gray2sum, smin, True)`` once every band is
    done (:func:`_first_pass`, :func:`_first_pass_buffers`).
    ``within``: the limits are the frame's own extremes, so the stretch does not clip
    (the faster form of :func:`~clearwater.ops._fused.stretch_sharpen_pool`)."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = _grids(h, w, p)
    graysum, gray2sum, smin = _first_pass_buffers(frame, p)
    gain, offset = _stretch_affine(stats["low"], stats["high"])
    dst = np.empty(frame.shape, np.uint8)  # S, then the output over it (the final pass works row by row)
    nbands = min(gh, nbands or 4 * numba.get_num_threads())  # (bands of the coarse grid's rows)
    args = (np.ascontiguousarray(frame).reshape(-1), dst.reshape(-1), h, w, s_d, ghd, gwd, f,
            np.tile(gain.astype(np.float32), w), np.tile(offset.astype(np.float32), w), _gaussian_taps(float(p["sigma"])).reshape(-1),
            np.float32(p["amount"]), np.float32(p["threshold"]), graysum, smin, gray2sum, nbands)

    def call(lo: int, hi: int) -> None:
        _fused.stretch_sharpen_pool(*args, lo, hi, within)

    return call, nbands, (dst, graysum, gray2sum, smin, True)


def _chain_first_pass(frame: np.ndarray, stats: dict, p: dict, *, stretch: bool, sharpen: bool) -> tuple[np.ndarray, ...]:
    """The first pass as a chain (any sigma; or no stretch, or no sharpening): the
    stretched uint8 frame, OpenCV's separable blur, the combine with pooling."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = _grids(h, w, p)
    graysum, gray2sum, smin = _first_pass_buffers(frame, p)
    amount, threshold = np.float32(p.get("amount", 0.0)), np.float32(p.get("threshold", 0.0))
    src = _stretch_u8(frame, stats["low"], stats["high"], _buffer("rgb_a", frame.shape, np.uint8)) if stretch else frame
    if sharpen:
        g = _gaussian_taps(float(p["sigma"]))
        blur = cv2.sepFilter2D(src, -1, g, g, dst=_buffer("rgb_b", frame.shape, np.uint8), borderType=cv2.BORDER_REFLECT_101)
        # a separate output: writing S over the blur it reads made the pass 3.5x slower
        dst = np.empty(frame.shape, np.uint8)
    else:  # S is the source, never written; a read-only frame (np.frombuffer) is copied: S's type must be writable
        blur = dst = src = src if src.flags.writeable else src.copy()
    _fused.sharpen_and_pool(
        src.reshape(-1), blur.reshape(-1), dst.reshape(-1), h, w, s_d, ghd, gwd, f, amount, threshold, sharpen, graysum, smin,
        gray2sum,
    )
    return dst, graysum, gray2sum, smin, sharpen  # (without sharpening S is the frame or a working buffer)


#: The render's dehazing and final pass go in two parts of rows once the guided-filter
#: grid has at least this many filter radii of rows (each part's grid work then repeats
#: at most a quarter of the other's).
SPLIT_RADII = 8


def _dehaze_rest(frame: np.ndarray, first: tuple[np.ndarray, ...], stats: dict, p: dict, matrix: np.ndarray | None) -> np.ndarray:
    """From the first pass's outputs (:func:`_first_pass`): the grid transmission, the
    grid guided filter, and the final pass (recovery, colour), written over S when S is
    the pass's own (one frame-sized stream less: 1080p, 2 threads, 2-3 % faster).

    In two parts of rows, top and bottom (:func:`_dehaze_rows`), each from the grids
    with the rows beyond it that its filters read, so that with 2 threads each thread
    takes one part from the grid work to the last pixel without waiting for the other
    (1080p: the transmission and the guided filter as halves side by side, then the
    final pass over both threads, took 1.2 ms more, most of it in the hand-overs). With
    1 thread the same two parts, one after the other: the output does not depend on the
    thread count (the box filters' running sums start at the top of their input)."""
    d = _dehaze_setup(frame, first, stats, p, matrix)
    if len(d.rows) == 2 and numba.get_num_threads() >= 2:
        job = helper_pool(1).submit(_one_thread, _dehaze_rows, d, *d.rows[0])
        _one_thread(_dehaze_rows, d, *d.rows[1])
        job.result()
    else:
        for y0, y1 in d.rows:
            _dehaze_rows(d, y0, y1)
    return d.out


class _Dehazing(NamedTuple):
    """The dehazing of one frame after its first pass (:func:`_dehaze_setup`)."""

    out: np.ndarray  #: the output (S itself when the first pass made S)
    coefficients: Callable  #: ``(y0, y1) -> coef``: :func:`_part_coefficients` for output rows ``y0 .. y1 - 1``
    final_rows: Callable  #: ``(coef, y0, y1)``: :func:`_final_rows`
    rows: list  #: the parts' row ranges


def _dehaze_rows(d: _Dehazing, y0: int, y1: int) -> None:
    """Rows ``y0 .. y1 - 1`` of the output: their coefficients, then the final pass."""
    d.final_rows(d.coefficients(y0, y1), y0, y1)


def _dehaze_setup(frame: np.ndarray, first: tuple[np.ndarray, ...], stats: dict, p: dict, matrix: np.ndarray | None) -> _Dehazing:
    """What :func:`_dehaze_rest` and :func:`_process` need to dehaze ``frame``'s rows in
    parts. Nothing is read from the first pass's outputs yet."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = _grids(h, w, p)
    dst, graysum, gray2sum, smin, fresh = first
    atm = np.maximum(np.asarray(stats["atmospheric"], dtype=np.float64), MIN_LIGHT)
    out = dst if fresh else np.empty_like(frame)
    r = max(1, round(p["radius"] / s))
    mat = None if matrix is None else matrix.astype(np.float32).reshape(-1)
    return _Dehazing(
        out,
        functools.partial(_part_coefficients, (h, w), smin.reshape(ghd, gwd, 3), graysum, gray2sum, atm, p, s, kd, f, r),
        functools.partial(_final_rows, dst, out, atm, p, s, mat),
        [(0, h)] if gh < SPLIT_RADII * r else [(0, h // 2), (h // 2, h)],
    )


def _part_rows(h: int, w: int, s: int, r: int, y0: int, y1: int) -> tuple[int, int, int, int]:
    """``(c0, c1, g0, g1)``: the coarse rows whose coefficients output rows ``y0 .. y1 - 1``
    interpolate from, and those the guided filter reads for them (``2 r`` more each side)."""
    gh = -(-h // s)
    ry0, ry1 = _grid_taps(h, w, s)[:2]
    c0, c1 = int(ry0[y0]), int(ry1[y1 - 1]) + 1
    return c0, c1, max(0, c0 - 2 * r), min(gh, c1 + 2 * r)


def _part_reads(h: int, w: int, p: dict, y0: int, y1: int) -> tuple[int, int]:
    """The coarse rows of the first pass's outputs that the dehazing of output rows
    ``y0 .. y1 - 1`` reads (:func:`_part_coefficients`): the guide's sums there and the minima the erosion reads
    around them (S's rows lie inside)."""
    s, gh, gw, s_d, ghd, gwd, kd, f = _grids(h, w, p)
    g0, g1 = _part_rows(h, w, s, max(1, round(p["radius"] / s)), y0, y1)[2:]
    halo = -(-(kd // 2) // f)
    return max(0, g0 - halo), min(gh, g1 + halo)


def _part_coefficients(shape: tuple[int, int], fmin: np.ndarray, graysum: np.ndarray, gray2sum: np.ndarray, atm: np.ndarray,
                       p: dict, s: int, kd: int, f: int, r: int, y0: int, y1: int) -> tuple[np.ndarray, np.ndarray, int]:
    """``(a, b, c0)``: the guided filter's coefficients on coarse rows ``c0 ..`` that
    output rows ``y0 .. y1 - 1`` interpolate from. The guide, the transmission and the
    filter are computed on those rows with the ``2 r`` rows beyond them that the two box
    filters read (their values are then those of the whole grid's)."""
    h, w = shape
    gw = -(-w // s)
    c0, c1, g0, g1 = _part_rows(h, w, s, r, y0, y1)
    # the block means of the luma and of its square: the guide's variance inside a block,
    # lost by the block means alone, enters var(I) of the guided filter (as at full
    # resolution). Without it a lamp-lit or high-contrast frame lost up to 15 dB against
    # the reference (an above-water colour chart: 39.7 dB; with it 54.3)
    gray = np.empty((g1 - g0, gw), np.float32)
    gray2 = np.empty((g1 - g0, gw), np.float32)
    _fused.guide_means(graysum[g0 * gw : g1 * gw], gray2sum[g0 * gw : g1 * gw], _block_counts(h, w, s).reshape(-1)[g0 * gw : g1 * gw],
                       gray.reshape(-1), gray2.reshape(-1))
    t = _grid_transmission(fmin, atm, kd, f, gw, p["omega"], g0, g1)
    a, b = _guided_rows(gray, gray2, t, r, p["eps"])
    return a[c0 - g0 : c1 - g0], b[c0 - g0 : c1 - g0], c0


def _final_rows(S: np.ndarray, out: np.ndarray, atm: np.ndarray, p: dict, s: int, mat: np.ndarray | None,
                coef: tuple[np.ndarray, np.ndarray, int], y0: int, y1: int) -> None:
    """The final pass (recovery, colour) over output rows ``y0 .. y1 - 1``, from
    coefficients of :func:`_part_coefficients` for these rows or more."""
    h, w = S.shape[:2]
    gw = -(-w // s)
    a, b, c0 = coef
    ry0, ry1, rwy, cx0, cx1, cwx = _grid_taps(h, w, s)
    lo, hi = int(ry0[y0]), int(ry1[y1 - 1]) + 1  # the coefficient rows these rows read
    args = (
        S[y0:y1].reshape(-1), out[y0:y1].reshape(-1), y1 - y0, w, gw,
        np.ascontiguousarray(a[lo - c0 : hi - c0]).reshape(-1), np.ascontiguousarray(b[lo - c0 : hi - c0]).reshape(-1),
        ry0[y0:y1] - np.uint64(lo), ry1[y0:y1] - np.uint64(lo), rwy[y0:y1], cx0, cx1, cwx,
        atm.astype(np.float32), np.float32(p["t0"]),
    )
    if mat is None:
        _fused.recover_u8(*args)
    else:
        _fused.recover_and_colour(*args, mat, _PDEC, _PENC)


_PDEC, _PENC = _fused.curve_polynomials()
_ENC = _fused.encode_lut()
_DEC8 = srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)


def _fast_balance(out: np.ndarray, clip_percent: float) -> np.ndarray:
    h, w = out.shape[:2]
    hist = np.zeros((max(1, min(h, 8)), 768), np.int64)
    _fused.histogram3(out.reshape(-1), h, w, hist)
    lo, hi = _limits_from_hist(hist.sum(axis=0).reshape(3, 256), clip_percent)
    lut = stretch_lut(lo, hi, channels=3)
    return cv2.LUT(out, np.ascontiguousarray(lut.reshape(1, 256, 3)), dst=out)


# --------------------------------------------------------------------------- rajesh2019


def _estimate(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return _grid_estimate(frame, p, stretch=True, want_white=True)


def _render(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    return _finish(frame, _first_pass(frame, stats, p, stretch=True, sharpen=True), stats, p)


def _adaptation(stats: dict, p: dict) -> np.ndarray:
    """The von Kries adaptation from the estimated white, one 3x3 on linear RGB."""
    return matrix_rgb_adaptation(np.maximum(np.asarray(stats["white"], dtype=np.float64), MIN_WHITE), cat=p["cat"])


def _finish(frame: np.ndarray, first: tuple[np.ndarray, ...], stats: dict, p: dict, m: np.ndarray | None = None) -> np.ndarray:
    """The render after its first pass: dehazing, the adaptation (``m``, else from the
    white), the optional balance."""
    out = _dehaze_rest(frame, first, stats, p, _adaptation(stats, p) if m is None else m)
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out


#: Chunks of rows per dehazing part in which :func:`_process`'s two threads share the
#: final pass: each thread does its own part's, then what is left of the other's. On a
#: quiet machine the parts end about together (0.4 % slower than without sharing); with
#: one core half taken by another process, 10 % faster (1080p, alternated in one
#: process, 14.2 -> 12.7 ms median).
FINAL_CHUNKS = 3

#: Bands of the first pass when :func:`_process` shares it between two threads (as they
#: come free: 16 bands of 64-72 rows at 1080p; in the ring form each band recomputes 6
#: rows of P).
PROCESS_BANDS = 16


def _process(frame: np.ndarray, **p: Any) -> np.ndarray:
    """``render(frame, estimate(frame))`` of one image, faster.

    Here the stretch limits are known to be the frame's own extremes (Eq. 6.1; not so in
    a stream, whose limits are smoothed over frames), so the first pass takes its faster
    form (``within``, the same values up to float32 rounding). The render's first pass
    needs only the stretch limits of the estimate, so with 2 threads, after the
    read that gives them (:func:`_estimate_limits`) the estimate's grid work (A and the
    white, one-threaded, :func:`_estimate_grids`) runs on a helper thread while this one
    works bands of the first pass; the helper then takes bands too, as they come free, so
    that neither core waits. (With numba's parallel loop over the bands beside the
    helper, a static split left one core's bands waiting for the core the helper held:
    slower than no overlap.) Each thread then goes from the bands straight to one part
    of the dehazing (:func:`_dehaze_rest`) once the bands that part reads are done, and
    the two share the final pass in chunks of rows (:data:`FINAL_CHUNKS`). A stream,
    which smooths the estimate before rendering, goes through ``estimate`` and
    ``render``.
    """
    if not _fuses(frame, p):
        return _render(frame, _estimate(frame, **p), **p)
    within = p["clip_percent"] == 0.0  # Eq. 6.1's limits are the frame's own extremes: no value of this frame clips
    if numba.get_num_threads() < 2:
        lim = _estimate_limits(frame, p, stretch=True)
        call, nbands, first = _fused_first_pass(frame, lim, p, nbands=PROCESS_BANDS, within=within)
        call(0, nbands)
        return _finish(frame, first, _estimate_grids(frame, p, lim, want_white=True), p)
    if within:
        # the frame's extremes (0.25 ms) are all the first pass needs: meanwhile the
        # helper takes the block statistics (0.7 ms), then the rest of the estimate
        blocks = helper_pool(1).submit(_one_thread, _frame_blocks, frame, p)
        first_lim, extremes = _frame_limits(frame)
    else:
        first_lim = _estimate_limits(frame, p, stretch=True)
    call, nbands, first = _fused_first_pass(frame, first_lim, p, nbands=PROCESS_BANDS, within=within)
    threads = numba.get_num_threads()
    h, w = frame.shape[:2]
    gh = _grids(h, w, p)[1]
    edges = [(b * gh) // nbands for b in range(nbands + 1)]  # the bands' coarse rows (as the kernel splits them)
    bands = itertools.count()  # next() is atomic under the GIL: each band goes to one thread
    parts = itertools.count()
    done = [False] * nbands
    ready: list = []  # the _Dehazing, once the estimate is in
    cond = threading.Condition()

    failed: list = []  # set by a thread that raised: the other stops waiting for it

    def wait(predicate) -> bool:
        if not predicate():
            with cond:
                cond.wait_for(lambda: failed or predicate())
        return not failed

    def fail() -> None:
        with cond:
            failed.append(True)
            cond.notify_all()

    def work_bands() -> None:
        while (b := next(bands)) < nbands and not failed:
            call(b, b + 1)
            with cond:
                done[b] = True
                cond.notify_all()

    coefs: list = [None, None]  # each part's coefficients, once its grid work is done
    chunks = [itertools.count(), itertools.count()]

    def a_part() -> None:
        # the first thread out of the bands takes the top part (its bands are done first),
        # the other the bottom one: each starts once the bands it reads are done, with no
        # hand-over between the threads; then the final pass in chunks of rows, the part's
        # own first, then what is left of the other's (FINAL_CHUNKS)
        if not wait(lambda: ready):
            return
        d = ready[0]
        rows = d.rows
        k = next(parts)
        if k >= len(rows):
            return
        lo, hi = _part_reads(h, w, p, *rows[k])
        need = [b for b in range(nbands) if edges[b] < hi and edges[b + 1] > lo]
        if not wait(lambda: all(done[b] for b in need)):
            return
        if len(rows) == 1:  # a small frame: its one part on every thread
            numba.set_num_threads(threads)
            _dehaze_rows(d, *rows[k])
            return
        coef = d.coefficients(*rows[k])
        with cond:
            coefs[k] = coef
            cond.notify_all()
        n = FINAL_CHUNKS
        for j in (k, 1 - k):
            y0, y1 = rows[j]
            while (c := next(chunks[j])) < n:
                if not wait(lambda: coefs[j] is not None):
                    return
                d.final_rows(coefs[j], y0 + (y1 - y0) * c // n, y0 + (y1 - y0) * (c + 1) // n)

    def this_thread() -> None:
        try:
            work_bands()
            a_part()
        except BaseException:
            fail()
            raise

    def helper() -> None:
        try:
            lim = _estimate_limits(frame, p, stretch=True, blocks=blocks.result(), extremes=extremes) if within else first_lim
            stats = _estimate_grids(frame, p, lim, want_white=True)
            setup = _dehaze_setup(frame, first, stats, p, _adaptation(stats, p))
            with cond:
                ready.append(setup)
                cond.notify_all()
            work_bands()
            a_part()
        except BaseException:
            fail()
            raise

    job = helper_pool(1).submit(_one_thread, helper)
    try:
        _one_thread(this_thread)
    finally:
        job.result()  # (the helper's error, if it raised; it has stopped waiting for this thread's if this one did)
    out = ready[0].out
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out


def _ref_dehaze(x: np.ndarray, atm: np.ndarray, p: dict) -> np.ndarray:
    """He's recovery of ``x`` with a full-resolution guided filter (float64)."""
    t = transmission(x, atm, omega=p["omega"], patch=p["patch"])
    t = guided_filter(x @ LUMA, t, radius=p["radius"], eps=p["eps"])
    return recover(x, t, atm, t0=p["t0"])


def grid_atmospheric_light(x: np.ndarray, p: dict) -> np.ndarray:
    """A as both paths define it (float64 here): the mean colour of the brightest
    ``top_fraction`` of the grid dark channel, over the block means of ``x``. The grid
    dark channel is the dark channel of the min-pooled image over ``grid_patch``
    blocks: the dark channel over a square of about ``patch`` pixels aligned to the
    blocks (:mod:`clearwater.ops.block_pool`)."""
    s = dark_grid_factor(grid_factor(x.shape[0], p.get("grid", 0)))
    k = grid_patch(int(p["patch"]), s)
    dark = dark_channel(block_pool(x, factor=s, reduce="min"), patch=k)
    return atmospheric_light(block_pool(x, factor=s, reduce="mean"), dark, top_fraction=p["top_fraction"], mode="mean")


def _ref_stats(x: np.ndarray, p: dict, *, stretch: bool, want_white: bool):
    if stretch:
        lo, hi = stretch_limits(x, clip_percent=p["clip_percent"])
        pst = contrast_stretch(x, low=lo, high=hi)
    else:
        pst = x
    atm = np.maximum(grid_atmospheric_light(pst, p), MIN_LIGHT)
    white = _white(_ref_dehaze(pst, atm, p), p) if want_white else None
    return pst, atm, white


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    pst, atm, white = _ref_stats(x, p, stretch=True, want_white=True)
    sharp = unsharp_mask(pst, sigma=p["sigma"], amount=p["amount"], threshold=p["threshold"])
    j = _ref_dehaze(sharp, atm, p)
    m = matrix_rgb_adaptation(white, cat=p["cat"])
    out = linear_to_srgb(np.clip(srgb_to_linear(j) @ m.T, 0.0, 1.0))
    return colour_balance(out, clip_percent=p["balance_clip"]) if p["balance"] else out


# --------------------------------------------------------------------------- rajesh2019-clahe


def _estimate_clahe(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return _grid_estimate(frame, p, stretch=True, want_white=False)


def _render_clahe(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    out = _fast_dehaze(frame, stats, p, stretch=True, sharpen=True, matrix=None)
    res = clahe_lab_continuous(out, clip_limit=p["clip_limit"], tile_grid=(p["tiles"], p["tiles"]))
    return np.clip(np.rint(res * 255.0), 0, 255).astype(np.uint8)


def _reference_clahe(x: np.ndarray, **p: Any) -> np.ndarray:
    pst, atm, _ = _ref_stats(x, p, stretch=True, want_white=False)
    sharp = unsharp_mask(pst, sigma=p["sigma"], amount=p["amount"], threshold=p["threshold"])
    j = _ref_dehaze(sharp, atm, p)
    return clahe_lab_continuous(j, clip_limit=p["clip_limit"], tile_grid=(p["tiles"], p["tiles"]))


# --------------------------------------------------------------------------- colour-correction


def _white_from_hist(hist: np.ndarray, p: dict) -> np.ndarray:
    """:func:`_white` of the frame, exactly, from its (3, 256) histogram: the mean (gray
    world), the largest occupied level (white patch), numpy's linear interpolation
    between order statistics (percentile), the power mean (shades of gray, p = 6)."""
    levels = np.arange(256) / 255.0
    n = int(hist[0].sum())
    white = np.empty(3)
    for c in range(3):
        hc = hist[c].astype(np.float64)
        if p["white"] == "gray-world":
            white[c] = (hc * levels).sum() / n
        elif p["white"] == "white-patch":
            white[c] = levels[np.nonzero(hc)[0].max()]
        elif p["white"] == "shades-of-gray":
            white[c] = ((hc * levels**6.0).sum() / n) ** (1.0 / 6.0)
        else:
            pos = p["white_percentile"] / 100.0 * (n - 1)
            cum = np.cumsum(hist[c])
            rank = int(np.floor(pos))
            v0 = levels[np.searchsorted(cum, rank, side="right")]
            v1 = levels[np.searchsorted(cum, min(rank + 1, n - 1), side="right")]
            white[c] = v0 + (pos - rank) * (v1 - v0)
    return np.maximum(srgb_to_linear(white), MIN_WHITE)


def _estimate_cc(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    h, w = frame.shape[:2]
    hist = np.zeros((max(1, min(h, 8)), 768), np.int64)
    _fused.histogram3(frame.reshape(-1), h, w, hist)
    return {"white": _white_from_hist(hist.sum(axis=0).reshape(3, 256), p)}


def _render_cc(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    m = _adaptation(stats, p)
    h, w = frame.shape[:2]
    out = np.empty_like(frame)
    _fused.colour_matrix_u8(frame.reshape(-1), out.reshape(-1), h, w, m.astype(np.float32).reshape(-1), _DEC8, _ENC)
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out


def _reference_cc(x: np.ndarray, **p: Any) -> np.ndarray:
    lin = srgb_to_linear(x)
    m = matrix_rgb_adaptation(_white(x, p), cat=p["cat"])
    out = linear_to_srgb(np.clip(lin @ m.T, 0.0, 1.0))
    return colour_balance(out, clip_percent=p["balance_clip"]) if p["balance"] else out


METHODS = {
    "rajesh2019": Method(
        name="rajesh2019",
        summary="Thesis pipeline: stretch -> unsharp mask -> dark channel prior -> von Kries in LMS -> optional balance.",
        citation=CITATION,
        params=P_STRETCH + P_SHARPEN + P_DCP + P_WHITE + P_BALANCE,
        render=_render,
        estimate=_estimate,
        reference=_reference,
        process=_process,
        family="thesis",
    ),
    "rajesh2019-clahe": Method(
        name="rajesh2019-clahe",
        summary="Thesis pipeline with CLAHE on L* of L*a*b* as the colour correction (stretch -> sharpen -> DCP -> CLAHE).",
        citation=CITATION + "; K. Zuiderveld, 'Contrast limited adaptive histogram equalization', Graphics Gems IV, 1994",
        params=P_STRETCH + P_SHARPEN + P_DCP + P_CLAHE,
        render=_render_clahe,
        estimate=_estimate_clahe,
        reference=_reference_clahe,
        family="thesis",
    ),
    "colour-correction": Method(
        name="colour-correction",
        summary="The thesis' real-time step alone: von Kries adaptation in LMS from an estimated white (+ optional balance).",
        citation="V. Rajesh, MSc thesis, ISEP/LSA, 2019 (Eq. 6.2); J. von Kries 1902; G. Buchsbaum 1980",
        params=P_WHITE + P_BALANCE,
        render=_render_cc,
        estimate=_estimate_cc,
        reference=_reference_cc,
        family="thesis",
    ),
}
