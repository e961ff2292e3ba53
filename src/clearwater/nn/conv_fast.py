"""The network's 3x3 stride-2 convolutions compiled, for the fast path.

The plain form is :func:`clearwater.nn.network._conv3x3_s2` (numpy, float64). This one
works in float32, single-threaded, in a fixed order: it does not hand small matrix
products to a multithreaded BLAS (which, on a loaded 2-core machine, made the network
ten times slower), and its result does not depend on how many threads there are.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["conv3x3_s2_relu", "prepare_kernel"]


@numba.njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _conv(x, wt, bias, out):  # pragma: no cover - compiled
    h, w, cin = x.shape
    ho, wo, cout = out.shape
    for oy in range(ho):
        for ox in range(wo):
            acc = out[oy, ox]
            for co in range(cout):
                acc[co] = bias[co]
            for ky in range(3):
                iy = 2 * oy + ky - 1
                if iy < 0 or iy >= h:
                    continue
                for kx in range(3):
                    ix = 2 * ox + kx - 1
                    if ix < 0 or ix >= w:
                        continue
                    for ci in range(cin):
                        v = x[iy, ix, ci]
                        k = wt[ky, kx, ci]
                        for co in range(cout):
                            acc[co] += v * k[co]
            for co in range(cout):
                acc[co] = max(acc[co], np.float32(0.0))


def prepare_kernel(weight: np.ndarray) -> np.ndarray:
    """A (Cout, Cin, 3, 3) weight as the (3, 3, Cin, Cout) float32 array the kernel reads."""
    return np.ascontiguousarray(np.asarray(weight, dtype=np.float32).transpose(2, 3, 1, 0))


def conv3x3_s2_relu(x: np.ndarray, kernel: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """ReLU of a 3x3 convolution of stride 2 with zero padding 1: ``x`` (H, W, Cin) -> float32."""
    h, w = x.shape[:2]
    out = np.empty(((h + 1) // 2, (w + 1) // 2, kernel.shape[3]), np.float32)
    _conv(np.ascontiguousarray(x, dtype=np.float32), kernel, np.asarray(bias, dtype=np.float32), out)
    return out
