"""``ucm``: Iqbal et al.'s unsupervised colour correction method.

Iqbal, K., Odetayo, M., James, A., Salam, R. A. and Talib, A. Z. H., "Enhancing the
low quality images using unsupervised colour correction method", Proc. IEEE Int.
Conf. Systems, Man and Cybernetics (SMC), 1703-1709, 2010.

1. Colour equalisation (von Kries): the channel with the largest mean is the target;
   the other two are multiplied by ``mean_max / mean_c``.
2. Contrast correction in RGB, by the channel means of the input: the dominant
   channel (largest mean) is stretched towards the lower end, ``[lo, hi] -> [0, hi]``;
   the weakest (smallest mean) towards the upper end, ``[lo, hi] -> [lo, 1]``; the
   middle one to both, ``[lo, hi] -> [0, 1]``.
3. Conversion to HSI; S and I are stretched to the full range (hue kept).

The limits ``lo, hi`` cut ``clip`` = 0.2 % of the histogram at each end (our reading of
the paper's stretching limits; a parameter). The paper does not say how to cap the step-1 gains;
we cap them at ``max_gain``. All gains, limits and target ranges are the global
statistics.
"""

from __future__ import annotations

import numpy as np

from ..ops.histogram_stretch import saturation_limits, stretch_between
from ..ops.hsi import rescale_saturation_intensity, saturation_intensity
from .registry import Method, Param

#: Percent cut at each end of the histogram (our reading of Iqbal et al. 2010).
CLIP_PAPER = 0.2
#: Mean below which a channel counts as empty (gain 1).
MIN_MEAN = 1e-6


def ucm_stats(x: np.ndarray, *, clip: float, max_gain: float) -> dict[str, np.ndarray]:
    """All global statistics of UCM for a float RGB image in 0..1."""
    means = x.reshape(-1, 3).mean(axis=0)
    ok = means > MIN_MEAN
    gain = np.where(ok, means.max() / np.where(ok, means, 1.0), 1.0)
    gain = np.minimum(gain, max_gain)
    y = np.clip(x * gain.astype(x.dtype), 0.0, 1.0)
    lo, hi = saturation_limits(y, low_percent=clip, high_percent=clip)
    order = np.argsort(means, kind="stable")  # weakest, middle, dominant
    out_lo = np.zeros(3)
    out_hi = np.ones(3)
    out_lo[order[0]] = lo[order[0]]
    out_hi[order[2]] = hi[order[2]]
    stats = {"gain": gain, "low": lo, "high": hi, "out_low": out_lo, "out_high": out_hi}
    s, i = saturation_intensity(_rgb_step(x, stats))
    stats["s_low"], stats["s_high"] = saturation_limits(s, low_percent=clip, high_percent=clip)
    stats["i_low"], stats["i_high"] = saturation_limits(i, low_percent=clip, high_percent=clip)
    return stats


def _rgb_step(x: np.ndarray, stats: dict) -> np.ndarray:
    # gain, clip to 0..1, then stretch [lo, hi] -> [out_lo, out_hi]: since 0 <= lo <= hi <= 1
    # the first clip is implied by the second, so the whole step is one clipped affine map
    g = np.asarray(stats["gain"], dtype=np.float64)
    flat = (stats["high"] - stats["low"]) <= 1e-12
    if np.any(flat):  # no stretch defined: gain and clip only
        x = np.where(flat, np.clip(x * g.astype(x.dtype), 0, 1), x).astype(x.dtype, copy=False)
        g = np.where(flat, 1.0, g)
    return stretch_between(
        x, low=stats["low"] / g, high=stats["high"] / g, out_low=stats["out_low"], out_high=stats["out_high"]
    )


def ucm_apply(x: np.ndarray, stats: dict) -> np.ndarray:
    """UCM with given statistics on a float RGB image in 0..1 (float64 result)."""
    y = _rgb_step(x, stats)
    s, i = saturation_intensity(y)
    s2 = stretch_between(s, low=stats["s_low"][0], high=stats["s_high"][0])
    i2 = stretch_between(i, low=stats["i_low"][0], high=stats["i_high"][0])
    return rescale_saturation_intensity(y, saturation=s2, intensity=i2, s_old=s, i_old=i)


METHOD = Method.from_statistics(
    name="ucm",
    summary="Unsupervised colour correction: von Kries equalisation, directed RGB stretch, HSI S/I stretch.",
    citation="Iqbal, Odetayo, James, Salam and Talib, 'Enhancing the low quality images using unsupervised "
    "colour correction method', IEEE SMC 2010",
    params=(
        Param("clip", CLIP_PAPER, "percent of the histogram cut at each end of every stretch", low=0.0, high=10.0),
        Param("max_gain", 10.0, "largest equalisation gain", low=1.0, high=100.0),
    ),
    statistics=ucm_stats,
    apply=ucm_apply,
    family="stretching",
)
