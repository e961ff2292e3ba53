"""He's recovery ``J = (I - A) / max(t, t0) + A`` with the transmission from grid
coefficients (numba): the final pass at full resolution (coefficients bilinear from
the grid, optionally a 3x3 on linear light), and the recovery on the grid itself.

The grid: block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``
(clipped at the far edges); its centre is pixel ``i*s + (s-1)/2``.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ._jit import JIT_FAST, LB, LG, LR
from ._srgb_polynomials import ENCODE_SPLIT, decode_srgb, encode_srgb

__all__ = ["RecoverRows", "grid_axis", "grid_recover", "recover_and_colour", "recover_u8"]


class RecoverRows(NamedTuple):
    """The arguments of :func:`recover_u8` (and the first of :func:`recover_and_colour`)
    with the kernels' names, in their order: ``recover_u8(*rows)``."""

    src: np.ndarray  #: S's rows, interleaved RGB uint8, flat
    out: np.ndarray  #: the output rows, the same layout (may be ``src``)
    h: int  #: rows
    w: int  #: columns
    gw: int  #: the grid's columns
    mean_a: np.ndarray  #: the guided filter's mean coefficients on the grid rows read, flat float32
    mean_b: np.ndarray
    ry0: np.ndarray  #: per row: the grid rows around it (uint64, from the first row passed), the second's weight
    ry1: np.ndarray
    rwy: np.ndarray
    cx0: np.ndarray  #: the same per column (:func:`grid_axis`)
    cx1: np.ndarray
    cwx: np.ndarray
    atm: np.ndarray  #: A, float32 (3,)
    t0: np.float32  #: the lower bound of the transmission


def grid_axis(n: int, s: int, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bilinear taps from pixel index to block centres: (i0, i1, weight of i1), each (n,)."""
    pos = (np.arange(n, dtype=np.float64) - (s - 1) / 2.0) / s
    i0 = np.clip(np.floor(pos), 0, g - 1).astype(np.uint64)
    i1 = np.minimum(i0 + 1, g - 1).astype(np.uint64)
    wt = np.clip(pos - i0, 0.0, 1.0).astype(np.float32)
    wt[i1 == i0] = 0.0
    return i0, i1, wt


@nb.njit(parallel=True, **JIT_FAST)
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


@nb.njit(inline="always", **JIT_FAST)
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


@nb.njit(parallel=True, **JIT_FAST)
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
            it = one / max(ax * (LR * s0 + LG * s1 + LB * s2) + bx, t0)
            f[3 * x] = min(max((s0 - a0) * it + a0, zero), one)
            f[3 * x + 1] = min(max((s1 - a1) * it + a1, zero), one)
            f[3 * x + 2] = min(max((s2 - a2) * it + a2, zero), one)
        for i in range(w * 3):
            f[i] = decode_srgb(f[i], knee_v, islope, d0, d1, d2, d3, d4, d5, d6)
        for x in range(w):
            l0 = f[3 * x]
            l1 = f[3 * x + 1]
            l2 = f[3 * x + 2]
            f[3 * x] = min(max(m0 * l0 + m1 * l1 + m2 * l2, zero), one)
            f[3 * x + 1] = min(max(m3 * l0 + m4 * l1 + m5 * l2, zero), one)
            f[3 * x + 2] = min(max(m6 * l0 + m7 * l1 + m8 * l2, zero), one)
        for i in range(w * 3):
            ro[i] = np.uint8(
                np.int32(
                    encode_srgb(f[i], knee_l, slope, split, c0, c1, c2, c3, c4, c5, e0, e1, e2, e3, e4, e5) * c255
                    + half
                )
            )


@nb.njit(parallel=True, **JIT_FAST)
def recover_u8(
    src, out, h, w, gw, mean_a, mean_b, ry0, ry1, rwy, cx0, cx1, cwx, atm, t0
):  # pragma: no cover - compiled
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
            t = max(fa[x] * (LR * s0 + LG * s1 + LB * s2) + fb[x], t0)
            it = one / t
            j0v = min(max((s0 - a0) * it + a0, zero), one)
            j1v = min(max((s1 - a1) * it + a1, zero), one)
            j2v = min(max((s2 - a2) * it + a2, zero), one)
            ro[3 * x] = np.uint8(np.uint64(j0v * np.float32(255.0) + half))
            ro[3 * x + 1] = np.uint8(np.uint64(j1v * np.float32(255.0) + half))
            ro[3 * x + 2] = np.uint8(np.uint64(j2v * np.float32(255.0) + half))


@nb.njit(**JIT_FAST)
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
