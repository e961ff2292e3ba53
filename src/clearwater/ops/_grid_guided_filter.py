"""The guided filter's arithmetic on a grid (numba; He, Sun, Tang, TPAMI 2013, Eq. 7-9):
the guide's means, the four inputs of its box means as one image, the coefficients
and their means. The box filters themselves are OpenCV's."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._jit import JIT_FAST

__all__ = ["gf_coefficients", "gf_means", "gf_stack", "guide_means"]


@nb.njit(**JIT_FAST)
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


@nb.njit(parallel=True, **JIT_FAST)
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


@nb.njit(parallel=True, **JIT_FAST)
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


@nb.njit(parallel=True, **JIT_FAST)
def gf_means(sums, counts, mean_a, mean_b):  # pragma: no cover - compiled
    """``mean_a``, ``mean_b`` (Eq. 9) from the 2-channel window sums of ``(a, b)``."""
    for q in nb.prange(counts.shape[0]):
        inv = np.float32(1.0) / counts[q]
        mean_a[q] = sums[2 * q] * inv
        mean_b[q] = sums[2 * q + 1] * inv
