"""The adaptive transform (:mod:`clearwater.ops.adaptive_transform`) on uint8 frames, in one pass.

One compiled kernel reads each pixel once and writes it once. Per row it interpolates
the grid rows of gain and veil once; per pixel it interpolates them along the row,
applies veil, gain, matrix and offset, evaluates the curve (Horner, in the power basis)
and rounds. It works
in float32; tests hold it to the float64 form. Rows are independent, so a frame is
split into bands of rows run on several threads (:func:`adaptive_transform_u8`), and
the output is the same for any number of bands.
"""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from .._threads import helper_pool
from .adaptive_transform import bernstein_to_power, grid_coordinates

__all__ = ["adaptive_transform_u8", "pack_transform", "BAND_PIXELS"]

#: Fewest pixels worth a band (and a thread hand-off) of their own.
BAND_PIXELS = 2**18


@numba.njit(cache=True, nogil=True, inline="always")
def _curve(u, p0, p1, p2, p3, p4, p5):  # pragma: no cover - compiled
    """The quintic ``sum_j p_j u^j`` at ``u`` clipped to 0..1 (Horner), rounded to uint8."""
    f32 = np.float32
    t = min(max(u, f32(0.0)), f32(1.0))
    y = ((((p5 * t + p4) * t + p3) * t + p2) * t + p1) * t + p0
    return np.uint8(min(max(y * f32(255.0) + f32(0.5), f32(0.0)), f32(255.0)))


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=True, inline="always")
def _run(src, dst, wx, lo, hi, coef, poly):  # pragma: no cover - compiled
    """One run of pixels between two grid columns: ``src``/``dst`` (n*3,) views, ``wx`` (n,).

    ``lo`` and ``hi`` are the interpolated grid values (6) at the run's two grid
    columns. A loop from 0 over views, so numba sees non-negative indices and LLVM
    vectorises it (a loop from a variable start index did not vectorise: 8x slower).
    """
    f32 = np.float32
    inv255 = f32(1.0 / 255.0)
    m00, m01, m02 = coef[0], coef[1], coef[2]
    m10, m11, m12 = coef[3], coef[4], coef[5]
    m20, m21, m22 = coef[6], coef[7], coef[8]
    b0, b1, b2 = coef[9], coef[10], coef[11]
    r0, r1, r2, r3, r4, r5 = poly[0, 0], poly[0, 1], poly[0, 2], poly[0, 3], poly[0, 4], poly[0, 5]
    q0, q1, q2, q3, q4, q5 = poly[1, 0], poly[1, 1], poly[1, 2], poly[1, 3], poly[1, 4], poly[1, 5]
    c0, c1, c2, c3, c4, c5 = poly[2, 0], poly[2, 1], poly[2, 2], poly[2, 3], poly[2, 4], poly[2, 5]
    g0, g1, g2, v0, v1, v2 = lo[0], lo[1], lo[2], lo[3], lo[4], lo[5]
    dg0, dg1, dg2 = hi[0] - g0, hi[1] - g1, hi[2] - g2
    dv0, dv1, dv2 = hi[3] - v0, hi[4] - v1, hi[5] - v2
    for x in range(wx.shape[0]):
        s = wx[x]
        p0 = (f32(src[3 * x]) * inv255 - (v0 + dv0 * s)) * (g0 + dg0 * s)
        p1 = (f32(src[3 * x + 1]) * inv255 - (v1 + dv1 * s)) * (g1 + dg1 * s)
        p2 = (f32(src[3 * x + 2]) * inv255 - (v2 + dv2 * s)) * (g2 + dg2 * s)
        dst[3 * x] = _curve(m00 * p0 + m01 * p1 + m02 * p2 + b0, r0, r1, r2, r3, r4, r5)
        dst[3 * x + 1] = _curve(m10 * p0 + m11 * p1 + m12 * p2 + b1, q0, q1, q2, q3, q4, q5)
        dst[3 * x + 2] = _curve(m20 * p0 + m21 * p1 + m22 * p2 + b2, c0, c1, c2, c3, c4, c5)


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=True)
def _rows(src, dst, grid, y0, y1, wy, x0, wx, starts, coef, poly, row0):  # pragma: no cover - compiled
    """Transform rows ``row0 ..`` of a frame: ``src``/``dst`` (rows, W*3) uint8 views.

    ``grid`` (g, g', 6) float32 holds the gains (0-2) and the veil (3-5); ``y0, y1, wy``
    are the grid neighbours and weights of every row of the whole frame, ``x0, wx`` the
    lower grid column and weight of every column (the upper one is ``x0 + 1``, or the
    last column), ``starts`` the first column of each run of columns with one ``x0``
    and then the width; ``coef`` the row-major matrix (0-8) and the offset (9-11); ``poly``
    (3, 6) each channel's curve in the power basis. The columns that share a lower grid
    column form a run (:func:`_run`), in which the grid values are constants.
    """
    one = np.float32(1.0)
    cols = grid.shape[1]
    row = np.empty((cols, 6), np.float32)
    for r in range(src.shape[0]):
        y = row0 + r
        a, b, t = y0[y], y1[y], wy[y]
        for gx in range(cols):
            for ch in range(6):
                row[gx, ch] = grid[a, gx, ch] * (one - t) + grid[b, gx, ch] * t
        for k in range(starts.shape[0] - 1):
            x, end = starts[k], starts[k + 1]
            i = x0[x]
            _run(
                src[r, 3 * x : 3 * end],
                dst[r, 3 * x : 3 * end],
                wx[x:end],
                row[i],
                row[min(i + 1, cols - 1)],
                coef,
                poly,
            )


