"""The white the adaptation starts from, in linear light (both paths)."""

from __future__ import annotations

import numpy as np

from ...ops.colour_spaces import srgb_to_linear
from ...ops.white_estimate import estimate_white
from .params import MIN_WHITE


def _white(encoded: np.ndarray, p: dict) -> np.ndarray:
    """The white in linear light: the estimator on the sRGB-encoded pixels, then decoded."""
    w = estimate_white(encoded, method=p["white"], percentile=p["white_percentile"])
    return np.maximum(srgb_to_linear(w), MIN_WHITE)


def _white_from_hist(hist: np.ndarray, p: dict) -> np.ndarray:
    """:func:`_white` of the frame, exactly, from its (3, 256) histogram: the mean (gray
    world), the largest occupied level (white patch), numpy's linear interpolation
    between order statistics (percentile), the power mean (shades of gray, p = 6)."""
    levels = np.arange(256) / 255.0
    n = int(hist[0].sum())
    white = np.empty(3)
    for c in range(3):
        hc = hist[c].astype(np.float64)
        if p["white"] == "gray-world":
            white[c] = (hc * levels).sum() / n
        elif p["white"] == "white-patch":
            white[c] = levels[np.nonzero(hc)[0].max()]
        elif p["white"] == "shades-of-gray":
            white[c] = ((hc * levels**6.0).sum() / n) ** (1.0 / 6.0)
        else:
            pos = p["white_percentile"] / 100.0 * (n - 1)
            cum = np.cumsum(hist[c])
            rank = int(np.floor(pos))
            v0 = levels[np.searchsorted(cum, rank, side="right")]
            v1 = levels[np.searchsorted(cum, min(rank + 1, n - 1), side="right")]
            white[c] = v0 + (pos - rank) * (v1 - v0)
    return np.maximum(srgb_to_linear(white), MIN_WHITE)
