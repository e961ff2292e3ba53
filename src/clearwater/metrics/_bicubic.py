"""MATLAB ``imresize(..., 'bicubic')`` reproduced in numpy, for the ``matlab`` metric variants.

The circulated UISM.m and UIConM.m resize maps whose sides are not multiples of 5
with MATLAB's ``imresize``; reproducing their numbers needs the same resampling,
which neither OpenCV nor Pillow implements. Written from MATLAB's documented
behaviour (Keys 1981 cubic kernel with a = -0.5; output pixel ``x`` (1-based)
maps to input ``u = x / scale + 0.5 * (1 - 1 / scale)``; symmetric (mirror)
border; weights normalised to sum 1; antialiasing only when shrinking; the
dimension with the smaller scale is resized first).

References
----------
R. Keys, "Cubic convolution interpolation for digital image processing",
IEEE Trans. ASSP 29(6), 1981.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["cubic_kernel", "imresize_bicubic", "imresize_bicubic_block_extrema"]

#: Keys' cubic kernel parameter as MATLAB uses it.
KEYS_A = -0.5
#: Support of the cubic kernel (taps span -2..2).
KERNEL_WIDTH = 4.0


def cubic_kernel(x: np.ndarray) -> np.ndarray:
    """Keys' cubic with ``a = -0.5``.

    ``h(x) = 1.5|x|^3 - 2.5|x|^2 + 1`` for ``|x| <= 1``,
    ``-0.5|x|^3 + 2.5|x|^2 - 4|x| + 2`` for ``1 < |x| <= 2``, else 0.
    """
    ax = np.abs(x)
    ax2 = ax**2
    ax3 = ax**3
    inner = (1.5 * ax3 - 2.5 * ax2 + 1.0) * (ax <= 1.0)
    outer = (-0.5 * ax3 + 2.5 * ax2 - 4.0 * ax + 2.0) * ((ax > 1.0) & (ax <= 2.0))
    return inner + outer


def _contributions(in_len: int, out_len: int, scale: float, antialias: bool) -> tuple[np.ndarray, np.ndarray]:
    """Weights ``(out_len, P)`` and 0-based source indices ``(out_len, P)`` for one dimension."""
    shrink_aa = antialias and scale < 1.0
    width = KERNEL_WIDTH / scale if shrink_aa else KERNEL_WIDTH
    x = np.arange(1, out_len + 1, dtype=np.float64)
    u = x / scale + 0.5 * (1.0 - 1.0 / scale)
    left = np.floor(u - width / 2.0)
    taps = int(np.ceil(width)) + 2
    idx = left[:, None] + np.arange(taps, dtype=np.float64)[None, :]
    dist = u[:, None] - idx
    weights = scale * cubic_kernel(scale * dist) if shrink_aa else cubic_kernel(dist)
    weights = weights / weights.sum(axis=1, keepdims=True)
    mirror = np.concatenate([np.arange(in_len), np.arange(in_len)[::-1]])
    src = mirror[np.mod(idx.astype(np.int64) - 1, 2 * in_len)]
    used = np.any(weights != 0.0, axis=0)
    return weights[:, used], src[:, used]


@numba.njit(cache=True, nogil=True)
def _resize_rows(src: np.ndarray, weights: np.ndarray, index: np.ndarray) -> np.ndarray:  # pragma: no cover (jit)
    """Resample axis 0 of a (H, N) float64 array: out[i] = sum_k w[i, k] * src[index[i, k]], taps in order."""
    out = np.zeros((weights.shape[0], src.shape[1]))
    for i in range(weights.shape[0]):
        row = out[i]
        for k in range(weights.shape[1]):
            w = weights[i, k]
            if w == 0.0:  # adding w * x = 0 leaves the sum unchanged: skipping is exact
                continue
            s = src[index[i, k]]
            for j in range(src.shape[1]):
                row[j] += w * np.float64(s[j])
    return out


@numba.njit(cache=True, nogil=True)
def _compact_taps(
    weights: np.ndarray, index: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
    """Per output sample, only the taps with non-zero weight, in order (skipping w = 0 is exact)."""
    used = np.zeros(weights.shape[0], np.int64)
    wk = np.zeros_like(weights)
    ik = np.zeros_like(index)
    for j in range(weights.shape[0]):
        for k in range(weights.shape[1]):
            if weights[j, k] != 0.0:
                wk[j, used[j]] = weights[j, k]
                ik[j, used[j]] = index[j, k]
                used[j] += 1
    return used, wk, ik


#: Image rows per tile in the column pass: the tile is transposed so that every tap becomes
#: one unit-stride multiply-add over TILE_ROWS * C values (fits in L2 for 2000-px rows).
TILE_ROWS = 32


@numba.njit(cache=True, nogil=True)
def _cols_tile(src, i0, r_n, used, wk, ik, tile, out_t):  # pragma: no cover (jit)
    """Column pass of rows i0 .. i0+r_n into ``out_t[:, :r_n*C]``, via the transposed tile.

    ``tile`` and ``out_t`` are whole C-contiguous buffers, so that their rows are
    contiguous and the inner loops vectorise.
    """
    nc = src.shape[2]
    width = r_n * nc
    for r in range(r_n):
        for q in range(src.shape[1]):
            for c in range(nc):
                tile[q, r * nc + c] = np.float64(src[i0 + r, q, c])
    for j in range(out_t.shape[0]):
        o = out_t[j]
        for p in range(width):
            o[p] = 0.0
        for k in range(used[j]):  # taps in order: 0 + w0 x0 + w1 x1 + ...
            w = wk[j, k]
            t = tile[ik[j, k]]
            for p in range(width):
                o[p] += w * t[p]


@numba.njit(cache=True, nogil=True)
def _resize_cols(src: np.ndarray, weights: np.ndarray, index: np.ndarray) -> np.ndarray:  # pragma: no cover (jit)
    """Resample axis 1 of a (H, W, C) array into float64, taps accumulated in order as MATLAB does."""
    used, wk, ik = _compact_taps(weights, index)
    h, w_in, nc = src.shape
    n_out = weights.shape[0]
    out = np.empty((h, n_out, nc))
    tile = np.empty((w_in, TILE_ROWS * nc))
    out_t = np.empty((n_out, TILE_ROWS * nc))
    for i0 in range(0, h, TILE_ROWS):
        r_n = min(TILE_ROWS, h - i0)
        _cols_tile(src, i0, r_n, used, wk, ik, tile, out_t)
        for r in range(r_n):
            for j in range(n_out):
                for c in range(nc):
                    out[i0 + r, j, c] = out_t[j, r * nc + c]
    return out


@numba.njit(cache=True, nogil=True)
def _update_blocks(line, bi, side, bcols, nc, bmax, bmin):  # pragma: no cover (jit)
    """Fold one resampled row (length >= bcols*side*nc) into the block extrema of block row ``bi``."""
    for bj in range(bcols):
        for c in range(nc):
            hi = bmax[bi, bj, c]
            lo = bmin[bi, bj, c]
            for jj in range(side):
                e = line[(bj * side + jj) * nc + c]
                hi = max(hi, e)
                lo = min(lo, e)
            bmax[bi, bj, c] = hi
            bmin[bi, bj, c] = lo


@numba.njit(cache=True, nogil=True)
def _resize_rows_blocks(src, weights, index, nc, side, brows, bcols):  # pragma: no cover (jit)
    """:func:`_resize_rows` fused with the block max/min of its output (the full output is never stored)."""
    bmax = np.full((brows, bcols, nc), -np.inf)
    bmin = np.full((brows, bcols, nc), np.inf)
    row = np.empty(src.shape[1])
    for i in range(brows * side):
        row[:] = 0.0
        for k in range(weights.shape[1]):
            w = weights[i, k]
            if w == 0.0:
                continue
            s = src[index[i, k]]
            for j in range(src.shape[1]):
                row[j] += w * np.float64(s[j])
        _update_blocks(row, i // side, side, bcols, nc, bmax, bmin)
    return bmax, bmin


@numba.njit(cache=True, nogil=True)
def _resize_cols_blocks(src, weights, index, side, brows, bcols):  # pragma: no cover (jit)
    """:func:`_resize_cols` fused with the block max/min of its output."""
    used, wk, ik = _compact_taps(weights, index)
    h, w_in, nc = src.shape
    n_out = weights.shape[0]
    bmax = np.full((brows, bcols, nc), -np.inf)
    bmin = np.full((brows, bcols, nc), np.inf)
    tile = np.empty((w_in, TILE_ROWS * nc))
    out_t = np.empty((n_out, TILE_ROWS * nc))
    for i0 in range(0, brows * side, TILE_ROWS):
        r_n = min(TILE_ROWS, brows * side - i0)
        _cols_tile(src, i0, r_n, used, wk, ik, tile, out_t)
        for r in range(r_n):
            bi = (i0 + r) // side
            for j in range(bcols * side):
                bj = j // side
                for c in range(nc):
                    e = out_t[j, r * nc + c]
                    if e > bmax[bi, bj, c]:
                        bmax[bi, bj, c] = e
                    if e < bmin[bi, bj, c]:
                        bmin[bi, bj, c] = e
    return bmax, bmin


def _resize_axis(array: np.ndarray, axis: int, out_len: int, antialias: bool) -> np.ndarray:
    """Resample one axis (0 or 1) of a (H, W, C) float64 array; the sum runs over the taps in order."""
    in_len = array.shape[axis]
    weights, src = _contributions(in_len, out_len, out_len / in_len, antialias)
    weights = np.ascontiguousarray(weights)
    src = np.ascontiguousarray(src)
    array = np.ascontiguousarray(array)
    if axis == 0:
        flat = _resize_rows(array.reshape(in_len, -1), weights, src)
        return flat.reshape((out_len,) + array.shape[1:])
    return _resize_cols(np.ascontiguousarray(array), weights, src)


def imresize_bicubic(array: np.ndarray, *, size: tuple[int, int] = (1, 1), antialias: bool = True) -> np.ndarray:
    """Resize the first two axes of ``array`` to ``size = (rows, cols)`` like MATLAB's imresize.

    Parameters
    ----------
    array : ndarray
        ``(H, W)`` or ``(H, W, C)``, any real dtype; computed in float64.
    size : (int, int)
        Output ``(rows, cols)`` (MATLAB's order, not ``(W, H)``).
    antialias : bool
        Widen the kernel when shrinking (MATLAB's default ``'Antialiasing', true``).

    Returns
    -------
    ndarray
        float64, unclipped (bicubic overshoot is kept, as MATLAB keeps it for doubles).
    """
    rows, cols = int(size[0]), int(size[1])
    if rows < 1 or cols < 1:
        raise ValueError(f"size must be two positive integers (rows, cols), got {size!r}")
    if array.ndim < 2 or array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"array must have at least 2 non-empty axes, got shape {array.shape}")
    flat = array.ndim == 2
    # uint8 / int16 / float64 go to the kernels as they are (each sample is widened to float64
    # inside), which saves a full float64 copy; anything else is converted first
    keep = array.dtype in (np.uint8, np.int16, np.float64)
    out = (array if keep else np.asarray(array, dtype=np.float64)).reshape(array.shape[0], array.shape[1], -1)
    scales = (rows / out.shape[0], cols / out.shape[1])
    # MATLAB resizes the dimension with the smaller scale first (stable: rows on a tie)
    order = sorted(range(2), key=lambda d: scales[d])
    for axis in order:
        target = (rows, cols)[axis]
        if out.shape[axis] != target:
            out = _resize_axis(out, axis, target, antialias)
    out = np.asarray(out, dtype=np.float64)  # a same-size request returns the input, as float64
    return out[:, :, 0] if flat else out.reshape((rows, cols) + array.shape[2:])


def imresize_bicubic_block_extrema(
    array: np.ndarray, *, size: tuple[int, int] = (1, 1), side: int = 5, rows: int = 1, cols: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Max and min over ``side x side`` blocks of ``imresize_bicubic(array, size=size)``, never storing it.

    The top-left ``rows x cols`` blocks; the last resampling pass is fused with the
    block reduction (same arithmetic as resizing then reducing). Returns two float64
    arrays of shape ``(rows, cols, C)``; ``array`` is ``(H, W, C)``.
    """
    out_rows, out_cols = int(size[0]), int(size[1])
    if rows * side > out_rows or cols * side > out_cols or rows < 1 or cols < 1:
        raise ValueError(f"{rows}x{cols} blocks of {side} do not fit in the resized {out_rows}x{out_cols}")
    if array.ndim != 3:
        raise ValueError(f"array must be (H, W, C), got shape {array.shape}")
    keep = array.dtype in (np.uint8, np.int16, np.float64)
    cur = np.ascontiguousarray(array if keep else np.asarray(array, dtype=np.float64))
    scales = (out_rows / cur.shape[0], out_cols / cur.shape[1])
    order = [d for d in sorted(range(2), key=lambda d: scales[d]) if cur.shape[d] != (out_rows, out_cols)[d]]
    if not order:
        raise ValueError(f"size {size} equals the array's; reduce the blocks directly")
    for axis in order[:-1]:
        cur = np.ascontiguousarray(_resize_axis(cur, axis, (out_rows, out_cols)[axis], True))
    last = order[-1]
    in_len = cur.shape[last]
    weights, src = _contributions(in_len, (out_rows, out_cols)[last], (out_rows, out_cols)[last] / in_len, True)
    weights, src = np.ascontiguousarray(weights), np.ascontiguousarray(src)
    if last == 0:
        return _resize_rows_blocks(cur.reshape(in_len, -1), weights, src, cur.shape[2], side, rows, cols)
    return _resize_cols_blocks(cur, weights, src, side, rows, cols)