def pack_transform(transform: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's float32 arrays: the (g, g', 6) gain and veil grid, ``coef`` and the curves' power basis."""
    curves = np.asarray(transform["curves"])
    if curves.shape != (3, 6):
        raise ValueError(f"the fused pass takes quintic curves, (3, 6) coefficients; got shape {curves.shape}")
    grid = np.concatenate([np.exp(transform["log_gain"]), transform["veil"]], axis=2)
    coef = np.concatenate([np.asarray(transform["matrix"]).ravel(), transform["offset"]])
    return (
        np.ascontiguousarray(grid, np.float32),
        coef.astype(np.float32),
        np.ascontiguousarray(bernstein_to_power(curves), np.float32),
    )


@lru_cache(maxsize=16)
def _axes(h: int, w: int, rows: int, cols: int) -> tuple[np.ndarray, ...]:
    """The kernel's row and column interpolation arrays for an ``h x w`` frame (the same every frame)."""
    y0, y1, wy = grid_coordinates(h, rows)
    x0, _, wx = grid_coordinates(w, cols)
    starts = np.concatenate([[0], np.flatnonzero(np.diff(x0)) + 1, [w]]).astype(np.int64)
    axes = (
        y0.astype(np.int32),
        y1.astype(np.int32),
        wy.astype(np.float32),
        x0.astype(np.int32),
        wx.astype(np.float32),
        starts,
    )
    for a in axes:
        a.setflags(write=False)
    return axes


def adaptive_transform_u8(image: np.ndarray, transform: dict[str, np.ndarray], *, threads: int = 1) -> np.ndarray:
    """The transform of a uint8 RGB frame ``(H, W, 3)``, a new uint8 frame, on up to ``threads`` bands.

    ``transform`` holds ``matrix``, ``offset``, ``curves``, ``log_gain`` and ``veil`` as
    :func:`clearwater.ops.adaptive_transform.adaptive_transform` takes them. ``image`` is
    only read (it may be read-only).
    """
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image must be (H, W, 3) uint8, got {image.dtype} {image.shape}")
    src = np.ascontiguousarray(image)
    h, w = src.shape[:2]
    grid, coef, poly = pack_transform(transform)
    axes = _axes(h, w, grid.shape[0], grid.shape[1])
    out = np.empty_like(src)
    flat_src, flat_out = src.reshape(h, w * 3), out.reshape(h, w * 3)
    bands = max(1, min(int(threads), (h * w) // BAND_PIXELS, h))
    edges = [h * k // bands for k in range(bands + 1)]
    jobs = []
    if bands > 1:
        pool = helper_pool(bands - 1)
        jobs = [
            pool.submit(_rows, flat_src[a:b], flat_out[a:b], grid, *axes, coef, poly, a)
            for a, b in zip(edges[:-2], edges[1:-1], strict=True)
        ]
    a = edges[-2]
    _rows(flat_src[a:], flat_out[a:], grid, *axes, coef, poly, a)
    for job in jobs:
        job.result()
    return out
