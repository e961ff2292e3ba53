"""Fused per-pixel kernels of the fast paths (numba), one pass over the frame each.

Written as PERFORMANCE.md found fast: flat 1-D indexing over contiguous buffers,
``error_model='numpy'`` (no ZeroDivisionError checks), ``nogil`` so two frames can be
in flight on two cores, ``parallel`` over rows, ``cache=True`` so the compile happens
once per machine, not per process. Neighbourhood filters stay in OpenCV
(GaussianBlur, erode, boxFilter); these kernels do everything per pixel and the
pooling onto the small grid of the fast dark channel prior.

Indexing: every array access inside a loop goes through a per-row slice indexed by
the inner ``range`` variable, or by an unsigned value (a uint8 pixel, a uint32 table
index): numba then emits no negative-index wrap-around check and LLVM vectorises the
loop. With signed computed indices (``row + 3 * x``) the same loops ran 9 times slower.

The grid: block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``
(clipped at the far edges); its centre is pixel ``i*s + (s-1)/2``.
"""

from __future__ import annotations

from .._threads import prefer_passive_omp_wait

prefer_passive_omp_wait()

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402

__all__ = [
    "histogram3",
    "channel_extremes",
    "block_min_sums",
    "sharpen_and_pool",
    "stretch_sharpen_pool",
    "affine_u8",
    "block_mean_norm_min",
    "grid_recover",
    "guide_means",
    "grid_axis",
    "gf_stack",
    "gf_coefficients",
    "gf_means",
    "recover_and_colour",
    "recover_u8",
    "colour_matrix_u8",
    "curve_polynomials",
    "encode_lut",
]

_JIT = dict(nogil=True, cache=True, error_model="numpy", fastmath=False)
#: For the per-pixel passes: lets LLVM use minss/maxss (no NaN can occur in them: every
#: input is a finite uint8 or a clamped float) instead of compare-and-branch clamps.
_JIT_FAST = dict(nogil=True, cache=True, error_model="numpy", fastmath=True)

#: Luma weights (Rec. 601) of the gray guide, as float32 for the kernels.
_LR, _LG, _LB = np.float32(0.299), np.float32(0.587), np.float32(0.114)

#: Entries of the sRGB-encoding table over linear light (1/65535 steps: at most
#: 0.05 of an 8-bit level, at the steepest part of the curve near black).
ENCODE_STEPS = 65535


#: Degree of the polynomial that replaces the sRGB decoding curve in the final pass.
CURVE_DEGREE = 6
#: Degree of each of the two pieces of the encoding polynomial, and where in
#: ``q = sqrt(x)`` the second piece takes over.
ENCODE_DEGREE = 5
ENCODE_SPLIT = 0.27


