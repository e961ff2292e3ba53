"""Hierarchical quadtree search for a region, as used to find the background light.

Kim et al. ("Optimized contrast enhancement for real-time image and video dehazing",
JVCIR 2013) and Peng and Cosman (TIP 2017, Sec. III-B) find the background light in
the region that a quadtree search selects: split the current region into four
quadrants, keep the one with the best score (the lowest variance, or the largest
blurriness), and repeat until the region is small.

=========  ==================  ==================================
argument   range               dtype
=========  ==================  ==================================
score_map  any real values     float (H, W), lower is better
returned   (top, bottom, left, right) bounds of the region, ints
=========  ==================  ==================================
"""

from __future__ import annotations

import numpy as np

from .._checks import positive_int

__all__ = ["quadtree_region"]


def quadtree_region(score_map: np.ndarray, *, statistic: str = "mean", min_side: int = 8) -> tuple[int, int, int, int]:
    """Region ``(top, bottom, left, right)`` (half-open) reached by repeatedly keeping the
    quadrant of lowest ``statistic`` of ``score_map`` ("mean" or "var") until its
    larger side is at most ``min_side`` (or it cannot be split). Ties keep the first
    quadrant in the order top-left, top-right, bottom-left, bottom-right.

    Examples
    --------
    >>> m = np.ones((16, 16)); m[8:, 8:] = 0.0
    >>> quadtree_region(m, min_side=8)
    (8, 16, 8, 16)
    """
    a = np.asarray(score_map, dtype=np.float64)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"score_map must be a non-empty (H, W) array, got shape {a.shape}")
    if statistic not in ("mean", "var"):
        raise ValueError(f"statistic must be 'mean' or 'var', got {statistic!r}")
    positive_int(min_side, name="min_side")
    top, bottom, left, right = 0, a.shape[0], 0, a.shape[1]
    while max(bottom - top, right - left) > min_side and bottom - top >= 2 and right - left >= 2:
        mr, mc = (top + bottom) // 2, (left + right) // 2
        quads = [(top, mr, left, mc), (top, mr, mc, right), (mr, bottom, left, mc), (mr, bottom, mc, right)]
        scores = []
        for t, b, c0, c1 in quads:
            block = a[t:b, c0:c1]
            scores.append(float(block.mean() if statistic == "mean" else block.var()))
        top, bottom, left, right = quads[int(np.argmin(scores))]
    return top, bottom, left, right
