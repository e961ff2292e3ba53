"""Fused kernels for the full-reference metrics (same values as scikit-image, ~20x faster).

``ssim_uniform``: SSIM with a uniform window, built on OpenCV box filters.
``ciede2000_mean``: sRGB uint8 -> CIE Lab (D65, 2 degrees) -> CIEDE2000 per pixel,
one numba pass. Tests compare both with scikit-image (the definition we state).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numba import njit, prange

__all__ = ["ssim_uniform", "ciede2000_mean", "SRGB_TO_XYZ", "WHITE_D65_2DEG"]

#: Linear sRGB -> CIE XYZ (D65), the matrix scikit-image's ``rgb2xyz`` uses
#: (IEC 61966-2-1:1999 primaries, 6-decimal form).
SRGB_TO_XYZ = np.array([[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]])
#: CIE XYZ of illuminant D65, 2 degree observer (scikit-image's ``xyz_tristimulus_values``).
WHITE_D65_2DEG = np.array([0.95047, 1.0, 1.08883])


def _srgb_decode_table() -> np.ndarray:
    v = np.arange(256, dtype=np.float64) / 255.0
    return np.where(v > 0.04045, ((v + 0.055) / 1.055) ** 2.4, v / 12.92)


_DECODE = _srgb_decode_table()


def ssim_uniform(
    x: np.ndarray, y: np.ndarray, *, win_size: int, data_range: float, k1: float, k2: float, sample_covariance: bool
) -> float:
    """Mean SSIM over channels with a ``win_size`` uniform window, borders cropped as scikit-image does.

    Wang et al. (IEEE TIP 2004) with local means, variances and covariance from box
    filters; ``S = (2 ux uy + C1)(2 vxy + C2) / ((ux^2 + uy^2 + C1)(vx + vy + C2))``,
    ``C1 = (k1 R)^2``, ``C2 = (k2 R)^2``; the mean over the image less a border of
    ``(win_size - 1) // 2`` pixels, then over channels.
    """
    xf = x.astype(np.float64)
    yf = y.astype(np.float64)
    np_ = win_size * win_size
    cov_norm = np_ / (np_ - 1.0) if sample_covariance else 1.0

    def box(a):
        return cv2.boxFilter(a, cv2.CV_64F, (win_size, win_size), normalize=True, borderType=cv2.BORDER_REFLECT)

    ux, uy = box(xf), box(yf)
    vx = cov_norm * (box(xf * xf) - ux * ux)
    vy = cov_norm * (box(yf * yf) - uy * uy)
    vxy = cov_norm * (box(xf * yf) - ux * uy)
    c1 = (k1 * data_range) ** 2
    c2 = (k2 * data_range) ** 2
    s = ((2 * ux * uy + c1) * (2 * vxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2))
    pad = (win_size - 1) // 2
    crop = s[pad : s.shape[0] - pad, pad : s.shape[1] - pad]
    return float(crop.reshape(-1, crop.shape[-1]).mean(axis=0).mean()) if crop.ndim == 3 else float(crop.mean())


@njit(cache=True, nogil=True, inline="always")
def _f(t):
    return np.cbrt(t) if t > 0.008856 else 7.787 * t + 16.0 / 116.0


@njit(cache=True, nogil=True, inline="always")
def _lab(r, g, b, decode, m, white):
    lr, lg, lb = decode[r], decode[g], decode[b]
    fx = _f((m[0, 0] * lr + m[0, 1] * lg + m[0, 2] * lb) / white[0])
    fy = _f((m[1, 0] * lr + m[1, 1] * lg + m[1, 2] * lb) / white[1])
    fz = _f((m[2, 0] * lr + m[2, 1] * lg + m[2, 2] * lb) / white[2])
    return 116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)


@njit(cache=True, nogil=True, inline="always")
def _de2000(l1, a1, b1, l2, a2, b2):
    # Sharma, Wu and Dalal, Color Res. Appl. 30(1), 2005, Eq. 1-22 (kL = kC = kH = 1).
    c1 = math.sqrt(a1 * a1 + b1 * b1)
    c2 = math.sqrt(a2 * a2 + b2 * b2)
    cbar7 = ((c1 + c2) * 0.5) ** 7
    g = 0.5 * (1.0 - math.sqrt(cbar7 / (cbar7 + 25.0**7)))
    a1p = (1.0 + g) * a1
    a2p = (1.0 + g) * a2
    c1p = math.sqrt(a1p * a1p + b1 * b1)
    c2p = math.sqrt(a2p * a2p + b2 * b2)
    two_pi = 2.0 * math.pi
    h1p = math.atan2(b1, a1p) % two_pi
    h2p = math.atan2(b2, a2p) % two_pi
    dl = l2 - l1
    dc = c2p - c1p
    cc = c1p * c2p
    if cc == 0.0:
        dh = 0.0
        hbar = h1p + h2p
    else:
        dh = h2p - h1p
        if dh > math.pi:
            dh -= two_pi
        elif dh < -math.pi:
            dh += two_pi
        hsum = h1p + h2p
        if abs(h1p - h2p) <= math.pi:
            hbar = hsum * 0.5
        elif hsum < two_pi:
            hbar = (hsum + two_pi) * 0.5
        else:
            hbar = (hsum - two_pi) * 0.5
    dhh = 2.0 * math.sqrt(cc) * math.sin(dh * 0.5)
    lbar = (l1 + l2) * 0.5
    cbarp = (c1p + c2p) * 0.5
    deg = math.pi / 180.0
    t = (
        1.0
        - 0.17 * math.cos(hbar - 30.0 * deg)
        + 0.24 * math.cos(2.0 * hbar)
        + 0.32 * math.cos(3.0 * hbar + 6.0 * deg)
        - 0.20 * math.cos(4.0 * hbar - 63.0 * deg)
    )
    dtheta = 30.0 * deg * math.exp(-(((hbar / deg - 275.0) / 25.0) ** 2))
    cbarp7 = cbarp**7
    rc = 2.0 * math.sqrt(cbarp7 / (cbarp7 + 25.0**7))
    l50 = (lbar - 50.0) ** 2
    sl = 1.0 + 0.015 * l50 / math.sqrt(20.0 + l50)
    sc = 1.0 + 0.045 * cbarp
    sh = 1.0 + 0.015 * cbarp * t
    rt = -math.sin(2.0 * dtheta) * rc
    x, y, z = dl / sl, dc / sc, dhh / sh
    return math.sqrt(max(x * x + y * y + z * z + rt * y * z, 0.0))


@njit(cache=True, nogil=True, parallel=True)
def _ciede2000_rows(ref, img, decode, m, white, out):
    h = ref.shape[0]
    for i in prange(h):
        acc = 0.0
        for j in range(ref.shape[1]):
            l1, a1, b1 = _lab(ref[i, j, 0], ref[i, j, 1], ref[i, j, 2], decode, m, white)
            l2, a2, b2 = _lab(img[i, j, 0], img[i, j, 1], img[i, j, 2], decode, m, white)
            acc += _de2000(l1, a1, b1, l2, a2, b2)
        out[i] = acc


def ciede2000_mean(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean CIEDE2000 between two RGB uint8 images of one shape (sRGB, D65, 2 degrees)."""
    rows = np.empty(image.shape[0])
    _ciede2000_rows(
        np.ascontiguousarray(reference), np.ascontiguousarray(image), _DECODE, SRGB_TO_XYZ, WHITE_D65_2DEG, rows
    )
    return float(rows.sum() / (image.shape[0] * image.shape[1]))