def curve_polynomials(degree: int = CURVE_DEGREE) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares polynomials (float32 coefficients, lowest order first) for the sRGB
    curve of IEC 61966-2-1 on its power segments:

    - decode (``degree + 1`` coefficients), in ``v`` on [0.04045, 1]:
      ``((v + 0.055)/1.055)^2.4``;
    - encode (``(2, ENCODE_DEGREE + 1)``), in ``q = sqrt(x)`` on
      [0.0031308^(1/2), ENCODE_SPLIT] and [ENCODE_SPLIT, 1]: ``1.055 x^(1/2.4) - 0.055``.

    The largest error is 0.0044 (decode) and 0.0060 (encode) of an 8-bit level; the
    linear segments near black are computed exactly. Table look-ups cannot be
    vectorised (gathers), these can. The encode used one polynomial in ``x^(1/4)``
    before: its two square roots were most of the encode's time (1080p, one thread:
    3.6 ms; one root and two short pieces: 2.6 ms). One polynomial in ``sqrt(x)`` needs
    degree 11 for 0.01 of a level and then loses it to float32 rounding.
    """
    from .colour_spaces import linear_to_srgb, srgb_to_linear

    v = np.linspace(0.04045, 1.0, 20001)
    dec = np.polynomial.polynomial.polyfit(v, srgb_to_linear(v), degree)
    pieces = []
    for lo, hi in ((np.sqrt(0.0031308), ENCODE_SPLIT), (ENCODE_SPLIT, 1.0)):
        q = np.linspace(lo, hi, 100001)
        pieces.append(np.polynomial.polynomial.polyfit(q, linear_to_srgb(q * q), ENCODE_DEGREE))
    return dec.astype(np.float32), np.array(pieces, np.float32)


def encode_lut(steps: int = ENCODE_STEPS) -> np.ndarray:
    """uint8 table: ``lut[k] = rint(255 * linear_to_srgb(k / steps))``."""
    from .colour_spaces import linear_to_srgb

    return np.clip(np.rint(255.0 * linear_to_srgb(np.arange(steps + 1) / steps)), 0, 255).astype(np.uint8)


@nb.njit(parallel=True, **_JIT)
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


@nb.njit(inline="always", **_JIT_FAST)
def _combine(kind, a, b):  # pragma: no cover - compiled
    if kind == 0:
        return min(a, b)
    if kind == 1:
        return max(a, b)
    return a + b


@nb.njit(**_JIT_FAST)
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


@nb.njit(**_JIT_FAST)
def _pool_columns(acc, w, s, out, kind, t1, t2):  # pragma: no cover - compiled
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
        u1, u2, u3, u4, u5, u6, u7, u8, u9 = (np.uint64(1), np.uint64(2), np.uint64(3), np.uint64(4), np.uint64(5),
                                              np.uint64(6), np.uint64(7), np.uint64(8), np.uint64(9))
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


@nb.njit(**_JIT_FAST)
def _stats_3x3(r0, r1, r2, k1, k2, w, bmin_row, bmax_row, bsum_row):  # pragma: no cover - compiled
    """The per-channel minimum, maximum and sum of each 3 x 3 block from the block row's
    three interleaved rows (for :func:`_pool_3x3`); a last block row of fewer rows
    repeats ``r0`` with weight ``k1`` / ``k2`` 0 in the sums (the minimum and maximum are unchanged by a repeated row): the three rows
    combined element by element (contiguous, vectorised; integer sums), then each
    block's three columns. 4K, one thread: 16.2 ms by the per-column accumulators, 6.0
    (the 2 px grid's 2x2 path: 3.2)."""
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
    _pool_columns(tmin, w, 3, bmin_row, 0, tmin, tmin)  # (the scratch rows are not used for 3 columns)
    _pool_columns(tmax, w, 3, bmax_row, 1, tmax, tmax)
    sums = np.empty(bsum_row.shape[0], np.uint16)
    _pool_columns(tsum, w, 3, sums, 2, tsum, tsum)
    for q in range(sums.shape[0]):
        bsum_row[q] = np.float32(sums[q])


@nb.njit(parallel=True, **_JIT_FAST)
def block_min_sums(img, h, w, s, gwd, f, bmin, wsum):  # pragma: no cover - compiled
    """Of an interleaved RGB uint8 frame, per channel: the minimum of each ``s x s`` block
    (``bmin``, uint8, ghd*gwd*3) and the sum of each ``(s f) x (s f)`` block (``wsum``,
    float32, exact: integer accumulators; gh2*gw2*3), the far blocks clipped, in one read
    of the frame: per-column accumulators over the rows (contiguous: they vectorise), then
    :func:`_pool_columns` over each block's columns. The statistics of the grid estimate:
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
            _pool_columns(rmin, w, s, bmin[gi * gwd * 3 : (gi + 1) * gwd * 3], 0, t8a, t8b)
        wide = np.empty(n3, np.uint32)  # the column sums need more than 16 bits
        for i in range(n3):
            wide[i] = np.uint32(rsum[i])
        t32a = np.empty(n3, np.uint32)
        t32b = np.empty(n3, np.uint32)
        sums = np.empty(gw2 * 3, np.uint32)
        _pool_columns(wide, w, sw, sums, 2, t32a, t32b)
        o = wsum[ci * gw2 * 3 : (ci + 1) * gw2 * 3]
        for q in range(gw2 * 3):
            o[q] = np.float32(sums[q])


@nb.njit(**_JIT_FAST)
def _pool_block_row(rowmin, rowsum, rowsq, w, s, gw, bmin_row, graysum_row, gray2_row, scratch8, scratch16, sums):  # pragma: no cover
    """One row of grid blocks from per-column accumulators over the block's rows: the
    per-channel minimum (``bmin_row``, 3 gw uint8), the luma of the per-channel sums
    (``graysum_row``, gw float32; the sums are exact in uint16 for ``s <= 16``) and the
    sum of the squared luma (``gray2_row``, from the per-column ``rowsq``).
    Scratch from the caller: ``scratch8`` (2, 3 w) uint8, ``scratch16`` (2, 3 w) uint16,
    ``sums`` (3 gw) uint16 (allocating them per block row cost 0.5 ms a 1080p frame)."""
    u1, u2, u3 = np.uint64(1), np.uint64(2), np.uint64(3)
    _pool_columns(rowmin, w, s, bmin_row, 0, scratch8[0], scratch8[1])
    _pool_columns(rowsum, w, s, sums, 2, scratch16[0], scratch16[1])
    for gj in range(gw):
        q = np.uint64(gj) * u3
        graysum_row[gj] = _LR * np.float32(sums[q]) + _LG * np.float32(sums[q + u1]) + _LB * np.float32(sums[q + u2])
    _pool_plane(rowsq, w, s, gray2_row)


@nb.njit(**_JIT_FAST)
def _pool_plane(acc, w, s, out):  # pragma: no cover - compiled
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


@nb.njit(inline="always", **_JIT_FAST)
def _add_luma_squares(row, w, rowsq):  # pragma: no cover - compiled
    """``rowsq[x] += luma(row pixel x)^2`` (0..255 scale) for an interleaved uint8 row."""
    for x in range(w):
        g = _LR * np.float32(row[3 * x]) + _LG * np.float32(row[3 * x + 1]) + _LB * np.float32(row[3 * x + 2])
        rowsq[x] += g * g


@nb.njit(parallel=True, **_JIT_FAST)
def sharpen_and_pool(src, blur, dst, h, w, s, gh, gw, f, amount, threshold, sharpen, graysum, bmin, gray2sum):  # pragma: no cover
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
                        v = np.float32(np.int32(min(max(v + np.float32(abs(d) >= threshold) * amount * d, lo), hi) + half))
                        u = np.uint8(v)
                        rd[i] = u
                        rowsum[i] += np.uint16(u)
                        rowmin[i] = min(rowmin[i], u)
                    _add_luma_squares(rd, w, rowsq)
                else:
                    for i in range(n3):
                        u = rs[i]
                        rowsum[i] += np.uint16(u)
                        rowmin[i] = min(rowmin[i], u)
                    _add_luma_squares(rs, w, rowsq)
            _pool_block_row(rowmin, rowsum, rowsq, w, s, gw, bmin[gi * gw * 3 : (gi + 1) * gw * 3], fine[0], fine[1],
                            np.empty((2, n3), np.uint8), np.empty((2, n3), np.uint16), np.empty(gw * 3, np.uint16))
            _add_pooled(fine, f, gsum, gsq)


@nb.njit(**_JIT_FAST)
def _add_pooled(fine, f, gsum, gsq):  # pragma: no cover - compiled
    """Adds one row of the fine grid's luma sums (``fine[0]``) and squared-luma sums
    (``fine[1]``) onto the coarse grid's row ``gsum``, ``gsq``, ``f`` fine cells to a
    coarse one (``fine[2]``: scratch)."""
    n = fine.shape[1]
    m = gsum.shape[0]
    t = fine[2][:m]
    _pool_plane(fine[0], n, f, t)
    for j in range(m):
        gsum[j] += t[j]
    _pool_plane(fine[1], n, f, t)
    for j in range(m):
        gsq[j] += t[j]


@nb.njit(**_JIT_FAST)
def _stretch_row(img, y, n3, grow, orow, out):  # pragma: no cover - compiled
    """Row ``y`` of the stretched frame on the 0..255 scale, unrounded (float32):
    ``clip(grow * I + orow, 0, 255)``."""
    lo = np.float32(0.0)
    hi = np.float32(255.0)
    ri = img[y * n3 : (y + 1) * n3]
    for i in range(n3):
        out[i] = min(max(np.float32(ri[i]) * grow[i] + orow[i], lo), hi)


@nb.njit(inline="always", **_JIT_FAST)
def _reflect101(i, n):  # pragma: no cover - compiled
    """OpenCV's BORDER_REFLECT_101 index for ``-n < i < 2n - 1`` (one reflection)."""
    if i < 0:
        i = -i
    if i >= n:
        i = 2 * n - 2 - i
    return i


@nb.njit(**_JIT_FAST)
def _pool_2x2(r0, r1, two_rows, w, gw, bmin_row, graysum_row, gray2_row):  # pragma: no cover - compiled
    """The block statistics of :func:`_pool_block_row` for 2 x 2 blocks straight from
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
        ga = _LR * a0 + _LG * a1 + _LB * a2
        gb = _LR * b0 + _LG * b1 + _LB * b2
        gc = _LR * c0 + _LG * c1 + _LB * c2
        gd = _LR * d0 + _LG * d1 + _LB * d2
        graysum_row[j] = ga + gb + keep * (gc + gd)
        gray2_row[j] = ga * ga + gb * gb + keep * (gc * gc + gd * gd)
    if nf * 2 < w:  # a last block of one column
        x = 3 * (w - 1)
        for c in range(3):
            bmin_row[3 * nf + c] = min(r0[x + c], r1[x + c])
        ga = _LR * np.float32(r0[x]) + _LG * np.float32(r0[x + 1]) + _LB * np.float32(r0[x + 2])
        gc = _LR * np.float32(r1[x]) + _LG * np.float32(r1[x + 1]) + _LB * np.float32(r1[x + 2])
        graysum_row[nf] = ga + keep * gc
        gray2_row[nf] = ga * ga + keep * gc * gc


@nb.njit(**_JIT_FAST)
def _pool_3x3(r0, r1, r2, k1, k2, w, bmin_row, graysum_row, gray2_row, bmax_row, bsum_row, lsq):  # pragma: no cover - compiled
    """The block statistics of :func:`_pool_block_row` for 3 x 3 blocks straight from the
    block's three interleaved uint8 rows (the 3 px dark grid at 4K): the per-channel
    minimum and sums by :func:`_stats_3x3` (a last block row of fewer rows repeats ``r0``
    with weight ``k1`` / ``k2`` 0), the luma of the sums, and the squared luma per pixel
    summed over each block's three columns. No per-column accumulators to update on every
    row (as the 2 x 2 case, :func:`_pool_2x2`). ``bmax_row``, ``bsum_row`` (3 gw) and
    ``lsq`` (w): scratch from the caller."""
    _stats_3x3(r0, r1, r2, k1, k2, w, bmin_row, bmax_row, bsum_row)
    for x in range(w):
        g0 = _LR * np.float32(r0[3 * x]) + _LG * np.float32(r0[3 * x + 1]) + _LB * np.float32(r0[3 * x + 2])
        g1 = _LR * np.float32(r1[3 * x]) + _LG * np.float32(r1[3 * x + 1]) + _LB * np.float32(r1[3 * x + 2])
        g2 = _LR * np.float32(r2[3 * x]) + _LG * np.float32(r2[3 * x + 1]) + _LB * np.float32(r2[3 * x + 2])
        lsq[x] = g0 * g0 + k1 * (g1 * g1) + k2 * (g2 * g2)
    gw = graysum_row.shape[0]
    for j in range(gw):
        graysum_row[j] = _LR * bsum_row[3 * j] + _LG * bsum_row[3 * j + 1] + _LB * bsum_row[3 * j + 2]
    _pool_plane(lsq, w, 3, gray2_row)


#: Taps of the blur :func:`stretch_sharpen_pool` computes (``2 R + 1``, R = 3: the
#: Gaussian of the unsharp mask for sigma in (2/3, 1], the default 1).
FUSED_BLUR_TAPS = 7


@nb.njit(parallel=True, **_JIT_FAST)
def stretch_sharpen_pool(img, dst, h, w, s, gh, gw, f, grow, orow, taps, amount, threshold, graysum, bmin, gray2sum, nbands,
                         band_lo, band_hi, within):  # pragma: no cover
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
                    _pool_2x2(dst[2 * gi * n3 : (2 * gi + 1) * n3], rd, y % 2 == 1, w, gw, bmin[gi * gw * 3 : (gi + 1) * gw * 3], fine[0], fine[1])
                    ci = gi // f
                    _add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
            elif s == 3:  # the 4K dark grid: the same from the block's three rows
                if y % 3 == 2 or y == h - 1:
                    gi = y // 3
                    y0 = 3 * gi
                    ka = np.float32(1.0) if y >= y0 + 1 else np.float32(0.0)
                    kb = np.float32(1.0) if y >= y0 + 2 else np.float32(0.0)
                    r0 = dst[y0 * n3 : (y0 + 1) * n3]
                    ra = dst[(y0 + 1) * n3 : (y0 + 2) * n3] if ka > 0 else r0
                    rb = rd if kb > 0 else r0
                    _pool_3x3(r0, ra, rb, ka, kb, w, bmin[gi * gw * 3 : (gi + 1) * gw * 3], fine[0], fine[1],
                              scratch8[0][: gw * 3], bsum3, lsq)
                    ci = gi // f
                    _add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
            else:  # any other grid: per-column accumulators over the block's rows
                for i in range(n3):
                    u = rd[i]
                    rowsum[i] += np.uint16(u)
                    rowmin[i] = min(rowmin[i], u)
                _add_luma_squares(rd, w, rowsq)
                if (y + 1) % s == 0 or y == h - 1:  # the last row of grid row y // s
                    gi = y // s
                    _pool_block_row(rowmin, rowsum, rowsq, w, s, gw, bmin[gi * gw * 3 : (gi + 1) * gw * 3], fine[0], fine[1],
                                    scratch8, scratch16, sums)
                    ci = gi // f
                    _add_pooled(fine, f, graysum[ci * gwc : (ci + 1) * gwc], gray2sum[ci * gwc : (ci + 1) * gwc])
                    rowsum[:] = 0
                    rowmin[:] = 255
                    rowsq[:] = 0


@nb.njit(parallel=True, **_JIT_FAST)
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


@nb.njit(**_JIT_FAST)
def channel_min(img, out):  # pragma: no cover - compiled
    """``out[q] = min_c img[3q + c]`` (uint8): the dark channel's per-pixel minimum."""
    u1, u2, u3 = np.uint64(1), np.uint64(2), np.uint64(3)
    for j in range(out.shape[0]):
        q = np.uint64(j) * u3
        out[j] = min(img[q], min(img[q + u1], img[q + u2]))


@nb.njit(**_JIT_FAST)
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


#: Cells per chunk of :func:`top_mean_blocks`'s first look at the grid.
TOP_CHUNK = 64


@nb.njit(**_JIT)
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


@nb.njit(**_JIT_FAST)
def guide_means(graysum, gray2sum, counts, gray, gray2):  # pragma: no cover - compiled
    """The guided filter's guide on the coarse grid from the first pass's luma sums
    there: ``gray`` = the block means of the luma (0..1) and ``gray2`` those of its
    square, ``counts`` the pixels per block times 255. (The first pass pools the sums
    onto this grid itself; summed here from the dark grid's, they took 0.45 ms at 1080p
    on the render's critical path.)"""
    inv255 = np.float32(1.0 / 255.0)
    for q in range(gray.shape[0]):
        inv = np.float32(1.0) / counts[q]
        gray[q] = graysum[q] * inv
        gray2[q] = gray2sum[q] * (inv * inv255)


@nb.njit(**_JIT_FAST)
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
        gray[q] = _LR * m0 + _LG * m1 + _LB * m2


@nb.njit(parallel=True, **_JIT_FAST)
def gf_stack(guide, guide2, src, out):  # pragma: no cover - compiled
    """``out`` (n, 4) float32 = ``(I, p, I2, I*p)`` per element of the flat ``guide`` I,
    ``guide2`` I2 (the mean of the squared guide over each cell; ``I*I`` for a guide with
    no finer structure) and ``src`` p: the four inputs of the guided filter's box means
    as one 4-channel image, so that one OpenCV box filter computes them all."""
    for q in nb.prange(guide.shape[0]):
        g = guide[q]
        v = src[q]
        o = out[4 * q : 4 * q + 4]
        o[0] = g
        o[1] = v
        o[2] = guide2[q]
        o[3] = g * v


@nb.njit(parallel=True, **_JIT_FAST)
def gf_coefficients(sums, counts, eps, out):  # pragma: no cover - compiled
    """From the 4-channel window sums of :func:`gf_stack` and the window sizes
    ``counts``: ``out`` (n, 2) = ``(a, b)`` of He et al. TPAMI 2013 Eq. 7-8,
    ``a = cov(I, p) / (var(I) + eps)``, ``b = mean(p) - a mean(I)``."""
    for q in nb.prange(counts.shape[0]):
        s = sums[4 * q : 4 * q + 4]
        inv = np.float32(1.0) / counts[q]
        mi = s[0] * inv
        mp = s[1] * inv
        a = (s[3] * inv - mi * mp) / (s[2] * inv - mi * mi + eps)
        o = out[2 * q : 2 * q + 2]
        o[0] = a
        o[1] = mp - a * mi


@nb.njit(parallel=True, **_JIT_FAST)
def gf_means(sums, counts, mean_a, mean_b):  # pragma: no cover - compiled
    """``mean_a``, ``mean_b`` (Eq. 9) from the 2-channel window sums of ``(a, b)``."""
    for q in nb.prange(counts.shape[0]):
        inv = np.float32(1.0) / counts[q]
        mean_a[q] = sums[2 * q] * inv
        mean_b[q] = sums[2 * q + 1] * inv


def grid_axis(n: int, s: int, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bilinear taps from pixel index to block centres: (i0, i1, weight of i1), each (n,)."""
    pos = (np.arange(n, dtype=np.float64) - (s - 1) / 2.0) / s
    i0 = np.clip(np.floor(pos), 0, g - 1).astype(np.uint64)
    i1 = np.minimum(i0 + 1, g - 1).astype(np.uint64)
    wt = np.clip(pos - i0, 0.0, 1.0).astype(np.float32)
    wt[i1 == i0] = 0.0
    return i0, i1, wt


@nb.njit(inline="always", **_JIT_FAST)
def _decode(v, knee, islope, c0, c1, c2, c3, c4, c5, c6):  # pragma: no cover - compiled
    p = c0 + v * (c1 + v * (c2 + v * (c3 + v * (c4 + v * (c5 + v * c6)))))
    return v * islope if v <= knee else p


@nb.njit(inline="always", **_JIT_FAST)
def _encode(x, knee, slope, split, c0, c1, c2, c3, c4, c5, e0, e1, e2, e3, e4, e5):  # pragma: no cover - compiled
    # every segment, then blends by 0/1 masks: with conditional expressions the loop
    # did not vectorise (1080p: 11.7 -> 3.3 ms for the encode alone)
    q = np.sqrt(x)
    lower = c0 + q * (c1 + q * (c2 + q * (c3 + q * (c4 + q * c5))))
    upper = e0 + q * (e1 + q * (e2 + q * (e3 + q * (e4 + q * e5))))
    p = min(lower + np.float32(q > split) * (upper - lower), np.float32(1.0))
    lin = x * slope
    return lin + np.float32(x > knee) * (p - lin)


@nb.njit(parallel=True, **_JIT_FAST)
def _upsample_columns(mean_a, mean_b, gw, w, cx0, cx1, cwx):  # pragma: no cover - compiled
    """Guided-filter coefficients of each grid row interpolated along x to the frame width."""
    gh = mean_a.shape[0] // gw
    cola = np.empty(gh * w, np.float32)
    colb = np.empty(gh * w, np.float32)
    for gi in nb.prange(gh):
        ga = mean_a[gi * gw : (gi + 1) * gw]
        gb = mean_b[gi * gw : (gi + 1) * gw]
        ca = cola[gi * w : (gi + 1) * w]
        cb = colb[gi * w : (gi + 1) * w]
        for x in range(w):
            j0 = cx0[x]
            j1 = cx1[x]
            wx = cwx[x]
            ca[x] = ga[j0] + wx * (ga[j1] - ga[j0])
            cb[x] = gb[j0] + wx * (gb[j1] - gb[j0])
    return cola, colb


@nb.njit(inline="always", **_JIT_FAST)
def _row_coefficients(cola, colb, ry0, ry1, rwy, y, w):  # pragma: no cover - compiled
    """The guided-filter coefficients ``(a, b)`` of output row ``y``: a contiguous lerp
    between the two column-upsampled grid rows around it."""
    o0 = np.int64(ry0[y]) * w  # (uint64 * int64 would be float64 in numba)
    o1 = np.int64(ry1[y]) * w
    ca0 = cola[o0 : o0 + w]
    ca1 = cola[o1 : o1 + w]
    cb0 = colb[o0 : o0 + w]
    cb1 = colb[o1 : o1 + w]
    wy = rwy[y]
    fa = np.empty(w, np.float32)
    fb = np.empty(w, np.float32)
    for x in range(w):
        fa[x] = ca0[x] + wy * (ca1[x] - ca0[x])
        fb[x] = cb0[x] + wy * (cb1[x] - cb0[x])
    return fa, fb


@nb.njit(parallel=True, **_JIT_FAST)
def recover_and_colour(
    src, out, h, w, gw, mean_a, mean_b, ry0, ry1, rwy, cx0, cx1, cwx, atm, t0, mat, pdec, penc
):  # pragma: no cover - compiled
    """The final pass: fast-guided-filter transmission, recovery, colour matrix, encode.

    Per pixel: ``t = max(a I_gray + b, t0)`` with ``a, b`` bilinear from the grid
    coefficients; ``J_c = clip((S_c/255 - A_c)/t + A_c, 0, 1)``;
    ``out = rint(255 encode(clip(mat @ decode(J), 0, 1)))`` with the sRGB curve as in
    :func:`curve_polynomials` (``pdec``, ``penc``): decode, 3x3 on linear light, encode,
    all vectorisable. ``out`` may be ``src`` (each row is read whole before it is
    written).
    """
    d0, d1, d2, d3, d4, d5, d6 = pdec[0], pdec[1], pdec[2], pdec[3], pdec[4], pdec[5], pdec[6]
    c0, c1, c2, c3, c4, c5 = penc[0, 0], penc[0, 1], penc[0, 2], penc[0, 3], penc[0, 4], penc[0, 5]
    e0, e1, e2, e3, e4, e5 = penc[1, 0], penc[1, 1], penc[1, 2], penc[1, 3], penc[1, 4], penc[1, 5]
    split = np.float32(ENCODE_SPLIT)
    knee_v = np.float32(0.04045)
    knee_l = np.float32(0.0031308)
    slope = np.float32(12.92)
    islope = np.float32(1.0 / 12.92)
    c255 = np.float32(255.0)
    inv255 = np.float32(1.0 / 255.0)
    half = np.float32(0.5)
    zero = np.float32(0.0)
    one = np.float32(1.0)
    a0 = atm[0]
    a1 = atm[1]
    a2 = atm[2]
    m0, m1, m2, m3, m4, m5, m6, m7, m8 = mat[0], mat[1], mat[2], mat[3], mat[4], mat[5], mat[6], mat[7], mat[8]
    # columns first, once per grid row (gh rows, not h: s times fewer gathers), then
    # per output row a contiguous lerp between two upsampled grid rows (1080p: the
    # interpolation took 3.5 of the pass's 14 ms)
    cola, colb = _upsample_columns(mean_a, mean_b, gw, w, cx0, cx1, cwx)
    for y in nb.prange(h):
        o0 = np.int64(ry0[y]) * w  # (uint64 * int64 would be float64 in numba)
        o1 = np.int64(ry1[y]) * w
        wy = rwy[y]
        ca0 = cola[o0 : o0 + w]
        ca1 = cola[o1 : o1 + w]
        cb0 = colb[o0 : o0 + w]
        cb1 = colb[o1 : o1 + w]
        rs = src[y * w * 3 : (y + 1) * w * 3]
        ro = out[y * w * 3 : (y + 1) * w * 3]
        # short loops over one row held in a float32 buffer (L1-resident) instead of one
        # loop doing everything: each vectorises on its own (one fused loop did not).
        # Per pixel 1/t (the coefficients' row lerp inline) and the recovery of its 3
        # values; then the decode flat over the row; the 3x3; the encode. (1080p, 1
        # thread, alternated: 5.2-5.5 -> 4.4-5.1 ms against 1/t stored 3 times per pixel
        # and the recovery flat with the decode.)
        f = np.empty(w * 3, np.float32)
        for x in range(w):
            s0 = np.float32(rs[3 * x]) * inv255
            s1 = np.float32(rs[3 * x + 1]) * inv255
            s2 = np.float32(rs[3 * x + 2]) * inv255
            ax = ca0[x] + wy * (ca1[x] - ca0[x])
            bx = cb0[x] + wy * (cb1[x] - cb0[x])
            it = one / max(ax * (_LR * s0 + _LG * s1 + _LB * s2) + bx, t0)
            f[3 * x] = min(max((s0 - a0) * it + a0, zero), one)
            f[3 * x + 1] = min(max((s1 - a1) * it + a1, zero), one)
            f[3 * x + 2] = min(max((s2 - a2) * it + a2, zero), one)
        for i in range(w * 3):
            f[i] = _decode(f[i], knee_v, islope, d0, d1, d2, d3, d4, d5, d6)
        for x in range(w):
            l0 = f[3 * x]
            l1 = f[3 * x + 1]
            l2 = f[3 * x + 2]
            f[3 * x] = min(max(m0 * l0 + m1 * l1 + m2 * l2, zero), one)
            f[3 * x + 1] = min(max(m3 * l0 + m4 * l1 + m5 * l2, zero), one)
            f[3 * x + 2] = min(max(m6 * l0 + m7 * l1 + m8 * l2, zero), one)
        for i in range(w * 3):
            ro[i] = np.uint8(np.int32(_encode(f[i], knee_l, slope, split, c0, c1, c2, c3, c4, c5, e0, e1, e2, e3, e4, e5) * c255 + half))


@nb.njit(parallel=True, **_JIT_FAST)
def recover_u8(src, out, h, w, gw, mean_a, mean_b, ry0, ry1, rwy, cx0, cx1, cwx, atm, t0):  # pragma: no cover - compiled
    """The final pass without a colour step: ``out_c = rint(255 J_c)`` (see
    :func:`recover_and_colour`); a separate kernel so that its loop vectorises. ``out``
    may be ``src`` (each pixel is read before it is written).

    """
    inv255 = np.float32(1.0 / 255.0)
    half = np.float32(0.5)
    zero = np.float32(0.0)
    one = np.float32(1.0)
    a0 = atm[0]
    a1 = atm[1]
    a2 = atm[2]
    # columns first, once per grid row (gh rows, not h: s times fewer gathers), then
    # per output row a contiguous lerp between two upsampled grid rows (1080p: the
    # interpolation took 3.5 of the pass's 14 ms)
    cola, colb = _upsample_columns(mean_a, mean_b, gw, w, cx0, cx1, cwx)
    for y in nb.prange(h):
        fa, fb = _row_coefficients(cola, colb, ry0, ry1, rwy, y, w)
        rs = src[y * w * 3 : (y + 1) * w * 3]
        ro = out[y * w * 3 : (y + 1) * w * 3]
        for x in range(w):
            s0 = np.float32(rs[3 * x]) * inv255
            s1 = np.float32(rs[3 * x + 1]) * inv255
            s2 = np.float32(rs[3 * x + 2]) * inv255
            t = max(fa[x] * (_LR * s0 + _LG * s1 + _LB * s2) + fb[x], t0)
            it = one / t
            j0v = min(max((s0 - a0) * it + a0, zero), one)
            j1v = min(max((s1 - a1) * it + a1, zero), one)
            j2v = min(max((s2 - a2) * it + a2, zero), one)
            ro[3 * x] = np.uint8(np.uint64(j0v * np.float32(255.0) + half))
            ro[3 * x + 1] = np.uint8(np.uint64(j1v * np.float32(255.0) + half))
            ro[3 * x + 2] = np.uint8(np.uint64(j2v * np.float32(255.0) + half))


@nb.njit(parallel=True, **_JIT_FAST)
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


@nb.njit(parallel=True, **_JIT_FAST)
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
                rowsum[x] += min(np.float32(re[3 * x]) * ia0, min(np.float32(re[3 * x + 1]) * ia1, np.float32(re[3 * x + 2]) * ia2))
        o = out[gi * gw : (gi + 1) * gw]
        _pool_plane(rowsum, w, s, o)  # (a short loop per block took 0.35 ms at 1080p on 1 thread, this 0.21)
        for gj in range(gw):
            o[gj] /= np.float32((y1 - y0) * (min(gj * s + s, w) - gj * s))


@nb.njit(**_JIT_FAST)
def grid_recover(pmean, a, b, gray, atm, t0, out, means):  # pragma: no cover - compiled
    """Recovery on the grid, ``J = clip((P - A)/max(a g + b, t0) + A, 0, 1)`` (``out``,
    (n, 3) float32), and the channel means of J in float64 (``means``, the gray world)."""
    n = gray.shape[0]
    zero = np.float32(0.0)
    one = np.float32(1.0)
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for q in range(n):
        it = one / max(a[q] * gray[q] + b[q], t0)
        j0 = min(max((pmean[3 * q] - atm[0]) * it + atm[0], zero), one)
        j1 = min(max((pmean[3 * q + 1] - atm[1]) * it + atm[1], zero), one)
        j2 = min(max((pmean[3 * q + 2] - atm[2]) * it + atm[2], zero), one)
        out[3 * q] = j0
        out[3 * q + 1] = j1
        out[3 * q + 2] = j2
        s0 += j0
        s1 += j1
        s2 += j2
    means[0] = s0 / n
    means[1] = s1 / n
    means[2] = s2 / n
