"""He's dark channel prior dehazing on a grid: the fast form of
:func:`clearwater.ops.dark_channel.dehaze` on uint8 frames.

The dark channel, the atmospheric light A, the transmission and the guided filter's
coefficients are computed on grids of blocks, the recovery at full resolution:

- the dark channel on the grid ``s_d`` (:func:`dark_grid_factor`): the frame
  MIN-pooled onto ``s_d x s_d`` blocks, eroded there over :func:`grid_patch` cells
  (a square of about ``patch`` pixels aligned to the blocks);
- A: the mean colour of the blocks with the brightest ``top_fraction`` of the grid
  dark channel (:func:`grid_atmospheric_light` is the float64 definition both paths
  share);
- the transmission ``1 - omega dark(I / A)``, area-pooled onto the coarser grid ``s``
  (:func:`grid_factor`) of the fast guided filter (K. He, J. Sun, "Fast guided
  filter", 2015), whose guide keeps the variance inside each cell (the sums of the
  squared luma), so that its ``var(I)`` is the full-resolution one;
- one final pass at full resolution: the coefficients bilinear from the grid, the
  recovery ``J = (I - A) / max(t, t0) + A`` and, optionally, a 3x3 on linear light.

The grid: block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``
(clipped at the far edges). The kernels: :mod:`~clearwater.ops._grid_pooling`,
:mod:`~clearwater.ops._grid_dark_channel`, :mod:`~clearwater.ops._grid_guided_filter`,
:mod:`~clearwater.ops._grid_recover`.

The steps are public so that a method can put its own first pass in front (the
thesis pipeline's fused stretch and unsharp mask) and its own colour step behind:
:func:`frame_blocks` and :func:`grid_light` (the estimate), :func:`pool_first_pass`
(or a fused pass that fills :func:`first_pass_buffers`), then
:func:`dehaze_after_first_pass` (or :func:`dehaze_setup` and :func:`dehaze_rows` part
by part). :func:`grid_estimate` and :func:`fast_dehaze` are the whole method.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import cv2
import numba
import numpy as np

from .._threads import helper_pool, on_one_thread
from . import _grid_dark_channel, _grid_guided_filter, _grid_pooling, _grid_recover, _srgb_polynomials
from .block_pool import block_pool
from .dark_channel import atmospheric_light, dark_channel
from .guided_filter import _window_counts

__all__ = [
    "CITATION",
    "MEAN_GRID",
    "MIN_LIGHT",
    "SPLIT_RADII",
    "Dehazing",
    "FirstPass",
    "Grids",
    "dark_grid_factor",
    "dehaze_after_first_pass",
    "dehaze_rows",
    "dehaze_setup",
    "dehazed_grid",
    "fast_dehaze",
    "first_pass_buffers",
    "frame_blocks",
    "grid_atmospheric_light",
    "grid_estimate",
    "grid_factor",
    "grid_geometry",
    "grid_guided_coefficients",
    "grid_light",
    "grid_patch",
    "grids",
    "part_reads",
    "pool_first_pass",
]

CITATION = (
    "K. He, J. Sun, X. Tang, 'Single image haze removal using dark channel prior', TPAMI 2011; "
    "K. He, J. Sun, X. Tang, 'Guided image filtering', TPAMI 2013; K. He, J. Sun, 'Fast guided filter', 2015"
)

#: Smallest atmospheric light used (0..1): keeps divisions finite on black frames.
MIN_LIGHT = 1.0 / 255.0

#: The grid of the block sums :func:`frame_blocks` takes, in guided-filter grids: a
#: whole-frame statistic of the dehazed frame (:func:`dehazed_grid`) needs no finer one
#: (a quarter of the cells for its guided filter).
MEAN_GRID = 2


def grid_factor(height: int, grid: int = 0) -> int:
    """The DCP grid factor: ``grid`` if given, else ``H // 128`` clipped to 1..12 (8 at
    1080p, 12 at 4K, 5 at 720p, 3 at the thesis' 600x400). It was ``H // 256`` (1..8):
    with the guide's variance inside each cell kept (:func:`pool_first_pass`) the coarser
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


