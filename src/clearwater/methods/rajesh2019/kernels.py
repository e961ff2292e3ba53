"""The thesis pipeline's own fused kernels (numba): the per-channel histogram, the
frame's extremes, Eq. 6.1's stretch on uint8, the stretch, blur, unsharp combine and
pooling in one read of the frame, and the colour correction's 3x3 on linear light.
Options and indexing as in :mod:`clearwater.ops._jit`."""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ...ops._grid_pooling import add_luma_squares, add_pooled, pool_2x2, pool_3x3, pool_block_row
from ...ops._jit import JIT, JIT_FAST

__all__ = [
    "FUSED_BLUR_TAPS",
    "StretchSharpenPool",
    "affine_u8",
    "channel_extremes",
    "colour_matrix_u8",
    "histogram3",
    "stretch_sharpen_pool",
]


class StretchSharpenPool(NamedTuple):
    """The arguments of :func:`stretch_sharpen_pool` before the bands, with the kernel's
    names, in its order: ``stretch_sharpen_pool(*job, band_lo, band_hi, within)``."""

    img: np.ndarray  #: the frame I, interleaved RGB uint8, flat
    dst: np.ndarray  #: S, the same layout
    h: int  #: the frame's rows
    w: int  #: its columns
    s: int  #: the dark grid's block side (the minima's grid)
    gh: int  #: its rows
    gw: int  #: its columns
    f: int  #: dark-grid cells per cell of the guide's grid along each axis
    grow: np.ndarray  #: the stretch ``P = gain I + offset``: the gain per channel, repeated along a row (float32, 3 w)
    orow: np.ndarray  #: the offset, the same
    taps: np.ndarray  #: the blur's 7 symmetric taps (float32)
    amount: np.float32  #: the unsharp mask's gain
    threshold: np.float32  #: its threshold, 0..255 scale
    graysum: np.ndarray  #: out: the guide's sums on the coarse grid (:class:`~clearwater.ops.grid_dehaze.FirstPass`)
    bmin: np.ndarray  #: out: S's minima on the dark grid
    gray2sum: np.ndarray  #: out: the squared guide's sums on the coarse grid
    nbands: int  #: bands of coarse grid rows the frame is split into


@nb.njit(parallel=True, **JIT)
def histogram3(img, h, w, hist):  # pragma: no cover - compiled
    """Per-channel histograms of an interleaved RGB uint8 buffer into ``hist`` (nchunks, 768)."""
    nchunks = hist.shape[0]
    rows = (h + nchunks - 1) // nchunks
    for k in nb.prange(nchunks):
        h0 = hist[k, 0:256]
        h1 = hist[k, 256:512]
        h2 = hist[k, 512:768]
        for y in range(k * rows, min(h, (k + 1) * rows)):
            r = img[y * w * 3 : (y + 1) * w * 3]
            for x in range(w):
                h0[r[3 * x]] += 1
                h1[r[3 * x + 1]] += 1
                h2[r[3 * x + 2]] += 1


