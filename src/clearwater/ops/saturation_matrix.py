"""Saturation as a 3x3 matrix: a blend of each pixel with its own luma.

    out = Y + s * (I - Y),   Y = w . I   (w: ITU-R BT.601 luma weights)

is linear in ``I``: ``out = M I`` with ``M = s * Id + (1 - s) * 1 w^T``. ``s = 1`` is the
identity, ``s = 0`` gives grey (luma kept), ``s > 1`` saturates. As a matrix it folds
into the fused final pass with the other colour matrices. This is the linear
saturation control of Haeberli and Voorhies, "Image processing by interpolation
and extrapolation", IRIS Universe 28, 1994.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LUMA_BT601", "saturation_matrix"]

#: ITU-R BT.601 luma weights (R, G, B).
LUMA_BT601 = np.array([0.299, 0.587, 0.114])


def saturation_matrix(*, saturation: float = 1.0) -> np.ndarray:
    """``M = s * Id + (1 - s) * 1 w^T`` (3x3 float64; apply as ``rgb @ M.T``).

    Examples
    --------
    >>> m = saturation_matrix(saturation=0.0)
    >>> np.round(m @ np.array([1.0, 0.0, 0.0]), 3)
    array([0.299, 0.299, 0.299])
    """
    s = float(saturation)
    if not np.isfinite(s) or s < 0:
        raise ValueError(f"saturation must be a finite number >= 0, got {saturation!r}")
    return s * np.eye(3) + (1.0 - s) * np.outer(np.ones(3), LUMA_BT601)
