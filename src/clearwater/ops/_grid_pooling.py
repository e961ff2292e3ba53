"""Pooling an interleaved RGB uint8 frame onto grids of blocks (numba): per-channel
minima, maxima and sums, the luma's sums and its squares' sums, in one read of the frame.

The grid: block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``
(clipped at the far edges); its centre is pixel ``i*s + (s-1)/2``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._jit import JIT_FAST, LB, LG, LR

__all__ = [
    "add_luma_squares",
    "add_pooled",
    "block_min_sums",
    "grid_means",
    "pool_2x2",
    "pool_3x3",
    "pool_block_row",
    "pool_columns",
    "pool_plane",
    "sharpen_and_pool",
]


@nb.njit(inline="always", **JIT_FAST)
def _combine(kind, a, b):  # pragma: no cover - compiled
    if kind == 0:
        return min(a, b)
    if kind == 1:
        return max(a, b)
    return a + b


@nb.njit(**JIT_FAST)
def _halve(src, dst, pairs, kind):  # pragma: no cover - compiled
    """``dst[3j + c] = combine(src[6j + c], src[6j + 3 + c])`` for ``j < pairs``: adjacent
    pixels of an interleaved row combined. Unsigned index arithmetic: with it the loop
    vectorises (5.7x faster than signed ``3 * j`` indices)."""
    u1, u2, u3, u4, u5, u6 = np.uint64(1), np.uint64(2), np.uint64(3), np.uint64(4), np.uint64(5), np.uint64(6)
    for j in range(pairs):
        q = np.uint64(j)
        b = q * u6
        o = q * u3
        dst[o] = _combine(kind, src[b], src[b + u3])
        dst[o + u1] = _combine(kind, src[b + u1], src[b + u4])
        dst[o + u2] = _combine(kind, src[b + u2], src[b + u5])


@nb.njit(**JIT_FAST)
def pool_columns(acc, w, s, out, kind, t1, t2):  # pragma: no cover - compiled
    """Reduce an interleaved row of per-column accumulators ``acc`` (3 w) over each
    block's ``s`` columns into ``out`` (3 gw): ``kind`` 0 min, 1 max, 2 sum. For a power
    of two ``s``, by repeated halving (``t1``, ``t2``: scratch rows, 3 w each); else
    block by block. The last block may be narrower."""
    nf = w // s
    if s > 1 and (s & (s - 1)) == 0 and nf > 0:
        width = nf * s
        src = acc
        flip = 0
        while width > 2 * nf:
            dst = t1 if flip == 0 else t2
            _halve(src, dst, width // 2, kind)
            src = dst
            flip ^= 1
            width //= 2
        _halve(src, out, nf, kind)
    elif s == 3:  # (the 4K dark grid) unrolled, unsigned indices: vectorised
        u1, u2, u3, u4, u5, u6, u7, u8, u9 = (
            np.uint64(1),
            np.uint64(2),
            np.uint64(3),
            np.uint64(4),
            np.uint64(5),
            np.uint64(6),
            np.uint64(7),
            np.uint64(8),
            np.uint64(9),
        )
        for j in range(nf):
            uj = np.uint64(j)
            q = uj * u9
            o = uj * u3
            out[o] = _combine(kind, acc[q], _combine(kind, acc[q + u3], acc[q + u6]))
            out[o + u1] = _combine(kind, acc[q + u1], _combine(kind, acc[q + u4], acc[q + u7]))
            out[o + u2] = _combine(kind, acc[q + u2], _combine(kind, acc[q + u5], acc[q + u8]))
    else:
        for gj in range(nf):
            x0 = gj * s
            v0, v1, v2 = acc[3 * x0], acc[3 * x0 + 1], acc[3 * x0 + 2]
            for x in range(x0 + 1, x0 + s):
                v0 = _combine(kind, v0, acc[3 * x])
                v1 = _combine(kind, v1, acc[3 * x + 1])
                v2 = _combine(kind, v2, acc[3 * x + 2])
            out[3 * gj], out[3 * gj + 1], out[3 * gj + 2] = v0, v1, v2
    if nf * s < w:
        x0 = nf * s
        v0, v1, v2 = acc[3 * x0], acc[3 * x0 + 1], acc[3 * x0 + 2]
        for x in range(x0 + 1, w):
            v0 = _combine(kind, v0, acc[3 * x])
            v1 = _combine(kind, v1, acc[3 * x + 1])
            v2 = _combine(kind, v2, acc[3 * x + 2])
        out[3 * nf], out[3 * nf + 1], out[3 * nf + 2] = v0, v1, v2


@nb.njit(**JIT_FAST)
def pool_plane(acc, w, s, out):  # pragma: no cover - compiled
    """``out[j]`` = the sum of ``acc`` over columns ``j*s .. j*s+s-1`` (one channel; the
    last block may be narrower). One strided pass per column offset: the loop over the
    blocks vectorises (a short loop per block cost 2 ms a 1080p frame)."""
    nf = w // s
    us = np.uint64(s)
    for j in range(nf):
        out[j] = acc[np.uint64(j) * us]
    for k in range(1, s):
        uk = np.uint64(k)
        for j in range(nf):
            out[j] += acc[np.uint64(j) * us + uk]
    if nf * s < w:
        v = np.float32(0.0)
        for x in range(nf * s, w):
            v += acc[x]
        out[nf] = v


@nb.njit(**JIT_FAST)
def _stats_3x3(r0, r1, r2, k1, k2, w, bmin_row, bmax_row, bsum_row):  # pragma: no cover - compiled
    """The per-channel minimum, maximum and sum of each 3 x 3 block from the block row's
    three interleaved rows (for :func:`pool_3x3`); a last block row of fewer rows
    repeats ``r0`` with weight ``k1`` / ``k2`` 0 in the sums (the minimum and maximum are
    unchanged by a repeated row): the three rows combined element by element (contiguous,
    vectorised; integer sums), then each block's three columns. 4K, one thread: 16.2 ms by
    the per-column accumulators, 6.0 (the 2 px grid's 2x2 path: 3.2)."""
    n3 = w * 3
    tmin = np.empty(n3, np.uint8)
    tmax = np.empty(n3, np.uint8)
    tsum = np.empty(n3, np.uint16)  # integer sums (at most 765): twice the lanes of float32
    m1 = np.uint16(1) if k1 > 0 else np.uint16(0)
    m2 = np.uint16(1) if k2 > 0 else np.uint16(0)
    for i in range(n3):
        a, b, d = r0[i], r1[i], r2[i]
        tmin[i] = min(a, min(b, d))
        tmax[i] = max(a, max(b, d))
        tsum[i] = np.uint16(a) + m1 * np.uint16(b) + m2 * np.uint16(d)
    pool_columns(tmin, w, 3, bmin_row, 0, tmin, tmin)  # (the scratch rows are not used for 3 columns)
    pool_columns(tmax, w, 3, bmax_row, 1, tmax, tmax)
    sums = np.empty(bsum_row.shape[0], np.uint16)
    pool_columns(tsum, w, 3, sums, 2, tsum, tsum)
    for q in range(sums.shape[0]):
        bsum_row[q] = np.float32(sums[q])


@nb.njit(**JIT_FAST)
def pool_block_row(
    rowmin, rowsum, rowsq, w, s, gw, bmin_row, graysum_row, gray2_row, scratch8, scratch16, sums
):  # pragma: no cover
    """One row of grid blocks from per-column accumulators over the block's rows: the
    per-channel minimum (``bmin_row``, 3 gw uint8), the luma of the per-channel sums
    (``graysum_row``, gw float32; the sums are exact in uint16 for ``s <= 16``) and the
    sum of the squared luma (``gray2_row``, from the per-column ``rowsq``).
    Scratch from the caller: ``scratch8`` (2, 3 w) uint8, ``scratch16`` (2, 3 w) uint16,
    ``sums`` (3 gw) uint16 (allocating them per block row cost 0.5 ms a 1080p frame)."""
    u1, u2, u3 = np.uint64(1), np.uint64(2), np.uint64(3)
    pool_columns(rowmin, w, s, bmin_row, 0, scratch8[0], scratch8[1])
    pool_columns(rowsum, w, s, sums, 2, scratch16[0], scratch16[1])
    for gj in range(gw):
        q = np.uint64(gj) * u3
        graysum_row[gj] = LR * np.float32(sums[q]) + LG * np.float32(sums[q + u1]) + LB * np.float32(sums[q + u2])
    pool_plane(rowsq, w, s, gray2_row)


@nb.njit(inline="always", **JIT_FAST)
def add_luma_squares(row, w, rowsq):  # pragma: no cover - compiled
    """``rowsq[x] += luma(row pixel x)^2`` (0..255 scale) for an interleaved uint8 row."""
    for x in range(w):
        g = LR * np.float32(row[3 * x]) + LG * np.float32(row[3 * x + 1]) + LB * np.float32(row[3 * x + 2])
        rowsq[x] += g * g


@nb.njit(**JIT_FAST)
def add_pooled(fine, f, gsum, gsq):  # pragma: no cover - compiled
    """Adds one row of the fine grid's luma sums (``fine[0]``) and squared-luma sums
    (``fine[1]``) onto the coarse grid's row ``gsum``, ``gsq``, ``f`` fine cells to a
    coarse one (``fine[2]``: scratch)."""
    n = fine.shape[1]
    m = gsum.shape[0]
    t = fine[2][:m]
    pool_plane(fine[0], n, f, t)
    for j in range(m):
        gsum[j] += t[j]
    pool_plane(fine[1], n, f, t)
    for j in range(m):
        gsq[j] += t[j]


@nb.njit(**JIT_FAST)
def pool_2x2(r0, r1, two_rows, w, gw, bmin_row, graysum_row, gray2_row):  # pragma: no cover - compiled
    """The block statistics of :func:`pool_block_row` for 2 x 2 blocks straight from
    the block's two interleaved uint8 rows ``r0``, ``r1`` (a last block of one row:
    ``two_rows`` False, ``r1`` = ``r0``, each statistic over that row only): no
    per-column accumulators to update on every row (the fused first pass at 1080p, one
    thread: 8.6 -> 6.9 ms, alternated in one process)."""
    u1, u2, u3, u4, u5, u6 = np.uint64(1), np.uint64(2), np.uint64(3), np.uint64(4), np.uint64(5), np.uint64(6)
    keep = np.float32(1.0) if two_rows else np.float32(0.0)
    nf = w // 2
    for j in range(nf):
        uj = np.uint64(j)
        q = uj * u6
        o = uj * u3
        a0, a1, a2 = np.float32(r0[q]), np.float32(r0[q + u1]), np.float32(r0[q + u2])
        b0, b1, b2 = np.float32(r0[q + u3]), np.float32(r0[q + u4]), np.float32(r0[q + u5])
        c0, c1, c2 = np.float32(r1[q]), np.float32(r1[q + u1]), np.float32(r1[q + u2])
        d0, d1, d2 = np.float32(r1[q + u3]), np.float32(r1[q + u4]), np.float32(r1[q + u5])
        bmin_row[o] = np.uint8(min(min(a0, b0), min(c0, d0)))
        bmin_row[o + u1] = np.uint8(min(min(a1, b1), min(c1, d1)))
        bmin_row[o + u2] = np.uint8(min(min(a2, b2), min(c2, d2)))
        ga = LR * a0 + LG * a1 + LB * a2
        gb = LR * b0 + LG * b1 + LB * b2
        gc = LR * c0 + LG * c1 + LB * c2
        gd = LR * d0 + LG * d1 + LB * d2
        graysum_row[j] = ga + gb + keep * (gc + gd)
        gray2_row[j] = ga * ga + gb * gb + keep * (gc * gc + gd * gd)
    if nf * 2 < w:  # a last block of one column
        x = 3 * (w - 1)
        for c in range(3):
            bmin_row[3 * nf + c] = min(r0[x + c], r1[x + c])
        ga = LR * np.float32(r0[x]) + LG * np.float32(r0[x + 1]) + LB * np.float32(r0[x + 2])
        gc = LR * np.float32(r1[x]) + LG * np.float32(r1[x + 1]) + LB * np.float32(r1[x + 2])
        graysum_row[nf] = ga + keep * gc
        gray2_row[nf] = ga * ga + keep * gc * gc


@nb.njit(**JIT_FAST)
def pool_3x3(
    r0, r1, r2, k1, k2, w, bmin_row, graysum_row, gray2_row, bmax_row, bsum_row, lsq
):  # pragma: no cover - compiled
    """The block statistics of :func:`pool_block_row` for 3 x 3 blocks straight from the
    block's three interleaved uint8 rows (the 3 px dark grid at 4K): the per-channel
    minimum and sums by :func:`_stats_3x3` (a last block row of fewer rows repeats ``r0``
    with weight ``k1`` / ``k2`` 0), the luma of the sums, and the squared luma per pixel
    summed over each block's three columns. No per-column accumulators to update on every
    row (as the 2 x 2 case, :func:`pool_2x2`). ``bmax_row``, ``bsum_row`` (3 gw) and
    ``lsq`` (w): scratch from the caller."""
    _stats_3x3(r0, r1, r2, k1, k2, w, bmin_row, bmax_row, bsum_row)
    for x in range(w):
        g0 = LR * np.float32(r0[3 * x]) + LG * np.float32(r0[3 * x + 1]) + LB * np.float32(r0[3 * x + 2])
        g1 = LR * np.float32(r1[3 * x]) + LG * np.float32(r1[3 * x + 1]) + LB * np.float32(r1[3 * x + 2])
        g2 = LR * np.float32(r2[3 * x]) + LG * np.float32(r2[3 * x + 1]) + LB * np.float32(r2[3 * x + 2])
        lsq[x] = g0 * g0 + k1 * (g1 * g1) + k2 * (g2 * g2)
    gw = graysum_row.shape[0]
    for j in range(gw):
        graysum_row[j] = LR * bsum_row[3 * j] + LG * bsum_row[3 * j + 1] + LB * bsum_row[3 * j + 2]
    pool_plane(lsq, w, 3, gray2_row)


@nb.njit(parallel=True, **JIT_FAST)
def block_min_sums(img, h, w, s, gwd, f, bmin, wsum):  # pragma: no cover - compiled
    """Of an interleaved RGB uint8 frame, per channel: the minimum of each ``s x s`` block
    (``bmin``, uint8, ghd*gwd*3) and the sum of each ``(s f) x (s f)`` block (``wsum``,
    float32, exact: integer accumulators; gh2*gw2*3), the far blocks clipped, in one read
    of the frame: per-column accumulators over the rows (contiguous: they vectorise), then
    :func:`pool_columns` over each block's columns. The statistics of the grid estimate:
    the dark channel's minima and the white's block sums. (It took the minimum, maximum
    and sum of every ``s x s`` block before: a frame-sized float32 grid of sums at 1080p,
    written, then summed again onto the white's grid.)"""
    n3 = w * 3
    ghd = bmin.shape[0] // (gwd * 3)
    sw = s * f
    gh2 = -(-h // sw)
    gw2 = wsum.shape[0] // (gh2 * 3)
    for ci in nb.prange(gh2):
        rsum = np.zeros(n3, np.uint16)  # (at most s f rows of 255: exact for s f <= 257; twice the lanes of uint32)
        rmin = np.empty(n3, np.uint8)
        t8a = np.empty(n3, np.uint8)
        t8b = np.empty(n3, np.uint8)
        for gi in range(ci * f, min(ci * f + f, ghd)):
            y0 = gi * s
            r = img[y0 * n3 : (y0 + 1) * n3]
            for i in range(n3):
                rmin[i] = r[i]
                rsum[i] += np.uint16(r[i])
            for y in range(y0 + 1, min(y0 + s, h)):
                r = img[y * n3 : (y + 1) * n3]
                for i in range(n3):
                    rmin[i] = min(rmin[i], r[i])
                    rsum[i] += np.uint16(r[i])
            pool_columns(rmin, w, s, bmin[gi * gwd * 3 : (gi + 1) * gwd * 3], 0, t8a, t8b)
        wide = np.empty(n3, np.uint32)  # the column sums need more than 16 bits
        for i in range(n3):
            wide[i] = np.uint32(rsum[i])
        t32a = np.empty(n3, np.uint32)
        t32b = np.empty(n3, np.uint32)
        sums = np.empty(gw2 * 3, np.uint32)
        pool_columns(wide, w, sw, sums, 2, t32a, t32b)
        o = wsum[ci * gw2 * 3 : (ci + 1) * gw2 * 3]
        for q in range(gw2 * 3):
            o[q] = np.float32(sums[q])


@nb.njit(parallel=True, **JIT_FAST)
def sharpen_and_pool(
    src, blur, dst, h, w, s, gh, gw, f, amount, threshold, sharpen, graysum, bmin, gray2sum
):  # pragma: no cover
    """Unsharp combine and pooling onto the grids in one pass.

    ``S = clip(rint(P + amount (P - B)))`` where ``|P - B| >= threshold`` else ``P``
    (written to ``dst``); when ``sharpen`` is False, ``S = P`` and nothing is written.
    ``bmin`` (uint8, gh*gw*3) gets the minimum of each channel of ``S`` over each block of
    the ``s`` grid (the min-pooled input of the grid dark channel). Per block of the
    ``f`` times coarser grid (the guided filter's, ceil(gh/f) x ceil(gw/f)), ``graysum``
    gets the sum of the luma of ``S`` (0..255 scale: the subsampled guide of the fast
    guided filter) and ``gray2sum`` the sum of its square (the guide's variance inside a
    block, which block means lose: with it the grid guided filter's ``var(I)`` is the
    full-resolution one).
    """
    half = np.float32(0.5)
    lo = np.float32(0.0)
    hi = np.float32(255.0)
    n3 = w * 3
    ghc = -(-gh // f)
    gwc = -(-gw // f)
    for ci in nb.prange(ghc):
        gsum = graysum[ci * gwc : (ci + 1) * gwc]
        gsq = gray2sum[ci * gwc : (ci + 1) * gwc]
        gsum[:] = 0
        gsq[:] = 0
        fine = np.empty((3, gw), np.float32)  # one row of the fine grid's luma sums, their squares; scratch
        for gi in range(ci * f, min(ci * f + f, gh)):
            y0 = gi * s
            y1 = min(y0 + s, h)
            # flat loops over the interleaved row (per-column accumulators), then the
            # per-block reductions: they vectorise; a per-pixel loop did not
            rowsum = np.zeros(n3, np.uint16)  # integer sums of uint8: they vectorise twice as wide
            rowmin = np.full(n3, 255, np.uint8)
            rowsq = np.zeros(w, np.float32)
            for y in range(y0, y1):
                rs = src[y * n3 : (y + 1) * n3]
                rbl = blur[y * n3 : (y + 1) * n3]
                rd = dst[y * n3 : (y + 1) * n3]
                if sharpen:
                    for i in range(n3):
                        v = np.float32(rs[i])
                        # branchless: the gate is 0 or 1 (data-dependent branches mispredict)
                        d = v - np.float32(rbl[i])
                        v = np.float32(
                            np.int32(min(max(v + np.float32(abs(d) >= threshold) * amount * d, lo), hi) + half)
                        )
                        u = np.uint8(v)
                        rd[i] = u
                        rowsum[i] += np.uint16(u)
                        rowmin[i] = min(rowmin[i], u)
                    add_luma_squares(rd, w, rowsq)
                else:
                    for i in range(n3):
                        u = rs[i]
                        rowsum[i] += np.uint16(u)
                        rowmin[i] = min(rowmin[i], u)
                    add_luma_squares(rs, w, rowsq)
            pool_block_row(
                rowmin,
                rowsum,
                rowsq,
                w,
                s,
                gw,
                bmin[gi * gw * 3 : (gi + 1) * gw * 3],
                fine[0],
                fine[1],
                np.empty((2, n3), np.uint8),
                np.empty((2, n3), np.uint16),
                np.empty(gw * 3, np.uint16),
            )
            add_pooled(fine, f, gsum, gsq)


@nb.njit(**JIT_FAST)
def grid_means(sums, counts, gain, offset, pmean, gray):  # pragma: no cover - compiled
    """Block means of the stretched frame from block sums of the frame:
    ``pmean[3q + c] = clip(gain_c sums[3q + c] / counts[q] + offset_c, 0, 1)`` and
    ``gray[q]`` their luma (float32)."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    g0, g1, g2 = gain[0], gain[1], gain[2]
    o0, o1, o2 = offset[0], offset[1], offset[2]
    for q in range(counts.shape[0]):
        inv = one / counts[q]
        m0 = min(max(sums[3 * q] * inv * g0 + o0, zero), one)
        m1 = min(max(sums[3 * q + 1] * inv * g1 + o1, zero), one)
        m2 = min(max(sums[3 * q + 2] * inv * g2 + o2, zero), one)
        pmean[3 * q] = m0
        pmean[3 * q + 1] = m1
        pmean[3 * q + 2] = m2
        gray[q] = LR * m0 + LG * m1 + LB * m2
