"""Frequency-tuned salient region detection (Achanta, Hemami, Estrada, Susstrunk, CVPR 2009).

R. Achanta, S. Hemami, F. Estrada and S. Susstrunk, "Frequency-tuned salient region
detection", IEEE CVPR 2009, Eq. 3:

    S(x) = || I_mu - I_whc(x) ||,

the Euclidean distance, in CIE L*a*b*, between the image's mean colour ``I_mu`` and
the colour of the image blurred by a small Gaussian (``I_whc``: the paper uses a 5x5
binomial kernel, ``[1 4 6 4 1] / 16`` in x and y, to drop the highest frequencies:
noise, texture, JPEG blocks). Ancuti et al. use it as the saliency weight of their
fusion (CVPR 2012, TIP 2018).

=========  ==================  ==========================================
argument   range               dtype
=========  ==================  ==========================================
rgb        sRGB 0..1           float32 / float64, (H, W, 3)
returned   >= 0, L*a*b* units  float64 (H, W); ``normalize`` divides by the
                               maximum (a flat image gives zeros); the
                               dtype of the L*a*b* input
=========  ==================  ==========================================
"""

from __future__ import annotations

import cv2
import numpy as np

from .colour_spaces import srgb_to_lab

__all__ = ["BINOMIAL_5", "frequency_tuned_saliency", "saliency_from_lab"]

#: A saliency peak at most this (L*a*b* units) is rounding noise of a flat image: no salient region.
FLAT_SALIENCY = 1e-6

#: The 5-tap binomial kernel of Achanta et al. 2009 (separable, sums to 1).
BINOMIAL_5 = np.array([1.0, 4.0, 6.0, 4.0, 1.0]) / 16.0


def frequency_tuned_saliency(rgb: np.ndarray, *, normalize: bool = True) -> np.ndarray:
    """Saliency ``|| mean(Lab) - blur5(Lab)(x) ||`` of an sRGB image (Achanta 2009, Eq. 3).

    Parameters
    ----------
    rgb : ndarray
        ``(H, W, 3)`` float sRGB in 0..1.
    normalize : bool
        Divide by the maximum so the map spans 0..1 (as Ancuti et al. use it).

    Returns
    -------
    ndarray
        ``(H, W)`` float64.

    Examples
    --------
    >>> img = np.zeros((9, 9, 3)); img[3:6, 3:6] = 1.0
    >>> s = frequency_tuned_saliency(img)
    >>> bool(s[4, 4] == s.max() and s[0, 0] < s[4, 4])
    True
    """
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"rgb must be a non-empty (H, W, 3) array, got shape {a.shape}")
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"rgb must be float32/float64 sRGB in 0..1, got dtype {a.dtype}")
    return saliency_from_lab(srgb_to_lab(a.astype(np.float64, copy=False)), normalize=normalize)


def saliency_from_lab(lab: np.ndarray, *, normalize: bool = True) -> np.ndarray:
    """:func:`frequency_tuned_saliency` of an image already in L*a*b* ``(H, W, 3)``.

    float32 input is computed in float32 (the mean in float64), float64 in float64.
    """
    a = np.asarray(lab)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"lab must be a non-empty (H, W, 3) array, got shape {a.shape}")
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"lab must be float32/float64, got dtype {a.dtype}")
    a = np.ascontiguousarray(a)
    mean = np.array(cv2.mean(a)[:3], dtype=a.dtype)  # per-channel mean, accumulated in float64
    blurred: np.ndarray = cv2.sepFilter2D(a, -1, BINOMIAL_5, BINOMIAL_5, borderType=cv2.BORDER_REFLECT_101)
    blurred -= mean
    blurred *= blurred
    s = np.sqrt(blurred[..., 0] + blurred[..., 1] + blurred[..., 2])
    if normalize:
        peak = float(s.max())
        s = s / peak if peak > FLAT_SALIENCY else np.zeros_like(s)
    return s
