"""Pooling onto a grid of ``s x s`` blocks (the grid of the fast dark channel prior).

Block ``(i, j)`` covers rows ``i*s .. i*s+s-1`` and columns ``j*s .. j*s+s-1``, clipped
at the far edges (the last row and column of blocks may be smaller). The grid is
``ceil(H / s) x ceil(W / s)``.

MIN-pooling is what the dark channel needs on a coarse grid: the dark channel is a
minimum, so the minimum over a block followed by an erosion over ``k`` blocks is the
dark channel over a ``k s`` square aligned to the blocks. Averaging instead lifts the
dark channel wherever a block mixes dark and bright pixels (the fast guided filter of
K. He and J. Sun, "Fast guided filter", arXiv:1505.00996, 2015, subsamples its inputs;
mean-pooling the dark channel put the fast path about 16 dB further from the reference).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .._checks import one_of, positive_int

__all__ = ["REDUCTIONS", "block_pool", "grid_shape"]

#: Valid ``reduce`` values of :func:`block_pool`.
REDUCTIONS = ("min", "max", "mean")


def grid_shape(height: int, width: int, factor: int) -> tuple[int, int]:
    """``(ceil(H / s), ceil(W / s))``."""
    s = int(factor)
    return -(-int(height) // s), -(-int(width) // s)


def block_pool(image: np.ndarray, *, factor: int, reduce: str = "mean") -> np.ndarray:
    """Reduce each ``factor x factor`` block of ``image`` to one value per channel.

    Parameters
    ----------
    image : ndarray
        ``(H, W)`` or ``(H, W, C)``, any real dtype.
    factor : int
        Block side ``s >= 1``.
    reduce : {"min", "max", "mean"}
        The reduction over a block's pixels (clipped blocks at the far edges use the
        pixels they hold).

    Returns
    -------
    ndarray
        float64, ``(ceil(H/s), ceil(W/s))`` or ``(ceil(H/s), ceil(W/s), C)``.
    """
    a = np.asarray(image)
    if a.ndim not in (2, 3) or a.size == 0:
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {a.shape}")
    s = positive_int(factor, name="factor")
    one_of(reduce, REDUCTIONS, name="reduce")
    x = a.astype(np.float64)
    squeeze = x.ndim == 2
    if squeeze:
        x = x[..., None]
    h, w, c = x.shape
    gh, gw = grid_shape(h, w, s)
    padded = np.full((gh * s, gw * s, c), np.nan)
    padded[:h, :w] = x
    blocks = padded.reshape(gh, s, gw, s, c)
    reducers: dict[str, Callable[..., Any]] = {"min": np.nanmin, "max": np.nanmax, "mean": np.nanmean}
    fn = reducers[reduce]
    out = fn(blocks, axis=(1, 3))
    return out[..., 0] if squeeze else out
