"""Single- and multi-scale Retinex with colour restoration (MSRCR).

Jobson, D. J., Rahman, Z. and Woodell, G. A., "A multiscale retinex for bridging the
gap between color images and the human observation of scenes", IEEE Transactions on
Image Processing 6(7), 965-976, 1997:

    R_i(x) = sum_n w_n [ log I_i(x) - log (F_n * I_i)(x) ]            (MSR)
    C_i(x) = beta [ log(alpha I_i(x)) - log sum_j I_j(x) ]             (colour restoration)
    R_MSRCR_i = C_i R_i

with Gaussian surrounds F_n of standard deviations 15, 80 and 250 pixels, equal
weights, alpha = 125 and beta = 46 (the paper's values). Logarithms are natural; I is
in 0..255 plus one (``OFFSET``) so that black has a logarithm.

Speed: a surround of sigma >= ``DOWNSAMPLE_FROM`` is computed on an image reduced by an
integer factor (area averaging), blurred with sigma / factor, and enlarged back
bilinearly. The surround is so smooth that this changes it by a small fraction of a
level (tested against the full-resolution blur); ``exact=True`` blurs at full
resolution with scipy (reflecting borders), for the reference path.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

__all__ = ["gaussian_surround", "multi_scale_retinex", "colour_restoration", "SIGMAS_JOBSON1997"]

#: Surround scales in pixels, Jobson et al. 1997.
SIGMAS_JOBSON1997 = (15.0, 80.0, 250.0)
#: Colour restoration constants alpha and beta, Jobson et al. 1997.
ALPHA_JOBSON1997 = 125.0
BETA_JOBSON1997 = 46.0
#: Added to 0..255 intensities before the logarithm.
OFFSET = 1.0
#: Surrounds this wide or wider are computed on a reduced image.
DOWNSAMPLE_FROM = 8.0
#: Blur sigma kept on the reduced grid (the reduction factor is sigma // this).
SIGMA_ON_GRID = 4.0


def _reflect_matrix(n: int, sigma: float, radius: int) -> np.ndarray:
    """(n, n) matrix of a 1-D Gaussian blur with reflecting borders (scipy's 'reflect')."""
    d = np.arange(-radius, radius + 1)
    w = np.exp(-0.5 * (d / sigma) ** 2)
    w /= w.sum()
    idx = (np.arange(n)[:, None] + d[None, :]) % (2 * n)
    idx = np.where(idx >= n, 2 * n - 1 - idx, idx)
    k = np.zeros((n, n))
    np.add.at(k, (np.repeat(np.arange(n), d.size), idx.ravel()), np.tile(w, n))
    return k


def _blur(x: np.ndarray, sx: float, sy: float) -> np.ndarray:
    h, w = x.shape
    rx, ry = int(4.0 * sx + 0.5), int(4.0 * sy + 0.5)
    if rx < w and ry < h:
        return cv2.GaussianBlur(x, (2 * rx + 1, 2 * ry + 1), sigmaX=sx, sigmaY=sy, borderType=cv2.BORDER_REFLECT)
    # a kernel as wide as the image: reflect explicitly, as a product of two small matrices
    # (in float64: these grids are small, and a constant image must stay exactly constant)
    return (_reflect_matrix(h, sy, ry) @ x.astype(np.float64) @ _reflect_matrix(w, sx, rx).T).astype(x.dtype)


def gaussian_surround(channel: np.ndarray, *, sigma: float, exact: bool = False) -> np.ndarray:
    """Gaussian blur ``F * x`` of a 2-D float array, reflecting borders, truncated at 4 sigma.

    ``exact=False`` computes wide surrounds on a reduced grid (see the module notes).
    """
    if not (np.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma must be positive, got {sigma!r}")
    x: np.ndarray = np.asarray(channel, dtype=np.float64 if exact else np.float32)
    if exact:
        return ndimage.gaussian_filter(x, sigma=sigma, mode="reflect", truncate=4.0)
    h, w = x.shape
    factor = int(sigma // SIGMA_ON_GRID) if sigma >= DOWNSAMPLE_FROM else 1
    if factor <= 1:
        return _blur(x, sigma, sigma)
    size = (max(1, w // factor), max(1, h // factor))
    small = cv2.resize(x, size, interpolation=cv2.INTER_AREA)
    blurred = _blur(small, sigma * size[0] / w, sigma * size[1] / h)
    return cv2.resize(blurred, (w, h), interpolation=cv2.INTER_LINEAR)


def multi_scale_retinex(
    image: np.ndarray, *, sigmas: tuple[float, ...] = SIGMAS_JOBSON1997, exact: bool = False
) -> np.ndarray:
    """MSR of each channel of ``image`` (0..255 units, any real dtype), equal weights.

    Returns float32 (float64 when ``exact``) of the input's shape:
    ``sum_n w_n [log I - log F_n * I]``, computed as ``log I - (1/N) log prod_n F_n * I``
    (one logarithm per channel instead of N + 1; the product of N surrounds of values
    in 1..256 stays far inside float32's range).
    """
    x: np.ndarray = np.asarray(image, dtype=np.float64 if exact else np.float32)
    x = x + OFFSET
    chans = x[..., None] if x.ndim == 2 else x
    out = np.empty_like(chans)
    inv_n = chans.dtype.type(1.0 / len(sigmas))
    for c in range(chans.shape[2]):
        ch = np.ascontiguousarray(chans[:, :, c])
        prod = gaussian_surround(ch, sigma=sigmas[0], exact=exact)
        for s in sigmas[1:]:
            prod = prod * gaussian_surround(ch, sigma=s, exact=exact)
        out[:, :, c] = np.log(ch) - inv_n * np.log(prod)
    return out[:, :, 0] if x.ndim == 2 else out


def colour_restoration(
    image: np.ndarray, *, alpha: float = ALPHA_JOBSON1997, beta: float = BETA_JOBSON1997
) -> np.ndarray:
    """``C_i = beta [log(alpha I_i) - log sum_j I_j]`` of an RGB image in 0..255 (plus ``OFFSET``)."""
    x: np.ndarray = np.asarray(image, dtype=np.float64 if image.dtype == np.float64 else np.float32)
    x = x + OFFSET
    t = x.dtype.type
    total = x[..., 0] + x[..., 1] + x[..., 2]
    out = np.log(x * t(alpha))
    out -= np.log(total)[..., None]
    out *= t(beta)
    return out
