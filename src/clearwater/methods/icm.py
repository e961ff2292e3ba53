"""``icm``: Iqbal et al.'s integrated colour model.

Iqbal, K., Abdul Salam, R., Osman, A. and Talib, A. Z., "Underwater image enhancement
using an integrated colour model", IAENG International Journal of Computer Science
34(2), 239-244, 2007.

1. Contrast stretching of each of R, G, B by the linear map
   ``p_out = (p_in - c) (b - a) / (d - c) + a`` from the channel's lowest and highest
   values ``c, d`` onto the full range ``[a, b] = [0, 1]``.
2. Conversion to HSI; saturation S and intensity I are stretched the same way
   (hue kept), and the image converted back to RGB.

The paper takes ``c`` and ``d`` as the extremes present in the channel; that is the
default ``clip = 0`` (percent of pixels allowed to saturate at each end). A positive
``clip`` takes order statistics instead (robust to a few outliers; not in the paper).
The HSI step uses the exact hue-preserving form of :mod:`clearwater.ops.hsi`. The six
pairs of limits are the global statistics.
"""

from __future__ import annotations

import numpy as np

from ..ops.histogram_stretch import saturation_limits, stretch_between
from ..ops.hsi import rescale_saturation_intensity, saturation_intensity
from .registry import Method, Param


def _stretched_rgb(x: np.ndarray, stats: dict) -> np.ndarray:
    return stretch_between(x, low=stats["rgb_low"], high=stats["rgb_high"])


def icm_stats(x: np.ndarray, *, clip: float) -> dict[str, np.ndarray]:
    """All limits of ICM for a float image in 0..1."""
    lo, hi = saturation_limits(x, low_percent=clip, high_percent=clip)
    stats = {"rgb_low": lo, "rgb_high": hi}
    s, i = saturation_intensity(_stretched_rgb(x, stats))
    stats["s_low"], stats["s_high"] = saturation_limits(s, low_percent=clip, high_percent=clip)
    stats["i_low"], stats["i_high"] = saturation_limits(i, low_percent=clip, high_percent=clip)
    return stats


def icm_apply(x: np.ndarray, stats: dict) -> np.ndarray:
    """ICM with given limits on a float image in 0..1 (float64 result)."""
    y = _stretched_rgb(x, stats)
    s, i = saturation_intensity(y)
    s2 = stretch_between(s, low=stats["s_low"][0], high=stats["s_high"][0])
    i2 = stretch_between(i, low=stats["i_low"][0], high=stats["i_high"][0])
    return rescale_saturation_intensity(y, saturation=s2, intensity=i2, s_old=s, i_old=i)


METHOD = Method.from_statistics(
    name="icm",
    summary="Integrated colour model: stretch R, G, B, then S and I of HSI.",
    citation="Iqbal, Abdul Salam, Osman and Talib, 'Underwater image enhancement using an integrated "
    "colour model', IAENG Int. J. Computer Science 34(2), 2007",
    params=(
        Param(
            "clip",
            0.0,
            "percent of pixels saturated at each end of every stretch (0 = extremes, as the paper)",
            low=0.0,
            high=10.0,
        ),
    ),
    statistics=icm_stats,
    apply=icm_apply,
    family="stretching",
)
