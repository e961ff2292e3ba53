"""``white-patch``: the white-patch (max-RGB) assumption of Land's Retinex.

Land, E. H. and McCann, J. J., "Lightness and retinex theory", Journal of the Optical
Society of America 61(1), 1-11, 1971.

The brightest value of each channel is taken to be the white of the illuminant and is
mapped to full scale: ``g_c = 1 / w_c`` with ``w_c = max over pixels of I_c``. The
paper uses the maximum itself (``percentile=100``, the default); a lower percentile
makes the estimate robust to a few clipped or specular pixels (a common variant, not
the paper's). A channel whose white is below ``MIN_WHITE`` (black) keeps gain 1, and
gains are capped at ``max_gain``. A channel of one level has no brightest patch to
take for white (every pixel is as bright as the rest: a flat grey frame would turn
white), so its white is 1, gain 1. The white point is the global statistic.
"""

from __future__ import annotations

import numpy as np

from ..ops.channel_lut import affine_luts
from ..ops.white_estimate import estimate_white
from .registry import Method, Param

#: White (0..1 units) below which a channel is treated as black and left alone.
MIN_WHITE = 1e-6


def white_point(image: np.ndarray, *, percentile: float) -> np.ndarray:
    """Per-channel white in 0..1: the maximum (``percentile=100``) or that percentile;
    1 for a channel of one level (no patch stands out as white)."""
    if percentile >= 100.0:
        white = estimate_white(image, method="white-patch")
    else:
        white = estimate_white(image, method="percentile", percentile=percentile)
    pixels = image.reshape(-1, 3)
    return np.where(pixels.min(axis=0) == pixels.max(axis=0), 1.0, white)


def white_patch_gains(white: np.ndarray, *, max_gain: float) -> np.ndarray:
    """``min(1 / w_c, max_gain)`` for a white in 0..1; gain 1 for a black channel."""
    w = np.asarray(white, dtype=np.float64)
    ok = w > MIN_WHITE
    return np.minimum(np.where(ok, 1.0 / np.where(ok, w, 1.0), 1.0), max_gain)


def _statistics(image: np.ndarray, *, percentile: float) -> dict[str, np.ndarray]:
    return {"white": white_point(image, percentile=percentile)}


def _apply(x: np.ndarray, stats: dict, *, max_gain: float) -> np.ndarray:
    return np.clip(x * white_patch_gains(stats["white"], max_gain=max_gain), 0.0, 1.0)


def _luts(stats: dict, *, max_gain: float) -> np.ndarray:
    return affine_luts(gain=white_patch_gains(stats["white"], max_gain=max_gain))


METHOD = Method.from_statistics(
    name="white-patch",
    summary="White patch (max-RGB): scale each channel so its brightest value becomes white.",
    citation="Land and McCann, 'Lightness and retinex theory', JOSA 61(1), 1971",
    params=(
        Param(
            "percentile", 100.0, "percentile taken as white (100 = the maximum, as in the paper)", low=50.0, high=100.0
        ),
        Param("max_gain", 10.0, "largest per-channel gain", low=1.0, high=100.0),
    ),
    statistics=_statistics,
    apply=_apply,
    luts=_luts,
    uses=("max_gain",),
    family="colour-constancy",
)
