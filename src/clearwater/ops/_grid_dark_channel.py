"""The dark channel prior's grid kernels (numba): the channel minimum, A from the
brightest cells, the transmission area-pooled onto the coarse grid.

The grid: block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``
(clipped at the far edges); its centre is pixel ``i*s + (s-1)/2``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._grid_pooling import pool_plane
from ._jit import JIT, JIT_FAST

__all__ = ["TOP_CHUNK", "block_mean_norm_min", "channel_min", "top_mean_blocks"]


@nb.njit(**JIT_FAST)
def channel_min(img, out):  # pragma: no cover - compiled
    """``out[q] = min_c img[3q + c]`` (uint8): the dark channel's per-pixel minimum."""
    u1, u2, u3 = np.uint64(1), np.uint64(2), np.uint64(3)
    for j in range(out.shape[0]):
        q = np.uint64(j) * u3
        out[j] = min(img[q], min(img[q + u1], img[q + u2]))


#: Cells per chunk of :func:`top_mean_blocks`'s first look at the grid.
TOP_CHUNK = 64


@nb.njit(**JIT)
def top_mean_blocks(dark, img, h, w, s, n, out):  # pragma: no cover - compiled
    """``out`` (3,) float64: the mean over the ``n`` cells with the largest uint8 ``dark``
    (a grid of ``s x s`` blocks of the interleaved RGB uint8 ``img``, far blocks clipped)
    of the cell means of ``img`` on the 0..1 scale; the cells tied at the threshold count
    with equal weight (the expectation over every choice among them).

    Only chunks of :data:`TOP_CHUNK` cells that can hold a chosen cell are read cell by
    cell: with ``t0`` the ``n``-th largest chunk maximum, at least ``n`` cells reach
    ``t0``, so the threshold is at least ``t0``, and every cell at or above it lies in a
    chunk whose maximum reaches ``t0``; the histogram of those chunks is exact from
    ``t0`` up. The means are summed from ``img`` for the chosen cells only. (1080p: 0.44
    ms with a histogram of every cell.)"""
    m = dark.shape[0]
    nch = -(-m // TOP_CHUNK)
    cmax = np.empty(nch, np.uint8)
    for k in range(nch):
        seg = dark[k * TOP_CHUNK : min(k * TOP_CHUNK + TOP_CHUNK, m)]
        v = np.uint8(0)
        for i in range(seg.shape[0]):
            v = max(v, seg[i])
        cmax[k] = v
    hist = np.zeros(256, np.int64)
    t0 = 0
    if nch >= n:
        for k in range(nch):
            hist[cmax[k]] += 1
        count = 0
        t0 = 255
        while count + hist[t0] < n:
            count += hist[t0]
            t0 -= 1
        hist[:] = 0
    for k in range(nch):
        if cmax[k] >= t0:
            for q in range(k * TOP_CHUNK, min(k * TOP_CHUNK + TOP_CHUNK, m)):
                hist[dark[q]] += 1
    above = 0
    thr = 255
    while thr > 0 and above + hist[thr] < n:
        above += hist[thr]
        thr -= 1
    gw = -(-w // s)
    acc = np.zeros(6)
    for k in range(nch):
        if cmax[k] < thr:
            continue
        for q in range(k * TOP_CHUNK, min(k * TOP_CHUNK + TOP_CHUNK, m)):
            d = dark[q]
            if d >= thr:
                off = 0 if d > thr else 3
                y0 = (q // gw) * s
                x0 = (q % gw) * s
                y1 = min(y0 + s, h)
                x1 = min(x0 + s, w)
                s0 = 0
                s1 = 0
                s2 = 0
                for y in range(y0, y1):
                    for x in range(x0, x1):
                        i = (y * w + x) * 3
                        s0 += img[i]
                        s1 += img[i + 1]
                        s2 += img[i + 2]
                inv = 1.0 / np.float64(np.float32((y1 - y0) * (x1 - x0) * 255.0))
                acc[off] += s0 * inv
                acc[off + 1] += s1 * inv
                acc[off + 2] += s2 * inv
    take = (n - above) / hist[thr]
    for c in range(3):
        out[c] = (acc[c] + acc[3 + c] * take) / n


@nb.njit(parallel=True, **JIT_FAST)
def block_mean_norm_min(eroded, inv_a, h, w, s, gh, gw, out):  # pragma: no cover - compiled
    """Block means of ``min_c E_c inv_a_c``: the dark channel of ``I / A``
    (``= min_c erode(I_c) / A_c``, erosion commuting with positive scaling and the
    channel minimum) area-pooled onto the grid, float32 (gh*gw)."""
    ia0 = inv_a[0]
    ia1 = inv_a[1]
    ia2 = inv_a[2]
    for gi in nb.prange(gh):
        y0 = gi * s
        y1 = min(y0 + s, h)
        rowsum = np.zeros(w, np.float32)
        for y in range(y0, y1):
            re = eroded[y * w * 3 : (y + 1) * w * 3]
            for x in range(w):
                rowsum[x] += min(
                    np.float32(re[3 * x]) * ia0, min(np.float32(re[3 * x + 1]) * ia1, np.float32(re[3 * x + 2]) * ia2)
                )
        o = out[gi * gw : (gi + 1) * gw]
        pool_plane(rowsum, w, s, o)  # (a short loop per block took 0.35 ms at 1080p on 1 thread, this 0.21)
        for gj in range(gw):
            o[gj] /= np.float32((y1 - y0) * (min(gj * s + s, w) - gj * s))
