"""Estimate the colour of the scene illuminant ("the white") from an image.

Four classic estimators, each a statistic per channel:

==================  ===============================================  ==========================
method              white_c                                          source
==================  ===============================================  ==========================
``gray-world``      mean(I_c)                                        Buchsbaum 1980
``white-patch``     max(I_c)                                         Land & McCann 1971 (max-RGB)
``percentile``      the ``percentile``-th percentile of I_c          a robust white patch
``shades-of-gray``  (mean(I_c ** p)) ** (1 / p)                      Finlayson & Trezzi 2004
==================  ===============================================  ==========================

References
----------
G. Buchsbaum, "A spatial processor model for object colour perception",
J. Franklin Inst. 310(1), 1980.
E. H. Land and J. J. McCann, "Lightness and Retinex theory", JOSA 61(1), 1971.
G. D. Finlayson and E. Trezzi, "Shades of gray and colour constancy",
IS&T/SID Color Imaging Conference, 2004.
"""

from __future__ import annotations

import numpy as np

from .._checks import one_of

__all__ = ["WHITE_METHODS", "estimate_white"]

#: The valid names for ``estimate_white(method=...)``.
WHITE_METHODS: tuple[str, ...] = ("gray-world", "white-patch", "percentile", "shades-of-gray")


def estimate_white(
    image: np.ndarray,
    *,
    method: str = "gray-world",
    percentile: float = 99.0,
    p: float = 6.0,
) -> np.ndarray:
    """Estimate the illuminant colour of an image, one value per channel.

    Parameters
    ----------
    image : ndarray
        ``(H, W, C)`` (usually RGB) or ``(N, C)`` samples; uint8 (0..255) or float (0..1).
    method : {"gray-world", "white-patch", "percentile", "shades-of-gray"}
        The estimator (see the module table).
    percentile : float
        For ``"percentile"``: the per-channel percentile, in (0, 100].
    p : float
        For ``"shades-of-gray"``: the Minkowski norm, >= 1 (1 is gray world; large p
        tends to white patch).

    Returns
    -------
    ndarray
        float64, shape ``(C,)``, on the 0..1 scale whatever the input dtype
        (uint8 values are divided by 255).

    Notes
    -----
    ========  ==========  =================
    input     range       output range
    ========  ==========  =================
    uint8     0 .. 255    0 .. 1 (float64)
    float     0 .. 1      0 .. 1 (float64)
    ========  ==========  =================

    Examples
    --------
    >>> img = np.zeros((2, 2, 3)); img[..., 0] = 0.5; img[0, 0] = 1.0
    >>> estimate_white(img, method="white-patch")
    array([1., 1., 1.])
    >>> estimate_white(img, method="gray-world")
    array([0.625, 0.25 , 0.25 ])
    """
    one_of(method, WHITE_METHODS, name="method")
    arr = np.asarray(image)
    if arr.ndim < 2 or arr.size == 0:
        raise ValueError(f"image must have shape (H, W, C) or (N, C) and not be empty; got {arr.shape}")
    if arr.dtype not in (np.uint8, np.float32, np.float64):
        raise TypeError(f"image must be uint8 or float32/float64, got dtype {arr.dtype}")
    scale = 1.0 / 255.0 if arr.dtype == np.uint8 else 1.0
    samples = arr.reshape(-1, arr.shape[-1])
    if method == "gray-world":
        white = samples.mean(axis=0, dtype=np.float64)
    elif method == "white-patch":
        white = samples.max(axis=0).astype(np.float64)
    elif method == "percentile":
        if not (0.0 < float(percentile) <= 100.0):
            raise ValueError(f"percentile must lie in (0, 100], got {percentile!r}")
        white = np.percentile(samples, float(percentile), axis=0).astype(np.float64)
    else:
        if not (np.isfinite(p) and float(p) >= 1.0):
            raise ValueError(f"p must be a finite number >= 1, got {p!r}")
        x = samples.astype(np.float64) * scale
        return np.mean(x ** float(p), axis=0) ** (1.0 / float(p))
    return white * scale
