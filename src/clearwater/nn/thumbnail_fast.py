"""The network's thumbnail (:func:`clearwater.nn.network.thumbnail`) in one compiled pass.

It reads only the sampled pixels (a sixteenth of a 1080p frame) and sums them in
float64 in a fixed order, so it equals the plain form and does not depend on threads.
"""

from __future__ import annotations

import numba
import numpy as np

from .network import THUMB, _bins, _step

__all__ = ["thumbnail_u8"]


@numba.njit(cache=True, nogil=True)
def _thumb(frame, rows, cols, step, out):  # pragma: no cover - compiled
    for i in range(rows.shape[0]):
        for j in range(cols.shape[0]):
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            n = 0
            for r in range(rows[i, 0], rows[i, 1], step):
                for c in range(cols[j, 0], cols[j, 1], step):
                    s0 += frame[r, c, 0]
                    s1 += frame[r, c, 1]
                    s2 += frame[r, c, 2]
                    n += 1
            scale = 1.0 / (255.0 * n)
            out[i, j, 0] = np.float32(s0 * scale)
            out[i, j, 1] = np.float32(s1 * scale)
            out[i, j, 2] = np.float32(s2 * scale)


def thumbnail_u8(frame: np.ndarray) -> np.ndarray:
    """``(THUMB, THUMB, 3)`` float32 thumbnail of an ``(H, W, 3)`` uint8 frame (any strides)."""
    h, w = frame.shape[:2]
    out = np.empty((THUMB, THUMB, 3), np.float32)
    _thumb(frame, _bins(h), _bins(w), _step(h, w), out)
    return out
