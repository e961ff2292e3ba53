"""The weight maps of Ancuti et al.'s underwater fusion (CVPR 2012 and TIP 2018).

C. Ancuti, C. O. Ancuti, T. Haber, P. Bekaert, "Enhancing underwater images and
videos by fusion", IEEE CVPR 2012 (Sec. 4.2), and C. O. Ancuti, C. Ancuti,
C. De Vleeschouwer, P. Bekaert, "Color balance and fusion for underwater image
enhancement", IEEE TIP 27(1), 2018 (Sec. IV-B). Each map is computed per input from
its luminance ``Y`` (0..1) or its colour; the saliency map is
:func:`clearwater.ops.saliency.frequency_tuned_saliency`.

=================  =====================================================  ==========
weight             formula                                                paper
=================  =====================================================  ==========
Laplacian          ``|Laplacian(Y)|`` (3x3, 4-neighbour)                  2012, 2018
local contrast     ``|Y - G_5(Y)|``, G_5 the 5x5 binomial low-pass        2012
                   (cut-off about pi/2.75)
exposedness        ``exp(-(Y - 0.5)^2 / (2 sigma^2))``, sigma = 0.25      2012
saturation         ``sqrt(mean_c (I_c - Y)^2)``                           2018
=================  =====================================================  ==========

The maps of K inputs are normalised per pixel: ``W_k / sum_j W_j`` (2012), or the
regularised ``(W_k + delta) / (sum_j W_j + K delta)`` of TIP 2018 Sec. IV-B with
delta = 0.1, which also gives equal weights where every map is zero.

All functions take float32 or float64 arrays and return ``(H, W)`` maps in that dtype
(float64 when the inputs mix them).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from .saliency import BINOMIAL_5

__all__ = [
    "EXPOSEDNESS_SIGMA",
    "NORMALIZE_DELTA",
    "laplacian_contrast",
    "local_contrast",
    "exposedness",
    "saturation_weight",
    "normalize_weights",
]

#: Standard deviation of the exposedness Gaussian (Ancuti et al. CVPR 2012, Sec. 4.2).
EXPOSEDNESS_SIGMA = 0.25
#: Regulariser of the weight normalisation (Ancuti et al. TIP 2018, Sec. IV-B).
NORMALIZE_DELTA = 0.1


def _plane(y: np.ndarray, name: str = "luminance") -> np.ndarray:
    a = np.asarray(y)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty (H, W) array, got shape {a.shape}")
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"{name} must be float32/float64 in 0..1, got dtype {a.dtype}")
    return a


def laplacian_contrast(luminance: np.ndarray) -> np.ndarray:
    """``|Laplacian(Y)|`` with the 3x3 kernel ``[[0,1,0],[1,-4,1],[0,1,0]]``, reflected borders."""
    y = _plane(luminance)
    depth = cv2.CV_32F if y.dtype == np.float32 else cv2.CV_64F
    return np.abs(cv2.Laplacian(y, depth, ksize=1, borderType=cv2.BORDER_REFLECT_101))


def local_contrast(luminance: np.ndarray) -> np.ndarray:
    """``|Y - G_5(Y)|``: distance to a 5x5 binomial low-pass (Ancuti et al. 2012, Eq. 8)."""
    y = _plane(luminance)
    low = cv2.sepFilter2D(y, -1, BINOMIAL_5, BINOMIAL_5, borderType=cv2.BORDER_REFLECT_101)
    return np.abs(y - low)


def exposedness(luminance: np.ndarray, *, sigma: float = EXPOSEDNESS_SIGMA) -> np.ndarray:
    """``exp(-(Y - 0.5)^2 / (2 sigma^2))`` (Ancuti et al. 2012, Eq. 9)."""
    if not (np.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma must be a positive number, got {sigma!r}")
    y = _plane(luminance)
    return np.exp((y - y.dtype.type(0.5)) ** 2 * y.dtype.type(-1.0 / (2.0 * float(sigma) ** 2)))


def saturation_weight(rgb: np.ndarray, luminance: np.ndarray) -> np.ndarray:
    """``sqrt(((R - Y)^2 + (G - Y)^2 + (B - Y)^2) / 3)`` (Ancuti et al. 2018, Sec. IV-B)."""
    y = _plane(luminance)
    a = np.asarray(rgb)
    if a.shape != y.shape + (3,):
        raise ValueError(f"rgb must have shape {y.shape + (3,)} to match the luminance, got {a.shape}")
    d = a - y[..., None]
    d *= d
    return np.sqrt((d[..., 0] + d[..., 1] + d[..., 2]) * y.dtype.type(1.0 / 3.0))


def normalize_weights(weights: Sequence[np.ndarray], *, delta: float = 0.0) -> list[np.ndarray]:
    """Per-pixel normalisation ``(W_k + delta) / (sum_j W_j + K delta)``.

    ``delta = 0`` is the 2012 form; where every map is 0 the weights become ``1 / K``.

    Examples
    --------
    >>> w = normalize_weights([np.array([[1.0, 0.0]]), np.array([[3.0, 0.0]])])
    >>> [x.tolist() for x in w]
    [[[0.25, 0.5]], [[0.75, 0.5]]]
    """
    if len(weights) == 0:
        raise ValueError("weights must hold at least one map, got none")
    if not (np.isfinite(delta) and delta >= 0):
        raise ValueError(f"delta must be a finite number >= 0, got {delta!r}")
    maps = [_plane(w, f"weights[{k}]") for k, w in enumerate(weights)]
    for k, m in enumerate(maps):
        if m.shape != maps[0].shape:
            raise ValueError(f"weights[{k}] has shape {m.shape}, expected {maps[0].shape}")
    k = len(maps)
    total = np.sum(maps, axis=0) + k * float(delta)
    empty = total <= 0
    safe = np.where(empty, 1.0, total)
    return [np.where(empty, 1.0 / k, (m + delta) / safe) for m in maps]
