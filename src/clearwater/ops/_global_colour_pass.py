"""The global colour corrections of the ``clearwater`` method in one pass over a uint8 frame (numba).

One pass over a uint8 frame does everything the plain float64 path
(``clearwater.methods.clearwater._reference``) does pixel by pixel: lamp gain
(bilinear from the small grid), red/blue compensation, the per-channel stretch, the
cubic tone curve, the saturation matrix and the blend with the input, then rounding
to uint8. Written for numba: flat indexing, float32
arithmetic, no table look-ups in the inner loop (so it vectorises),
``error_model='numpy'``, ``nogil`` so two frames can be in flight on two cores,
``cache=True``. ``fastmath`` only reorders finite arithmetic here (inputs are
uint8, every division is by a constant > 0).

The kernel renders any band of rows of a frame (``row0``, ``total_height``), so a
caller can split one frame over threads (``nogil``); every row is computed alone, so
the output does not depend on the split. Not numba's ``parallel``: its outlined loop
compiles the arithmetic differently (``fastmath`` lets LLVM re-associate the sums by
context), which changed about 10 pixels of a 1080p frame by one level; this kernel's
float instructions are the same, in the same order, as the single-band kernel it
replaced (compared in the generated assembly), so the output is unchanged to the bit.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["render_kernel"]


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=True)
def render_kernel(
    src: np.ndarray,
    dst: np.ndarray,
    gain: np.ndarray,
    use_gain: bool,
    coef: np.ndarray,
    row0: int,
    total_height: int,
) -> None:
    """Render ``src`` (uint8, shape (H, W*3), RGB interleaved) into ``dst`` (same).

    ``gain`` is the (rows, cols) lamp gain grid, used when ``use_gain``. ``coef``
    (float32, 19) packs: 0-1 the red and blue compensation gains, 2-4 the stretch
    lows, 5-7 the reciprocal spans, 8-9 the tone coefficients (midtone, contrast),
    10-18 the row-major saturation matrix scaled by ``1 - mix``, then ``mix`` at 19.
    ``src`` and ``dst`` hold rows ``row0 .. row0 + src.shape[0] - 1`` of a frame of
    ``total_height`` rows (the whole frame: ``0`` and ``src.shape[0]``); the lamp gain
    is interpolated for those rows of the whole frame.
    """
    height = total_height
    width = src.shape[1] // 3
    rows = gain.shape[0]
    cols = gain.shape[1]
    f32 = np.float32
    one = f32(1.0)
    zero = f32(0.0)
    inv255 = f32(1.0 / 255.0)
    k255 = f32(255.0)
    half = f32(0.5)
    two = f32(2.0)
    cr = f32(coef[0])
    cb = f32(coef[1])
    lo0 = f32(coef[2])
    lo1 = f32(coef[3])
    lo2 = f32(coef[4])
    iv0 = f32(coef[5])
    iv1 = f32(coef[6])
    iv2 = f32(coef[7])
    tb = f32(coef[8])
    tc = f32(coef[9])
    m0 = f32(coef[10])
    m1 = f32(coef[11])
    m2 = f32(coef[12])
    m3 = f32(coef[13])
    m4 = f32(coef[14])
    m5 = f32(coef[15])
    m6 = f32(coef[16])
    m7 = f32(coef[17])
    m8 = f32(coef[18])
    mix = f32(coef[19])
    # column interpolation (the OpenCV INTER_LINEAR convention), once per call, as
    # weights on the two neighbouring grid columns
    c0 = np.empty(width, dtype=np.int32)
    w1 = np.empty(width, dtype=np.float32)
    for j in range(width):
        p = (j + 0.5) * (cols / width) - 0.5
        p = min(max(p, 0.0), cols - 1.0)
        i0 = int(np.floor(p))
        c0[j] = i0
        w1[j] = f32(p - i0)
    # the columns served by each grid interval k (c0 == k) form one run: gain is a
    # linear ramp along it, with no gather (so the loop vectorises)
    starts = np.full(cols + 1, width, dtype=np.int64)
    for j in range(width - 1, -1, -1):
        starts[c0[j]] = j
    for k in range(cols - 1, -1, -1):
        starts[k] = min(starts[k], starts[k + 1])
    row_grid = np.empty(cols, dtype=np.float32)
    row_gain = np.ones(width, dtype=np.float32)
    for i in range(src.shape[0]):
        if use_gain:
            p = (i + row0 + 0.5) * (rows / height) - 0.5
            p = min(max(p, 0.0), rows - 1.0)
            r0 = int(np.floor(p))
            r1 = min(r0 + 1, rows - 1)
            fr = p - r0
            for k in range(cols):
                row_grid[k] = f32(gain[r0, k] * (1.0 - fr) + gain[r1, k] * fr)
            for k in range(cols):
                a = row_grid[k]
                step = row_grid[min(k + 1, cols - 1)] - a
                for j in range(starts[k], starts[k + 1]):
                    row_gain[j] = a + step * w1[j]
        # one row at a time through row views: the row index arithmetic otherwise
        # defeats LLVM's vectoriser (measured 2.2 ms against 20 ms per 1080p frame)
        s = src[i]
        d = dst[i]
        for j in range(width):
            k = 3 * j
            r_in = f32(s[k]) * inv255
            g_in = f32(s[k + 1]) * inv255
            b_in = f32(s[k + 2]) * inv255
            gx = row_gain[j]
            r = min(r_in * gx, one)
            g = min(g_in * gx, one)
            b = min(b_in * gx, one)
            r = r + cr * (one - r) * g
            b = b + cb * (one - b) * g
            r = min(max((r - lo0) * iv0, zero), one)
            g = min(max((g - lo1) * iv1, zero), one)
            b = min(max((b - lo2) * iv2, zero), one)
            r = r + r * (one - r) * (tb + tc * (two * r - one))
            g = g + g * (one - g) * (tb + tc * (two * g - one))
            b = b + b * (one - b) * (tb + tc * (two * b - one))
            o0 = m0 * r + m1 * g + m2 * b + mix * r_in
            o1 = m3 * r + m4 * g + m5 * b + mix * g_in
            o2 = m6 * r + m7 * g + m8 * b + mix * b_in
            d[k] = np.uint8(min(max(o0, zero), one) * k255 + half)
            d[k + 1] = np.uint8(min(max(o1, zero), one) * k255 + half)
            d[k + 2] = np.uint8(min(max(o2, zero), one) * k255 + half)