@nb.njit(**JIT_FAST)
def channel_extremes(img, n3, lo, hi):  # pragma: no cover - compiled
    """Per channel ``c``: ``lo[c]`` the minimum and ``hi[c]`` the maximum of ``img[3k + c]``
    (an interleaved uint8 array of 3 channels, a multiple of the row length ``n3``,
    itself a multiple of 3). Row by row into per-column extremes (contiguous: they
    vectorise), then each channel's columns. Of a 1080p frame: 0.23 ms, one thread."""
    rmin = img[:n3].copy()
    rmax = img[:n3].copy()
    for r in range(1, img.shape[0] // n3):
        row = img[r * n3 : (r + 1) * n3]
        for i in range(n3):
            v = row[i]
            rmin[i] = min(rmin[i], v)
            rmax[i] = max(rmax[i], v)
    for c in range(3):
        a = np.uint8(255)
        b = np.uint8(0)
        for x in range(n3 // 3):
            a = min(a, rmin[3 * x + c])
            b = max(b, rmax[3 * x + c])
        lo[c] = a
        hi[c] = b


@nb.njit(parallel=True, **JIT_FAST)
def affine_u8(src, dst, n3, grow, orow):  # pragma: no cover - compiled
    """``dst = clip(rint(grow * src + orow), 0, 255)`` over rows of ``n3`` interleaved
    uint8 values (``grow``, ``orow``: per-channel gains and offsets repeated along a row,
    so that the loop is contiguous and vectorises), rounding half up. Eq. 6.1 on uint8,
    parallel over rows (``cv2.transform`` runs on one thread: 4.7 ms at 4K)."""
    half = np.float32(0.5)
    lo = np.float32(0.0)
    hi = np.float32(255.0)
    for y in nb.prange(src.shape[0] // n3):
        rs = src[y * n3 : (y + 1) * n3]
        rd = dst[y * n3 : (y + 1) * n3]
        for i in range(n3):
            rd[i] = np.uint8(np.int32(min(max(np.float32(rs[i]) * grow[i] + orow[i], lo), hi) + half))


@nb.njit(**JIT_FAST)
def _stretch_row(img, y, n3, grow, orow, out):  # pragma: no cover - compiled
    """Row ``y`` of the stretched frame on the 0..255 scale, unrounded (float32):
    ``clip(grow * I + orow, 0, 255)``."""
    lo = np.float32(0.0)
    hi = np.float32(255.0)
    ri = img[y * n3 : (y + 1) * n3]
    for i in range(n3):
        out[i] = min(max(np.float32(ri[i]) * grow[i] + orow[i], lo), hi)


@nb.njit(inline="always", **JIT_FAST)
def _reflect101(i, n):  # pragma: no cover - compiled
    """OpenCV's BORDER_REFLECT_101 index for ``-n < i < 2n - 1`` (one reflection)."""
    if i < 0:
        i = -i
    if i >= n:
        i = 2 * n - 2 - i
    return i


#: Taps of the blur :func:`stretch_sharpen_pool` computes (``2 R + 1``, R = 3: the
#: Gaussian of the unsharp mask for sigma in (2/3, 1], the default 1).
FUSED_BLUR_TAPS = 7


@nb.njit(parallel=True, **JIT_FAST)
def stretch_sharpen_pool(
    img,
    dst,
    h,
    w,
    s,
    gh,
    gw,
    f,
    grow,
    orow,
    taps,
    amount,
    threshold,
    graysum,
    bmin,
    gray2sum,
    nbands,
    band_lo,
    band_hi,
    within,
):  # pragma: no cover
    """Eq. 6.1 stretch, Gaussian blur, unsharp combine and pooling onto the grid, in one
    read of the frame and one write of ``S``.

    ``P = clip(grow I + orow, 0, 255)`` (float32, not rounded, as the reference blurs
    it), ``B`` its separable blur by the 7 symmetric ``taps`` (BORDER_REFLECT_101 as
    OpenCV; needs ``h, w > 3``), then ``S`` and the block statistics exactly as
    :func:`sharpen_and_pool` computes them from ``P`` and ``B`` (the minima on the ``s``
    grid, the guide's sums on the ``f`` times coarser one). Each of ``nbands``
    bands of coarse grid rows keeps the 7 stretched rows around the current one in a ring
    (L2-resident) and the vertical pass of the current row in an L1 buffer, so the
    frame-sized P and B of the three-pass chain (stretch, ``sepFilter2D``, combine) are
    never written. A band recomputes 3 rows of P at each end; a call works bands
    ``band_lo .. band_hi - 1`` of the ``nbands`` (all of them: 0, nbands), so that two
    threads can share the bands as they come free. The taps are written out:
    with a loop over them (any radius) the row buffers were read and written once per
    tap and the pass took 11.3 ms at 1080p on one thread; unrolled, 7.4 (the chain 8.7).

    ``within``: the caller knows that every value of the frame lies within the stretch's
    limits (they are its own extremes, Eq. 6.1), so that the stretch does not clip and
    is affine on the whole frame: then ``B = grow blur(I) + orow`` (the blur is linear),
    the vertical pass reads the frame's uint8 rows (L1-resident) and no ring of float
    rows is kept (1080p, alternated in one process, min ms: 5.7-6.9 -> 5.1-5.4 on 1
    thread, 3.6 -> 3.0 on 2). The same values up to float32 rounding: at 1080p 69 of 6.2
    million values moved, by the threshold's gate. A stream's smoothed limits may clip:
    it passes False.
    """
    n3 = w * 3
    K = 7
    half = np.float32(0.5)
    lo = np.float32(0.0)
    hi = np.float32(255.0)
    k0, k1, k2, k3 = taps[3], taps[4], taps[5], taps[6]
    ghc = -(-gh // f)
    gwc = -(-gw // f)
    for band in nb.prange(band_lo, band_hi):
        ci0 = (band * ghc) // nbands
        ci1 = ((band + 1) * ghc) // nbands
        if ci1 <= ci0:
            continue
        gi0 = ci0 * f  # (a band owns whole coarse rows: no other band adds to its guide sums)
        gi1 = min(ci1 * f, gh)
        graysum[ci0 * gwc : ci1 * gwc] = 0
        gray2sum[ci0 * gwc : ci1 * gwc] = 0
        fine = np.empty((3, gw), np.float32)  # one row of the fine grid's luma sums, their squares; scratch
        ya = gi0 * s
        yb = min(gi1 * s, h)
        base = ya - 3  # the ring slot of row yy is (yy - base) % K, never negative
        ring = np.empty(1 if within else K * n3, np.float32)  # (the within form keeps no ring)
        vp = np.empty(n3 + 18, np.float32)  # the vertical pass, 3 reflected pixels each side
        rowsum = np.zeros(n3, np.uint16)
        rowmin = np.full(n3, 255, np.uint8)
        rowsq = np.zeros(w, np.float32)
        scratch8 = np.empty((2, n3), np.uint8)
        scratch16 = np.empty((2, n3), np.uint16)
        sums = np.empty(gw * 3, np.uint16)
        lsq = np.empty(w, np.float32)
        bsum3 = np.empty(gw * 3, np.float32)
        if not within:
            for yy in range(ya - 3, ya + 3):
                o = ((yy - base) % K) * n3
                _stretch_row(img, _reflect101(yy, h), n3, grow, orow, ring[o : o + n3])
        # within: the vertical passes of two rows at once, from the 8 rows they read, each
        # uint8 row converted once for both (1080p: the pass alone on one thread, min
        # 5.3-5.6 -> 5.1-5.2 ms; the frame on 2 threads, alternated, 4-4.5 % faster on a
        # busy machine, 0-1 % on a quiet one)
        vp2 = np.empty(n3 + 18 if within else 1, np.float32)
        pending = False  # vp2 holds this row's vertical pass already
        for y in range(ya, yb):
            cur = vp
            if within:
                ic = img[y * n3 : (y + 1) * n3]
                pc = ring[0:1]  # (not read: P is formed in the combine)
                if pending:
                    cur = vp2
                    pending = False
                else:
                    vc = vp[9 : 9 + n3]
                    q0 = _reflect101(y - 3, h) * n3
                    q1 = _reflect101(y - 2, h) * n3
                    q2 = _reflect101(y - 1, h) * n3
                    q4 = _reflect101(y + 1, h) * n3
                    q5 = _reflect101(y + 2, h) * n3
                    q6 = _reflect101(y + 3, h) * n3
                    i0 = img[q0 : q0 + n3]
                    i1 = img[q1 : q1 + n3]
                    i2 = img[q2 : q2 + n3]
                    i4 = img[q4 : q4 + n3]
                    i5 = img[q5 : q5 + n3]
                    i6 = img[q6 : q6 + n3]
                    q7 = _reflect101(y + 4, h) * n3
                    i7 = img[q7 : q7 + n3]
                    vn = vp2[9 : 9 + n3]
                    for i in range(n3):  # the blur of I here; of P = grow I + orow in the combine
                        a0 = np.float32(i0[i])
                        a1 = np.float32(i1[i])
                        a2 = np.float32(i2[i])
                        a3 = np.float32(ic[i])
                        a4 = np.float32(i4[i])
                        a5 = np.float32(i5[i])
                        a6 = np.float32(i6[i])
                        a7 = np.float32(i7[i])
                        vc[i] = k0 * a3 + k1 * (a2 + a4) + k2 * (a1 + a5) + k3 * (a0 + a6)
                        vn[i] = k0 * a4 + k1 * (a3 + a5) + k2 * (a2 + a6) + k3 * (a1 + a7)
                    pending = y + 1 < yb  # (a band's odd last row: the next row's pass unused)
            else:
                vc = vp[9 : 9 + n3]
                ic = img[y * n3 : (y + 1) * n3]
                o = ((y + 3 - base) % K) * n3
                _stretch_row(img, _reflect101(y + 3, h), n3, grow, orow, ring[o : o + n3])
                o0 = ((y - 3 - base) % K) * n3
                o1 = ((y - 2 - base) % K) * n3
                o2 = ((y - 1 - base) % K) * n3
                o3 = ((y - base) % K) * n3
                o4 = ((y + 1 - base) % K) * n3
                o5 = ((y + 2 - base) % K) * n3
                o6 = ((y + 3 - base) % K) * n3
                p0 = ring[o0 : o0 + n3]
                p1 = ring[o1 : o1 + n3]
                p2 = ring[o2 : o2 + n3]
                pc = ring[o3 : o3 + n3]
                p4 = ring[o4 : o4 + n3]
                p5 = ring[o5 : o5 + n3]
                p6 = ring[o6 : o6 + n3]
                for i in range(n3):
                    vc[i] = k0 * pc[i] + k1 * (p2[i] + p4[i]) + k2 * (p1[i] + p5[i]) + k3 * (p0[i] + p6[i])
            vc = cur[9 : 9 + n3]
            for k in range(1, 4):  # pixel -k is pixel k, pixel w-1+k is pixel w-1-k
                for c in range(3):
                    cur[3 * (3 - k) + c] = cur[3 * (3 + k) + c]
                    cur[3 * (w + 2 + k) + c] = cur[3 * (w + 2 - k) + c]
            va = cur[0:n3]
            vb = cur[3 : 3 + n3]
            vq = cur[6 : 6 + n3]
            vd = cur[12 : 12 + n3]
            ve = cur[15 : 15 + n3]
            vf = cur[18 : 18 + n3]
            rd = dst[y * n3 : (y + 1) * n3]
            for i in range(n3):
                b = k0 * vc[i] + k1 * (vq[i] + vd[i]) + k2 * (vb[i] + ve[i]) + k3 * (va[i] + vf[i])
                if within:  # (loop-invariant: LLVM makes two loops of it)
                    v = min(max(np.float32(ic[i]) * grow[i] + orow[i], lo), hi)
                    b = b * grow[i] + orow[i]
                else:
                    v = pc[i]
                d = v - b
                rd[i] = np.uint8(np.int32(min(max(v + np.float32(abs(d) >= threshold) * amount * d, lo), hi) + half))
            if s == 2:  # the usual dark grid: statistics from the block's two rows at its end
                if y % 2 == 1 or y == h - 1:
                    gi = y // 2
                    pool_2x2(
                        dst[2 * gi * n3 : (2 * gi + 1) * n3],
                        rd,
                        y % 2 == 1,
                        w,
                        gw,
                        bmin[gi * gw * 3 : (gi + 1) * gw * 3],
                        fine[0],
                        fine[1],
                    )
                    ci = gi // f
                    add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
            elif s == 3:  # the 4K dark grid: the same from the block's three rows
                if y % 3 == 2 or y == h - 1:
                    gi = y // 3
                    y0 = 3 * gi
                    ka = np.float32(1.0) if y >= y0 + 1 else np.float32(0.0)
                    kb = np.float32(1.0) if y >= y0 + 2 else np.float32(0.0)
                    r0 = dst[y0 * n3 : (y0 + 1) * n3]
                    ra = dst[(y0 + 1) * n3 : (y0 + 2) * n3] if ka > 0 else r0
                    rb = rd if kb > 0 else r0
                    pool_3x3(
                        r0,
                        ra,
                        rb,
                        ka,
                        kb,
                        w,
                        bmin[gi * gw * 3 : (gi + 1) * gw * 3],
                        fine[0],
                        fine[1],
                        scratch8[0][: gw * 3],
                        bsum3,
                        lsq,
                    )
                    ci = gi // f
                    add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
            else:  # any other grid: per-column accumulators over the block's rows
                for i in range(n3):
                    u = rd[i]
                    rowsum[i] += np.uint16(u)
                    rowmin[i] = min(rowmin[i], u)
                add_luma_squares(rd, w, rowsq)
                if (y + 1) % s == 0 or y == h - 1:  # the last row of grid row y // s
                    gi = y // s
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
                        scratch8,
                        scratch16,
                        sums,
                    )
                    ci = gi // f
                    add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
                    rowsum[:] = 0
                    rowmin[:] = 255
                    rowsq[:] = 0


@nb.njit(parallel=True, **JIT_FAST)
def colour_matrix_u8(src, out, h, w, mat, dec8, enc):  # pragma: no cover - compiled
    """``out = enc[rint(clip(mat @ dec8[src], 0, 1) * (len(enc)-1))]``: a 3x3 on linear
    light of an sRGB uint8 frame (``dec8`` the 256-entry decoding table)."""
    ne = np.float32(enc.shape[0] - 1)
    half = np.float32(0.5)
    zero = np.float32(0.0)
    one = np.float32(1.0)
    m0, m1, m2, m3, m4, m5, m6, m7, m8 = mat[0], mat[1], mat[2], mat[3], mat[4], mat[5], mat[6], mat[7], mat[8]
    for y in nb.prange(h):
        rs = src[y * w * 3 : (y + 1) * w * 3]
        ro = out[y * w * 3 : (y + 1) * w * 3]
        for x in range(w):
            l0 = dec8[rs[3 * x]]
            l1 = dec8[rs[3 * x + 1]]
            l2 = dec8[rs[3 * x + 2]]
            o0 = min(max(m0 * l0 + m1 * l1 + m2 * l2, zero), one)
            o1 = min(max(m3 * l0 + m4 * l1 + m5 * l2, zero), one)
            o2 = min(max(m6 * l0 + m7 * l1 + m8 * l2, zero), one)
            ro[3 * x] = enc[np.uint64(o0 * ne + half)]
            ro[3 * x + 1] = enc[np.uint64(o1 * ne + half)]
            ro[3 * x + 2] = enc[np.uint64(o2 * ne + half)]
