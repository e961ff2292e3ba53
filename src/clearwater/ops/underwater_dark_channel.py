"""The underwater dark channel prior (UDCP) of Drews et al.: the dark channel of the
green and blue channels only.

P. Drews Jr, E. do Nascimento, F. Moraes, S. Botelho and M. Campos, "Transmission
estimation in underwater single images", IEEE ICCV Workshops 2013, and P. L. J. Drews,
E. R. Nascimento, S. S. C. Botelho and M. F. M. Campos, "Underwater depth estimation
and image restoration based on single images", IEEE CG&A 36(2), 2016. Red is absorbed
within metres, so its minimum says nothing about haze; UDCP takes the dark channel of
G and B (Eq. 7 of the 2013 paper),

    dark_UDCP(x) = min_{y in Omega(x)} min_{c in {G, B}} I_c(y),

and the transmission (Eq. 8) from the image normalised by the background light A,

    t(x) = 1 - omega * min_{y in Omega(x)} min_{c in {G, B}} I_c(y) / A_c.

The patch Omega is a centred square; near the border only its part inside the image
counts (OpenCV ``erode``). The rest of the restoration (A, refinement of t, recovery)
is :mod:`clearwater.ops.dark_channel`'s.

=============  =====================  ==================================
argument       range                  dtype
=============  =====================  ==================================
image          0..255 or 0..1         uint8 / float32 / float64 (H, W, 3)
atmospheric    0..1 scale, (3,)       float; only G and B are used
returned       dark: input's dtype;   t: float64 (H, W)
=============  =====================  ==================================
"""

from __future__ import annotations

import cv2
import numpy as np

from .._checks import positive_int

__all__ = ["underwater_dark_channel", "underwater_transmission"]


def _rgb(image: np.ndarray) -> np.ndarray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"image must be a non-empty RGB (H, W, 3) array, got shape {a.shape}")
    if a.dtype not in (np.uint8, np.float32, np.float64):
        raise TypeError(f"image must be uint8 or float32/float64, got dtype {a.dtype}")
    return a


def _patch(patch: int) -> int:
    return positive_int(patch, name="patch", unit="pixels")


def underwater_dark_channel(image: np.ndarray, *, patch: int = 15) -> np.ndarray:
    """``min`` over a ``patch x patch`` square of ``min(G, B)`` (Drews et al. 2013, Eq. 7).

    Examples
    --------
    >>> img = np.full((5, 5, 3), 200, np.uint8); img[2, 2] = (0, 90, 120)
    >>> int(underwater_dark_channel(img, patch=3)[1, 1]), int(underwater_dark_channel(img, patch=1)[0, 0])
    (90, 200)
    """
    a = _rgb(image)
    k = _patch(patch)
    m = np.minimum(a[..., 1], a[..., 2])
    if k == 1:
        return m
    return cv2.erode(m, np.ones((k, k), np.uint8))


def underwater_transmission(
    image: np.ndarray, atmospheric: np.ndarray, *, omega: float = 0.95, patch: int = 15
) -> np.ndarray:
    """``t = 1 - omega * dark_UDCP(I / A)`` (Drews et al. 2013, Eq. 8), float64 ``(H, W)``."""
    a = _rgb(image)
    A = np.asarray(atmospheric, dtype=np.float64)
    if A.shape != (3,) or not np.all(A[1:] > 0) or not np.all(np.isfinite(A)):
        raise ValueError(f"atmospheric must be three finite values with G and B > 0 (0..1 scale), got {A.tolist()}")
    if not (np.isfinite(omega) and 0.0 <= omega <= 1.0):
        raise ValueError(f"omega must lie in [0, 1], got {omega!r}")
    x = a.astype(np.float64) * (1.0 / 255.0 if a.dtype == np.uint8 else 1.0)
    normalised = x / np.where(A > 0, A, 1.0)
    return 1.0 - float(omega) * underwater_dark_channel(normalised, patch=patch)
