"""The blurriness map of Peng and Cosman (IEEE TIP 2017, Sec. III-A).

Y.-T. Peng and P. C. Cosman, "Underwater image restoration based on image blurriness
and light absorption", IEEE TIP 26(4), 1579-1594, 2017, Eq. 7-9. Scene points far
from the camera are blurrier; a local measure of how much an image changes under
Gaussian blurs of growing size tells near (sharp: large change) from far (little
change):

    P_init(x) = (1/n) sum_{i=1..n} | I_g(x) - G^{r_i, r_i}(x) |,   r_i = 2^i n + 1, n = 4,  (7)

with ``I_g`` the gray image and ``G^{k, sigma}`` the gray image filtered by a k x k
Gaussian of standard deviation sigma (k = sigma = r_i: 9, 17, 33, 65 pixels); then a
local maximum over a patch,

    P_r(x) = max_{y in Omega(x)} P_init(y),                                           (8)

and small holes filled (``C_r``; the paper uses morphological reconstruction, we use
a grey closing with the same square, a simpler filling of the same holes) before the
guided-filter refinement that the method applies (Eq. 9).

=========  ==================  =========================
argument   range               dtype
=========  ==================  =========================
gray       0..1                float32 / float64 (H, W)
returned   >= 0 (0..1 scale)   same dtype (H, W)
=========  ==================  =========================
"""

from __future__ import annotations

import cv2
import numpy as np

from .._checks import positive_int

__all__ = ["BLUR_SCALES", "blurriness_init", "blurriness_max", "close_holes"]

#: ``n`` of Peng and Cosman's Eq. 7: four Gaussian scales ``r_i = 2^i n + 1``.
BLUR_SCALES = 4


def _gray(gray: np.ndarray, name: str = "gray") -> np.ndarray:
    a = np.asarray(gray)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty (H, W) array, got shape {a.shape}")
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"{name} must be float32/float64 in 0..1, got dtype {a.dtype}")
    return a


def _patch(patch: int) -> int:
    return positive_int(patch, name="patch", unit="pixels")


def blurriness_init(gray: np.ndarray, *, scales: int = BLUR_SCALES) -> np.ndarray:
    """``P_init`` of Eq. 7: mean absolute difference to Gaussian blurs of size = sigma = 2^i n + 1."""
    g = _gray(gray)
    n = positive_int(scales, name="scales")
    acc = np.zeros_like(g)
    for i in range(1, n + 1):
        r = 2**i * n + 1
        acc += np.abs(g - cv2.GaussianBlur(g, (r, r), r, borderType=cv2.BORDER_REFLECT_101))
    return acc / g.dtype.type(n)


def blurriness_max(p_init: np.ndarray, *, patch: int = 7) -> np.ndarray:
    """``P_r`` of Eq. 8: the maximum of ``P_init`` over a ``patch x patch`` square (grey dilation)."""
    p = _gray(p_init, "p_init")
    k = _patch(patch)
    return cv2.dilate(p, np.ones((k, k), np.uint8)) if k > 1 else p.copy()


def close_holes(p_r: np.ndarray, *, patch: int = 7) -> np.ndarray:
    """``C_r``: fill small dark holes of ``P_r`` by a grey closing with a ``patch x patch`` square."""
    k = _patch(patch)
    p = _gray(p_r, "p_r")
    return cv2.morphologyEx(p, cv2.MORPH_CLOSE, np.ones((k, k), np.uint8)) if k > 1 else p.copy()
