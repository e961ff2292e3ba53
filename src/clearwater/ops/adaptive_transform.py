"""A colour transform that varies smoothly over the frame: veil, gain field, matrix, curves.

Per pixel ``x`` (RGB in 0..1) at position ``p``, with ``G`` and ``V`` coarse grids
bilinearly upsampled to the frame (:func:`upsample_grid`):

    v = (x - V(p)) * G(p)                 backscatter removed, lamp fall-off undone
    u = clip(M v + b, 0, 1)               colour matrix and offset
    y_c = curve_c(u_c)                    a monotone tone curve per channel

``V`` is an additive veil (the backscatter of the lamps, Jaffe 1990), ``G`` a per-channel
gain (lamp hot-spot, fall-off and vignetting; the grid holds ``exp`` of the predicted
log gain, and the gain is what is interpolated, so the fused pass needs no exponential
per pixel), ``M`` and ``b`` the colour correction, and each curve is a Bernstein polynomial of degree ``n``,
``curve_c(u) = sum_k a_ck C(n, k) u^k (1 - u)^(n - k)``, from its ``n + 1`` coefficients. This is the
transform the learned method predicts per frame; the prediction of a transform at low
resolution and its application at full resolution follow HDRNet (Gharbi et al.,
SIGGRAPH 2017).

This module is the plain float64 form; :mod:`clearwater.ops.adaptive_transform_fast`
applies the same transform to uint8 frames in one fused pass.

Notes
-----
==========  ===============================  =====================
argument    accepts                          returns
==========  ===============================  =====================
image       (H, W, 3) float 0..1             (H, W, 3) float64 0..1
log_gain    (g, g', 3), veil the same
matrix      (3, 3), offset (3,)
curves      (3, n + 1) coefficients
==========  ===============================  =====================
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = ["grid_coordinates", "upsample_grid", "apply_curves", "bernstein_to_power", "adaptive_transform"]


def grid_coordinates(n_out: int, n_grid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lower index, upper index and weight of the upper one, for each of ``n_out`` pixels.

    Cell centres are aligned (pixel ``i`` samples the grid at ``(i + 0.5) n_grid / n_out - 0.5``,
    clamped to the grid): the convention of ``torch.nn.functional.interpolate`` with
    ``align_corners=False``.
    """
    pos = np.maximum((np.arange(n_out, dtype=np.float64) + 0.5) * (n_grid / n_out) - 0.5, 0.0)
    lo = np.minimum(np.floor(pos).astype(np.int64), n_grid - 1)
    hi = np.minimum(lo + 1, n_grid - 1)
    return lo, hi, pos - lo


def upsample_grid(grid: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Bilinear upsampling of a ``(g, g', C)`` grid to ``shape + (C,)`` (see :func:`grid_coordinates`)."""
    grid = np.asarray(grid, dtype=np.float64)
    y0, y1, wy = grid_coordinates(shape[0], grid.shape[0])
    x0, x1, wx = grid_coordinates(shape[1], grid.shape[1])
    rows = grid[y0] * (1.0 - wy)[:, None, None] + grid[y1] * wy[:, None, None]
    return rows[:, x0] * (1.0 - wx)[None, :, None] + rows[:, x1] * wx[None, :, None]


def apply_curves(u: np.ndarray, curves: np.ndarray) -> np.ndarray:
    """Per-channel Bernstein polynomials with coefficients ``curves`` (3, n + 1) at ``u`` in 0..1."""
    curves = np.asarray(curves, dtype=np.float64)
    n = curves.shape[1] - 1
    u = np.clip(u, 0.0, 1.0)
    out = np.zeros(u.shape, dtype=np.float64)
    for k in range(n + 1):
        out += curves[:, k] * (math.comb(n, k) * u**k * (1.0 - u) ** (n - k))
    return out


def bernstein_to_power(curves: np.ndarray) -> np.ndarray:
    """Power-basis coefficients ``p`` (3, n + 1) with ``curve(u) = sum_j p_j u^j`` (lowest first).

    ``C(n, k) u^k (1 - u)^(n - k) = sum_j C(n, k) C(n - k, j - k) (-1)^(j - k) u^j``.
    """
    curves = np.asarray(curves, dtype=np.float64)
    return curves @ _bernstein_matrix(curves.shape[1] - 1)


@lru_cache(maxsize=4)
def _bernstein_matrix(n: int) -> np.ndarray:
    conv = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for j in range(k, n + 1):
            conv[k, j] = math.comb(n, k) * math.comb(n - k, j - k) * (-1.0) ** (j - k)
    conv.setflags(write=False)
    return conv


def adaptive_transform(
    image: np.ndarray,
    *,
    matrix: np.ndarray,
    offset: np.ndarray,
    curves: np.ndarray,
    log_gain: np.ndarray,
    veil: np.ndarray,
) -> np.ndarray:
    """Apply the transform of the module docstring to a float RGB image in 0..1 (float64 out)."""
    x = np.asarray(image, dtype=np.float64)
    shape = x.shape[:2]
    v = (x - upsample_grid(veil, shape)) * upsample_grid(np.exp(log_gain), shape)
    u = np.clip(v @ np.asarray(matrix, dtype=np.float64).T + np.asarray(offset, dtype=np.float64), 0.0, 1.0)
    return np.clip(apply_curves(u, curves), 0.0, 1.0)
