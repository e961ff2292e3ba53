"""Red and blue compensation of a float64 frame as channel planes, to numpy's bits (numba)."""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["compensated_planes"]


@numba.njit(cache=True, nogil=True)
def compensated_planes(x: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Red and blue compensation of a C-contiguous float64 (H, W, 3) frame, as planes.

    Returns (3, H*W) float64: ``r + g_r * (1 - r) * g``, ``g``, ``b + g_b * (1 - b) * g``
    evaluated in the order numpy evaluates
    :func:`clearwater.ops.channel_compensation.compensate_channels` (no ``fastmath``), so
    the values are the same to the bit; laid out by channel so that each channel's
    order statistics are taken from contiguous memory.
    """
    flat = x.reshape(x.shape[0] * x.shape[1], 3)
    n = flat.shape[0]
    out = np.empty((3, n))
    gr = gains[0]
    gb = gains[1]
    for i in range(n):
        r = flat[i, 0]
        g = flat[i, 1]
        b = flat[i, 2]
        out[0, i] = r + gr * (1.0 - r) * g
        out[1, i] = g
        out[2, i] = b + gb * (1.0 - b) * g
    return out
