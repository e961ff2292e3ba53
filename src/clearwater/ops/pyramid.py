"""Gaussian and Laplacian pyramids, and multi-scale (pyramid) fusion.

P. J. Burt and E. H. Adelson, "The Laplacian pyramid as a compact image code", IEEE
Trans. Communications 31(4), 1983: each Gaussian level is the previous one blurred by
the 5-tap binomial kernel ``[1, 4, 6, 4, 1] / 16`` (in x and y) and decimated by 2
(OpenCV ``pyrDown``); each Laplacian level is the difference between a Gaussian level
and the expanded next one,

    L_k = G_k - expand(G_{k+1}),    L_{n-1} = G_{n-1},

so that collapsing, ``G_k = L_k + expand(G_{k+1})`` from the top down, gives back the
image exactly (up to floating-point rounding).

Multi-scale fusion (Burt and Adelson 1983; the form used by Ancuti et al., CVPR 2012
and TIP 2018, Eq. 11 of the latter): with inputs ``I_k`` and normalised weight maps
``W_k`` (summing to 1 at each pixel),

    R_l = sum_k G_l{W_k} * L_l{I_k},    R = collapse(R_0 .. R_{n-1}).

=========  ==================  =====================================
argument   shape               dtype
=========  ==================  =====================================
image      (H, W) or (H, W, C) float32 / float64 (any real range)
weights    (H, W)              float32 / float64
returned   as the input        same float dtype
=========  ==================  =====================================
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from .._checks import positive_int

__all__ = ["max_levels", "gaussian_pyramid", "laplacian_pyramid", "collapse_pyramid", "pyramid_fusion"]


def _float(image: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(image)
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"{name} must be float32 or float64, got dtype {a.dtype}")
    if a.ndim not in (2, 3) or a.size == 0:
        raise ValueError(f"{name} must be a non-empty (H, W) or (H, W, C) array, got shape {a.shape}")
    return a


def max_levels(shape: tuple[int, ...]) -> int:
    """Number of levels until the smaller side reaches 1 pixel: ``floor(log2(min(H, W))) + 1``."""
    side = min(int(shape[0]), int(shape[1]))
    if side < 1:
        raise ValueError(f"shape must have positive sides, got {shape}")
    return int(math.floor(math.log2(side))) + 1


def _check_levels(levels: int, shape: tuple[int, ...]) -> int:
    return min(positive_int(levels, name="levels"), max_levels(shape))


def _expand(x: np.ndarray, like: np.ndarray) -> np.ndarray:
    up = cv2.pyrUp(x, dstsize=(like.shape[1], like.shape[0]))
    if like.ndim == 3 and up.ndim == 2:
        up = up[..., None]
    return up


def gaussian_pyramid(image: np.ndarray, *, levels: int = 5) -> list[np.ndarray]:
    """``[G_0 = image, G_1, ...]``, each blurred by ``[1 4 6 4 1]/16`` and halved (``pyrDown``).

    ``levels`` is capped at :func:`max_levels` (a 1x1 level is the last one). Borders
    reflect (OpenCV's default ``BORDER_REFLECT_101``).
    """
    a = _float(image, "image")
    n = _check_levels(levels, a.shape)
    out = [a]
    for _ in range(n - 1):
        nxt = cv2.pyrDown(out[-1])
        if a.ndim == 3 and nxt.ndim == 2:
            nxt = nxt[..., None]
        out.append(nxt)
    return out


def laplacian_pyramid(image: np.ndarray, *, levels: int = 5) -> list[np.ndarray]:
    """``[L_0, ..., L_{n-1}]`` with ``L_k = G_k - expand(G_{k+1})`` and ``L_{n-1} = G_{n-1}``."""
    g = gaussian_pyramid(image, levels=levels)
    return [g[k] - _expand(g[k + 1], g[k]) for k in range(len(g) - 1)] + [g[-1]]


def collapse_pyramid(pyramid: Sequence[np.ndarray]) -> np.ndarray:
    """Inverse of :func:`laplacian_pyramid`: ``G_k = L_k + expand(G_{k+1})`` from the top down.

    Examples
    --------
    >>> x = np.random.default_rng(0).random((37, 50, 3))
    >>> bool(np.abs(collapse_pyramid(laplacian_pyramid(x, levels=4)) - x).max() < 1e-12)
    True
    """
    if len(pyramid) == 0:
        raise ValueError("pyramid must hold at least one level, got an empty sequence")
    x = pyramid[-1]
    for level in reversed(pyramid[:-1]):
        x = level + _expand(x, level)
    return x


def pyramid_fusion(inputs: Sequence[np.ndarray], weights: Sequence[np.ndarray], *, levels: int = 5) -> np.ndarray:
    """Blend ``inputs`` with per-pixel ``weights`` level by level (Burt and Adelson 1983).

    Parameters
    ----------
    inputs : sequence of ndarray
        K images of one shape ``(H, W, C)`` or ``(H, W)``, float32/float64.
    weights : sequence of ndarray
        K maps ``(H, W)``, normalised by the caller (they should sum to 1 per pixel).
    levels : int
        Pyramid levels (>= 1; capped at :func:`max_levels`). 1 is a plain per-pixel blend.

    Returns
    -------
    ndarray
        The collapsed fused pyramid, the inputs' shape and dtype (not clipped).
    """
    if len(inputs) == 0 or len(inputs) != len(weights):
        raise ValueError(
            f"inputs and weights must be non-empty and of equal length, got {len(inputs)} and {len(weights)}"
        )
    first = _float(inputs[0], "inputs[0]")
    fused: list[np.ndarray] | None = None
    for k, (img, w) in enumerate(zip(inputs, weights, strict=True)):
        a = _float(img, f"inputs[{k}]")
        wk = _float(w, f"weights[{k}]")
        if a.shape != first.shape:
            raise ValueError(f"inputs[{k}] has shape {a.shape}, expected {first.shape} like inputs[0]")
        if wk.shape != a.shape[:2]:
            raise ValueError(f"weights[{k}] must have shape {a.shape[:2]}, got {wk.shape}")
        lap = laplacian_pyramid(a, levels=levels)
        gw = gaussian_pyramid(wk.astype(a.dtype, copy=False), levels=levels)
        terms = [lv * (g[..., None] if lv.ndim == 3 else g) for lv, g in zip(lap, gw, strict=True)]
        fused = terms if fused is None else [f + t for f, t in zip(fused, terms, strict=True)]
    if fused is None:  # not reached: inputs was checked to be non-empty
        raise ValueError("inputs must be non-empty")
    return collapse_pyramid(fused)
