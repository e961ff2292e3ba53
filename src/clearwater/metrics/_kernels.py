"""Fused per-pixel passes for the metrics (numba, nogil), each replacing several numpy temporaries.

Every kernel reproduces the arithmetic of the definition it serves exactly: integer
counts, float32 products emulated as a float64 product rounded to float32 (exact:
the product of two float32 values fits in a float64 mantissa), sums in the stated
order where the order matters.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "opponent_counts",
    "pack_rgb",
    "sobel_peak2_padded",
    "funiegan_edge_blocks_padded",
    "chroma_sums",
    "lab8_from_codes",
]


@numba.njit(cache=True, nogil=True)
def opponent_counts(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (jit)
    """Histograms of R - G + 255 (511 bins) and R + G - 2B + 510 (1021 bins) of an (N, 3) uint8 array."""
    rg = np.zeros(511, np.int64)
    yb = np.zeros(1021, np.int64)
    for i in range(rgb.shape[0]):
        r = np.int32(rgb[i, 0])
        g = np.int32(rgb[i, 1])
        b = np.int32(rgb[i, 2])
        rg[r - g + 255] += 1
        yb[r + g - 2 * b + 510] += 1
    return rg, yb


@numba.njit(cache=True, nogil=True)
def pack_rgb(rgb: np.ndarray) -> np.ndarray:  # pragma: no cover (jit)
    """``R << 16 | G << 8 | B`` of an (N, 3) uint8 array, as int32."""
    out = np.empty(rgb.shape[0], np.int32)
    for i in range(rgb.shape[0]):
        out[i] = (np.int32(rgb[i, 0]) << 16) | (np.int32(rgb[i, 1]) << 8) | np.int32(rgb[i, 2])
    return out


@numba.njit(cache=True, nogil=True)
def chroma_sums(
    lab8: np.ndarray, counts: np.ndarray, l_offset: float
) -> tuple[float, float, float]:  # pragma: no cover
    """Count-weighted sums over distinct 8-bit Lab triples, in two passes.

    Returns ``(sum S, sum C, sum |1 - (mean C / C)^2|)`` with ``L = L8/255 + l_offset``,
    ``a = a8/255``, ``b = b8/255``, ``C = sqrt(a^2 + b^2)``, ``S = C / sqrt(C^2 + L^2)``.
    """
    n = 0.0
    sum_s = 0.0
    sum_c = 0.0
    for i in range(lab8.shape[0]):
        lum = lab8[i, 0] / 255.0 + l_offset
        a = lab8[i, 1] / 255.0
        b = lab8[i, 2] / 255.0
        chroma = np.sqrt(a**2 + b**2)
        w = np.float64(counts[i])
        n += w
        sum_c += w * chroma
        sum_s += w * (chroma / np.sqrt(chroma**2 + lum**2))
    mean_c = sum_c / n
    sum_dev = 0.0
    for i in range(lab8.shape[0]):
        a = lab8[i, 1] / 255.0
        b = lab8[i, 2] / 255.0
        chroma = np.sqrt(a**2 + b**2)
        sum_dev += np.float64(counts[i]) * np.abs(1.0 - (mean_c / chroma) ** 2)
    return sum_s, sum_c, sum_dev


@numba.njit(cache=True, nogil=True)
def lab8_from_codes(
    codes: np.ndarray, decode: np.ndarray, matrix: np.ndarray, epsilon: float, slope: float
) -> np.ndarray:  # pragma: no cover (jit)
    """8-bit ICC Lab of packed RGB codes: decode LUT, ``matrix`` (already divided by the white), CIE f, rounding.

    ``f(t) = cbrt(t)`` for ``t > epsilon`` else ``slope * t + 16/116``; ``L8 = round(L * 255/100)``,
    ``a8 = round(a + 128)``, ``b8 = round(b + 128)`` (half up), saturated to 0..255.
    """
    out = np.empty((codes.shape[0], 3), np.uint8)
    f = np.empty(3)
    for i in range(codes.shape[0]):
        r = decode[(codes[i] >> 16) & 255]
        g = decode[(codes[i] >> 8) & 255]
        b = decode[codes[i] & 255]
        for k in range(3):
            t = matrix[k, 0] * r + matrix[k, 1] * g + matrix[k, 2] * b
            f[k] = np.cbrt(t) if t > epsilon else slope * t + 16.0 / 116.0
        lab0 = (116.0 * f[1] - 16.0) * (255.0 / 100.0)
        lab1 = 500.0 * (f[0] - f[1]) + 128.0
        lab2 = 200.0 * (f[1] - f[2]) + 128.0
        for k, v in enumerate((lab0, lab1, lab2)):
            q = np.floor(v + 0.5)
            out[i, k] = 0 if q < 0 else (255 if q > 255 else np.uint8(q))
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _sobel_pair(up, mid, down, q):  # pragma: no cover (jit)
    """scipy.ndimage.sobel along axis 0 and axis 1 at flat position q of a padded, channel-interleaved row triple.

    Neighbours along the row are 3 samples apart (RGB interleaved); the result is exact (int64).
    """
    a = np.int64(down[q]) + 2 * np.int64(down[q + 3]) + np.int64(down[q + 6])
    a -= np.int64(up[q]) + 2 * np.int64(up[q + 3]) + np.int64(up[q + 6])
    b = np.int64(up[q + 6]) + 2 * np.int64(mid[q + 6]) + np.int64(down[q + 6])
    b -= np.int64(up[q]) + 2 * np.int64(mid[q]) + np.int64(down[q])
    return a, b


@numba.njit(cache=True, nogil=True)
def sobel_peak2_padded(padded: np.ndarray) -> np.ndarray:  # pragma: no cover (jit)
    """Per channel, max of d0^2 + d1^2 (scipy Sobel) over an image given with a 1-px reflected border."""
    h = padded.shape[0] - 2
    width = (padded.shape[1] - 2) * 3
    peak = np.zeros(3, np.int64)
    m2 = np.empty(width, np.int64)
    for i in range(h):
        up = padded[i].ravel()
        mid = padded[i + 1].ravel()
        down = padded[i + 2].ravel()
        for q in range(width):
            a, b = _sobel_pair(up, mid, down, q)
            m2[q] = a * a + b * b
        p0, p1, p2 = peak[0], peak[1], peak[2]
        for q in range(0, width, 3):
            p0 = max(p0, m2[q])
            p1 = max(p1, m2[q + 1])
            p2 = max(p2, m2[q + 2])
        peak[0], peak[1], peak[2] = p0, p1, p2
    return peak


@numba.njit(cache=True, nogil=True)
def funiegan_edge_blocks_padded(
    padded: np.ndarray, scale: np.ndarray, side: int, rows: int, cols: int
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (jit)
    """Block max and min of FUnIE-GAN's edge map ``float32(float32(hypot * scale) * channel)``.

    ``padded`` is the uint8 image with a 1-pixel BORDER_REFLECT border (scipy's 'reflect').
    ``hypot`` of the integer Sobel responses is ``float32(sqrt(d0^2 + d1^2))`` (exact
    integers, one correctly rounded square root: np.hypot's float32 result); each float32
    product is a float64 product rounded once to float32, which is exact.
    """
    bmax = np.full((rows, cols, 3), -np.inf, np.float32)
    bmin = np.full((rows, cols, 3), np.inf, np.float32)
    width = cols * side * 3
    line = np.empty(width, np.float32)
    scale_row = np.empty(width, np.float64)
    for q in range(width):
        scale_row[q] = np.float64(scale[q % 3])
    for i in range(rows * side):
        bi = i // side
        up = padded[i].ravel()
        mid = padded[i + 1].ravel()
        down = padded[i + 2].ravel()
        for q in range(width):
            a, b = _sobel_pair(up, mid, down, q)
            mag = np.float32(np.sqrt(np.float64(a * a + b * b)))
            m = np.float32(np.float64(mag) * scale_row[q])
            line[q] = np.float32(np.float64(m) * np.float64(mid[q + 3]))
        for bj in range(cols):
            for c in range(3):
                hi = bmax[bi, bj, c]
                lo = bmin[bi, bj, c]
                for jj in range(side):
                    e = line[(bj * side + jj) * 3 + c]
                    hi = max(hi, e)
                    lo = min(lo, e)
                bmax[bi, bj, c] = hi
                bmin[bi, bj, c] = lo
    return bmax, bmin


@numba.njit(cache=True, nogil=True)
def sequential_sum_f32(values: np.ndarray, counts: np.ndarray, start: int, stop: int) -> np.float32:  # pragma: no cover
    """Sum, one float32 after another, of sorted positions ``start .. stop-1`` of ``repeat(values, counts)``.

    What ``np.cumsum(np.repeat(values, counts)[start:stop], dtype=np.float32)[-1]`` gives,
    without building the sequence. Each step is a float64 addition of two float32 values
    rounded once to float32, which is exactly float32 addition (53 >= 2 * 24 + 2 bits).
    """
    acc = np.float32(0.0)
    pos = 0
    for i in range(values.shape[0]):
        n = counts[i]
        lo = max(pos, start)
        hi = min(pos + n, stop)
        v = np.float64(values[i])
        for _ in range(lo, hi):
            acc = np.float32(np.float64(acc) + v)
        pos += n
        if pos >= stop:
            break
    return acc


@numba.njit(cache=True, nogil=True)
def run_lengths(sorted_codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (jit)
    """Distinct values of a sorted array and how often each occurs."""
    n = sorted_codes.shape[0]
    values = np.empty(n, sorted_codes.dtype)
    counts = np.empty(n, np.int64)
    m = 0
    for i in range(n):
        if m == 0 or sorted_codes[i] != values[m - 1]:
            values[m] = sorted_codes[i]
            counts[m] = 1
            m += 1
        else:
            counts[m - 1] += 1
    return values[:m].copy(), counts[:m].copy()