def grid_geometry(h: int, w: int, s: int) -> tuple[int, int]:
    return -(-h // s), -(-w // s)


class Grids(NamedTuple):
    """The two grids of a frame (:func:`grids`)."""

    s: int  #: the guided-filter grid's block side (:func:`grid_factor`)
    gh: int  #: its rows
    gw: int  #: its columns
    s_d: int  #: the dark-channel grid's block side (:func:`dark_grid_factor`)
    ghd: int  #: its rows
    gwd: int  #: its columns
    kd: int  #: the dark channel's patch in dark-grid cells (:func:`grid_patch`)
    f: int  #: dark-grid cells per guided-filter cell along each axis, ``s // s_d``


def grids(h: int, w: int, p: dict) -> Grids:
    """The guided-filter grid, the dark-channel grid, the patch in dark-grid cells and the
    pooling factor between the two grids of an ``h x w`` frame, for the parameters ``p``
    (``grid``, ``patch``)."""
    s = grid_factor(h, p.get("grid", 0))
    s_d = dark_grid_factor(s)
    gh, gw = grid_geometry(h, w, s)
    ghd, gwd = grid_geometry(h, w, s_d)
    return Grids(s, gh, gw, s_d, ghd, gwd, grid_patch(int(p["patch"]), s_d), s // s_d)


def _erode(x: np.ndarray, k: int, dst: np.ndarray | None = None) -> np.ndarray:
    if k == 1:
        return x
    return (
        cv2.erode(x, np.ones((k, k), np.uint8), dst=dst) if dst is not None else cv2.erode(x, np.ones((k, k), np.uint8))
    )


@functools.lru_cache(maxsize=16)
def _block_counts(h: int, w: int, s: int) -> np.ndarray:
    """Pixels per block, times 255 (the divisor of block means on the 0..1 scale), (gh, gw, 1)
    float32. A function of the frame geometry only: cached, read-only."""
    gh, gw = grid_geometry(h, w, s)
    rows = np.minimum(np.arange(gh) * s + s, h) - np.arange(gh) * s
    cols = np.minimum(np.arange(gw) * s + s, w) - np.arange(gw) * s
    out = (rows[:, None] * cols[None, :] * 255.0).astype(np.float32)[..., None]
    out.flags.writeable = False
    return out


@functools.lru_cache(maxsize=16)
def _grid_taps(h: int, w: int, s: int) -> tuple[np.ndarray, ...]:
    """The bilinear taps of :func:`~clearwater.ops._grid_recover.grid_axis` for rows and columns
    (a function of the frame geometry only: cached, read-only)."""
    gh, gw = grid_geometry(h, w, s)
    taps = _grid_recover.grid_axis(h, s, gh) + _grid_recover.grid_axis(w, s, gw)
    for t in taps:
        t.flags.writeable = False
    return taps


def _grid_transmission(
    fmin: np.ndarray, atm: np.ndarray, kd: int, f: int, gw: int, omega: float, g0: int, g1: int
) -> np.ndarray:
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
    _grid_dark_channel.block_mean_norm_min(eroded.reshape(-1), inv_a, ghd, gwd, f, gh, gw, pooled)
    return np.float32(1.0) - np.float32(omega) * pooled.reshape(gh, gw)


def frame_blocks(frame: np.ndarray, p: dict) -> dict[str, Any]:
    """The statistics of the grid estimate in one read of ``frame``
    (:func:`~clearwater.ops._grid_pooling.block_min_sums`): the per-channel block minima on the
    dark-channel grid (``pmin``) and the block sums on the grid of :data:`MEAN_GRID`
    (``wsum``), as the statistics of an unstretched frame (gain 1, offset 0); ``image``,
    the frame itself, gives A's block means (:func:`~clearwater.ops._grid_dark_channel.top_mean_blocks`):
    it may be a working buffer of the caller's, read by :func:`grid_light` of the same
    frame only."""
    h, w = frame.shape[:2]
    g = grids(h, w, p)
    s, s_d, ghd, gwd = g.s, g.s_d, g.ghd, g.gwd
    ghw, gww = grid_geometry(h, w, s * MEAN_GRID)
    img = np.ascontiguousarray(frame).reshape(-1)
    bmin = np.empty(ghd * gwd * 3, np.uint8)
    wsum = np.empty(ghw * gww * 3, np.float32)
    _grid_pooling.block_min_sums(img, h, w, s_d, gwd, s * MEAN_GRID // s_d, bmin, wsum)
    return {"gain": np.ones(3), "offset": np.zeros(3), "pmin": bmin, "wsum": wsum, "image": img, "pmin_of_p": True}


def grid_guided_coefficients(
    gray: np.ndarray, t: np.ndarray, radius: int, eps: float, gray2: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_guided_rows` over the whole (small) grid, its kernels on one thread (2
    threads: the white's 68 x 120 grid at 1080p, 0.18 ms split over both, 0.10 like
    this). ``gray2``: the mean of the squared guide over each cell (default ``gray**2``,
    a guide without structure finer than the grid)."""
    if gray2 is None:
        gray2 = np.square(gray, dtype=np.float32)
    return on_one_thread(_guided_rows, gray, gray2, t, int(radius), eps)


def _guided_rows(
    gray: np.ndarray, gray2: np.ndarray, t: np.ndarray, radius: int, eps: float
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`~clearwater.ops.guided_filter.guided_filter_coefficients` on the float32
    grid with two OpenCV box filters (4 and 2 channels) instead of six, the arithmetic
    in two small kernels: the same window means (clipped windows, He's
    ``boxfilter(.)/N``), equal up to float32 rounding."""
    gh, gw = gray.shape
    r = int(radius)
    k = (2 * r + 1, 2 * r + 1)
    counts = _window_counts(gh, gw, r, np.dtype(np.float32).str).reshape(-1)
    stack = np.empty((gh, gw, 4), np.float32)
    _grid_guided_filter.gf_stack(
        np.ascontiguousarray(gray, np.float32).reshape(-1),
        np.ascontiguousarray(gray2, np.float32).reshape(-1),
        np.ascontiguousarray(t, np.float32).reshape(-1),
        stack.reshape(-1),
    )
    sums = cv2.boxFilter(stack, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    ab = np.empty((gh, gw, 2), np.float32)
    _grid_guided_filter.gf_coefficients(sums.reshape(-1), counts, np.float32(eps), ab.reshape(-1))
    sums2 = cv2.boxFilter(ab, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    mean_a = np.empty(gh * gw, np.float32)
    mean_b = np.empty(gh * gw, np.float32)
    _grid_guided_filter.gf_means(sums2.reshape(-1), counts, mean_a, mean_b)
    return mean_a.reshape(gh, gw), mean_b.reshape(gh, gw)


class FirstPass(NamedTuple):
    """The outputs of the one pass over the frame before the grid work
    (:func:`pool_first_pass`, or a method's own fused pass)."""

    S: np.ndarray  #: the frame the final pass recovers (uint8, the frame's shape)
    graysum: np.ndarray  #: the sums of S's luma (0..255) over the guided-filter grid's blocks, float32 (gh*gw)
    gray2sum: np.ndarray  #: the sums of its square over the same blocks, float32 (gh*gw)
    smin: np.ndarray  #: S's per-channel minima over the dark grid's blocks, uint8 (ghd*gwd*3)
    fresh: bool  #: S is an array of the pass's own: the final pass may write the output over it


def first_pass_buffers(frame: np.ndarray, p: dict) -> tuple[np.ndarray, ...]:
    """``(graysum, gray2sum, smin)`` of :class:`FirstPass`, allocated for ``frame``."""
    h, w = frame.shape[:2]
    g = grids(h, w, p)
    gh, gw, ghd, gwd = g.gh, g.gw, g.ghd, g.gwd
    return np.empty(gh * gw, np.float32), np.empty(gh * gw, np.float32), np.empty(ghd * gwd * 3, np.uint8)


#: The render's dehazing and final pass go in two parts of rows once the guided-filter
#: grid has at least this many filter radii of rows (each part's grid work then repeats
#: at most a quarter of the other's).
SPLIT_RADII = 8


def dehaze_after_first_pass(
    frame: np.ndarray, first: FirstPass, stats: dict, p: dict, matrix: np.ndarray | None
) -> np.ndarray:
    """From the first pass's outputs (:func:`pool_first_pass`): the grid transmission, the
    grid guided filter, and the final pass (recovery, colour), written over S when S is
    the pass's own (one frame-sized stream less: 1080p, 2 threads, 2-3 % faster).

    In two parts of rows, top and bottom (:func:`dehaze_rows`), each from the grids
    with the rows beyond it that its filters read, so that with 2 threads each thread
    takes one part from the grid work to the last pixel without waiting for the other
    (1080p: the transmission and the guided filter as halves side by side, then the
    final pass over both threads, took 1.2 ms more, most of it in the hand-overs). With
    1 thread the same two parts, one after the other: the output does not depend on the
    thread count (the box filters' running sums start at the top of their input)."""
    d = dehaze_setup(frame, first, stats, p, matrix)
    if len(d.rows) == 2 and numba.get_num_threads() >= 2:
        job = helper_pool(1).submit(on_one_thread, dehaze_rows, d, *d.rows[0])
        on_one_thread(dehaze_rows, d, *d.rows[1])
        job.result()
    else:
        for y0, y1 in d.rows:
            dehaze_rows(d, y0, y1)
    return d.out


class Dehazing(NamedTuple):
    """The dehazing of one frame after its first pass (:func:`dehaze_setup`)."""

    out: np.ndarray  #: the output (S itself when the first pass made S)
    coefficients: Callable  #: ``(y0, y1) -> coef``: :func:`_part_coefficients` for output rows ``y0 .. y1 - 1``
    final_rows: Callable  #: ``(coef, y0, y1)``: :func:`_final_rows`
    rows: list  #: the parts' row ranges


def dehaze_rows(d: Dehazing, y0: int, y1: int) -> None:
    """Rows ``y0 .. y1 - 1`` of the output: their coefficients, then the final pass."""
    d.final_rows(d.coefficients(y0, y1), y0, y1)


def dehaze_setup(frame: np.ndarray, first: FirstPass, stats: dict, p: dict, matrix: np.ndarray | None) -> Dehazing:
    """What :func:`dehaze_after_first_pass` (and a caller that shares the parts between
    its own threads) needs to dehaze ``frame``'s rows in parts. Nothing is read from
    the first pass's outputs yet."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    dst, graysum, gray2sum, smin, fresh = first
    atm = np.maximum(np.asarray(stats["atmospheric"], dtype=np.float64), MIN_LIGHT)
    out = dst if fresh else np.empty_like(frame)
    r = max(1, round(p["radius"] / s))
    mat = None if matrix is None else matrix.astype(np.float32).reshape(-1)
    return Dehazing(
        out,
        functools.partial(
            _part_coefficients, _PartInputs((h, w), smin.reshape(ghd, gwd, 3), graysum, gray2sum, atm, p, s, kd, f, r)
        ),
        functools.partial(_final_rows, _FinalInputs(dst, out, atm, p, s, mat)),
        [(0, h)] if gh < SPLIT_RADII * r else [(0, h // 2), (h // 2, h)],
    )


def _part_rows(h: int, w: int, s: int, r: int, y0: int, y1: int) -> tuple[int, int, int, int]:
    """``(c0, c1, g0, g1)``: the coarse rows whose coefficients output rows ``y0 .. y1 - 1``
    interpolate from, and those the guided filter reads for them (``2 r`` more each side)."""
    gh = -(-h // s)
    ry0, ry1 = _grid_taps(h, w, s)[:2]
    c0, c1 = int(ry0[y0]), int(ry1[y1 - 1]) + 1
    return c0, c1, max(0, c0 - 2 * r), min(gh, c1 + 2 * r)


def part_reads(h: int, w: int, p: dict, y0: int, y1: int) -> tuple[int, int]:
    """The coarse rows of the first pass's outputs that the dehazing of output rows
    ``y0 .. y1 - 1`` reads (:func:`_part_coefficients`): the guide's sums there and the minima the erosion reads
    around them (S's rows lie inside)."""
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    g0, g1 = _part_rows(h, w, s, max(1, round(p["radius"] / s)), y0, y1)[2:]
    halo = -(-(kd // 2) // f)
    return max(0, g0 - halo), min(gh, g1 + halo)


class _PartInputs(NamedTuple):
    """What :func:`_part_coefficients` reads of one frame."""

    shape: tuple[int, int]  #: the frame's (h, w)
    fmin: np.ndarray  #: the first pass's minima on the dark grid, (ghd, gwd, 3) uint8
    graysum: np.ndarray  #: the guide's sums (:class:`FirstPass`)
    gray2sum: np.ndarray
    atm: np.ndarray  #: A, float64 (3,)
    p: dict  #: the method's parameters
    s: int  #: the grids (:class:`Grids`)
    kd: int
    f: int
    r: int  #: the guided filter's radius in grid cells


def _part_coefficients(inputs: _PartInputs, y0: int, y1: int) -> tuple[np.ndarray, np.ndarray, int]:
    """``(a, b, c0)``: the guided filter's coefficients on coarse rows ``c0 ..`` that
    output rows ``y0 .. y1 - 1`` interpolate from. The guide, the transmission and the
    filter are computed on those rows with the ``2 r`` rows beyond them that the two box
    filters read (their values are then those of the whole grid's)."""
    (h, w), fmin, graysum, gray2sum, atm, p, s, kd, f, r = inputs
    gw = -(-w // s)
    c0, c1, g0, g1 = _part_rows(h, w, s, r, y0, y1)
    # the block means of the luma and of its square: the guide's variance inside a block,
    # lost by the block means alone, enters var(I) of the guided filter (as at full
    # resolution). Without it a lamp-lit or high-contrast frame lost up to 15 dB against
    # the reference (an above-water colour chart: 39.7 dB; with it 54.3)
    gray = np.empty((g1 - g0, gw), np.float32)
    gray2 = np.empty((g1 - g0, gw), np.float32)
    counts = _block_counts(h, w, s).reshape(-1)[g0 * gw : g1 * gw]
    _grid_guided_filter.guide_means(
        graysum[g0 * gw : g1 * gw], gray2sum[g0 * gw : g1 * gw], counts, gray.reshape(-1), gray2.reshape(-1)
    )
    t = _grid_transmission(fmin, atm, kd, f, gw, p["omega"], g0, g1)
    a, b = _guided_rows(gray, gray2, t, r, p["eps"])
    return a[c0 - g0 : c1 - g0], b[c0 - g0 : c1 - g0], c0


class _FinalInputs(NamedTuple):
    """What :func:`_final_rows` reads and writes of one frame."""

    S: np.ndarray  #: the first pass's S (:class:`FirstPass`)
    out: np.ndarray  #: the output (may be S)
    atm: np.ndarray  #: A, float64 (3,)
    p: dict  #: the method's parameters
    s: int  #: the guided-filter grid's block side
    mat: np.ndarray | None  #: the 3x3 on linear light, row-major float32 (9,), or None


def _final_rows(inputs: _FinalInputs, coef: tuple[np.ndarray, np.ndarray, int], y0: int, y1: int) -> None:
    """The final pass (recovery, colour) over output rows ``y0 .. y1 - 1``, from
    coefficients of :func:`_part_coefficients` for these rows or more."""
    S, out, atm, p, s, mat = inputs
    h, w = S.shape[:2]
    gw = -(-w // s)
    a, b, c0 = coef
    ry0, ry1, rwy, cx0, cx1, cwx = _grid_taps(h, w, s)
    lo, hi = int(ry0[y0]), int(ry1[y1 - 1]) + 1  # the coefficient rows these rows read
    rows = _grid_recover.RecoverRows(
        src=S[y0:y1].reshape(-1),
        out=out[y0:y1].reshape(-1),
        h=y1 - y0,
        w=w,
        gw=gw,
        mean_a=np.ascontiguousarray(a[lo - c0 : hi - c0]).reshape(-1),
        mean_b=np.ascontiguousarray(b[lo - c0 : hi - c0]).reshape(-1),
        ry0=ry0[y0:y1] - np.uint64(lo),
        ry1=ry1[y0:y1] - np.uint64(lo),
        rwy=rwy[y0:y1],
        cx0=cx0,
        cx1=cx1,
        cwx=cwx,
        atm=atm.astype(np.float32),
        t0=np.float32(p["t0"]),
    )
    if mat is None:
        _grid_recover.recover_u8(*rows)
    else:
        _grid_recover.recover_and_colour(*rows, mat, _PDEC, _PENC)


_PDEC, _PENC = _srgb_polynomials.curve_polynomials()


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


def grid_light(
    shape: tuple[int, ...], p: dict, blocks: dict[str, Any], pmin: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(A, eroded)``: A of the frame ``P = gain I + offset`` (per channel, 0..255 scale;
    ``blocks["gain"]``, ``blocks["offset"]``) from ``pmin``, P's block minima on the dark
    grid ((ghd, gwd, 3) uint8), and the block means of the frame I
    (``blocks["image"]``, :func:`frame_blocks`): the mean of P's block means over the
    brightest cells of the grid dark channel (the block minima eroded over ``kd``
    cells; :func:`~clearwater.ops._grid_dark_channel.top_mean_blocks`), the definition of
    :func:`grid_atmospheric_light`. ``eroded``: the per-channel erosion of ``pmin``,
    which also gives the transmission (:func:`dehazed_grid`)."""
    h, w = shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    gain, offset = blocks["gain"], blocks["offset"]
    # one per-channel erosion serves A and the transmission: the grid dark channel is
    # its channel minimum (erosion commutes with the minimum over the channels)
    eroded = _erode(np.ascontiguousarray(pmin), kd)
    dark = np.empty(ghd * gwd, np.uint8)
    _grid_dark_channel.channel_min(eroded.reshape(-1), dark)
    n = max(1, int(ghd * gwd * float(p["top_fraction"])))
    mean_i = np.empty(3)  # the mean block means over the brightest cells of the grid dark channel
    _grid_dark_channel.top_mean_blocks(dark, blocks["image"], h, w, s_d, n, mean_i)
    atm = np.maximum(np.clip(mean_i * gain + offset / 255.0, 0.0, 1.0), MIN_LIGHT)  # P's, 0..1
    return atm, eroded


def dehazed_grid(
    shape: tuple[int, ...], p: dict, blocks: dict[str, Any], eroded: np.ndarray, atm: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(J, means)``: P (as in :func:`grid_light`) dehazed on the grid of the block sums
    (:data:`MEAN_GRID` guided-filter grids), from its block means
    (``blocks["wsum"]``) and the eroded dark grid of :func:`grid_light`: ``J``
    ((n, 3) float32, 0..1, the sRGB-encoded values) and its channel means (float64).
    What a whole-frame statistic of the dehazed frame (a white estimate) needs,
    without dehazing the frame."""
    h, w = shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    gain, offset = blocks["gain"], blocks["offset"]
    sw = s * MEAN_GRID
    gh, gw = grid_geometry(h, w, sw)
    pmean = np.empty((gh, gw, 3), np.float32)
    gray = np.empty((gh, gw), np.float32)
    _grid_pooling.grid_means(
        blocks["wsum"],
        _block_counts(h, w, sw).reshape(-1),
        gain.astype(np.float32),
        (offset / 255.0).astype(np.float32),
        pmean.reshape(-1),
        gray.reshape(-1),
    )
    t = _pooled_transmission(eroded, atm, sw // s_d, gh, gw, p["omega"])
    a, b = grid_guided_coefficients(gray, t, max(1, round(p["radius"] / sw)), p["eps"])
    j = np.empty((gh * gw, 3), np.float32)
    means = np.empty(3)
    _grid_recover.grid_recover(
        np.ascontiguousarray(pmean, np.float32).reshape(-1),
        np.ascontiguousarray(a, np.float32).reshape(-1),
        np.ascontiguousarray(b, np.float32).reshape(-1),
        gray.reshape(-1),
        atm.astype(np.float32),
        np.float32(p["t0"]),
        j.reshape(-1),
        means,
    )
    return j, means


def grid_estimate(frame: np.ndarray, p: dict) -> dict[str, np.ndarray]:
    """``{"atmospheric": A}`` of an RGB uint8 frame (:func:`grid_light`), from one read of it."""
    h, w = frame.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    blocks = frame_blocks(frame, p)
    atm, _ = grid_light(frame.shape, p, blocks, blocks["pmin"].reshape(ghd, gwd, 3))
    return {"atmospheric": atm}


def pool_first_pass(
    src: np.ndarray, p: dict, *, blur: np.ndarray | None = None, amount: float = 0.0, threshold: float = 0.0
) -> FirstPass:
    """The one pass over the frame before the grid work
    (:func:`~clearwater.ops._grid_pooling.sharpen_and_pool`), where S is ``src``, or with
    ``blur`` (``src`` blurred) the unsharp combine ``src + amount (src - blur)`` where
    ``|src - blur| >= threshold``, in a new array, and its statistics on the grids."""
    h, w = src.shape[:2]
    s, gh, gw, s_d, ghd, gwd, kd, f = grids(h, w, p)
    graysum, gray2sum, smin = first_pass_buffers(src, p)
    sharpen = blur is not None
    # a separate output: writing S over the blur it reads made the pass 3.5x slower
    if not sharpen and not src.flags.writeable:  # S is only read, but the kernel's types need a writable frame
        src = src.copy()
    dst = np.empty(src.shape, np.uint8) if sharpen else src
    _grid_pooling.sharpen_and_pool(
        src.reshape(-1),
        (blur if blur is not None else src).reshape(-1),
        dst.reshape(-1),
        h,
        w,
        s_d,
        ghd,
        gwd,
        f,
        np.float32(amount),
        np.float32(threshold),
        sharpen,
        graysum,
        smin,
        gray2sum,
    )
    return FirstPass(dst, graysum, gray2sum, smin, sharpen)  # (without sharpening S is src)


def fast_dehaze(frame: np.ndarray, stats: dict, p: dict) -> np.ndarray:
    """He's dehazing of an RGB uint8 frame with the atmospheric light ``stats["atmospheric"]``
    (:func:`grid_estimate`), uint8."""
    return dehaze_after_first_pass(frame, pool_first_pass(frame, p), stats, p, None)
