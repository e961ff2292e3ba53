"""``retinex-fu2014``: Fu et al.'s Retinex-based enhancement of single underwater images.

X. Fu, P. Zhuang, Y. Huang, Y. Liao, X.-P. Zhang and X. Ding, "A retinex-based
enhancing approach for single underwater image", IEEE ICIP 2014, pp. 4572-4576.
doi:10.1109/ICIP.2014.7025927

The paper's three steps:

1. colour correction: each channel stretched between ``mean -/+ mu * std``
   (:func:`clearwater.ops.mean_std_stretch.mean_std_limits`), clipped;
2. in CIE L*a*b*, L* (scaled to 0..1) split into illumination ``I`` and reflectance
   ``R = L / I`` by a variational model;
3. illumination and reflectance enhanced separately, recombined, ``L' = R * f(I)``;
   a* and b* are kept; back to sRGB, clipped.

What we chose where the paper is open, or where we could not read it, to match the
authors' outputs on U45 (``../shared/datasets/u45/method_outputs/RB_retinex``; see
``benchmarks/bench_faithfulness.py``):

- ``mu = 3``. With the authors' L* put into our colour-corrected image, a* and b*
  match theirs best at mu = 3 (RMS 1.5 a*/b* units; 4.0 at mu = 2.3, 5.8 at mu = 2),
  and the result then reaches 43 dB: the colour correction is theirs, and everything
  else happens in L*;
- the illumination: the quadratic model ``||I - L||^2 + alpha ||grad I||^2``
  (:func:`clearwater.ops.variational_illumination.smooth_illumination`) with a small
  ``alpha = 0.3``, the reflectance kept as ``L / I``. The authors' model (alternating
  minimisation with a second prior on R) is not reproduced; their L* is, to first
  order, a global function of the corrected L*, and a heavily smoothed I made the
  match worse (alpha 100: 20.2 dB);
- the enhancement ``f(I) = l_max * equalize(I)^gamma``: global histogram equalisation
  of I (:func:`clearwater.ops.equalize_histogram.equalize_histogram`, 256 bins) scaled
  to ``l_max = 90`` L* units (in every one of the authors' 45 outputs L* tops out at
  89.9-90.4 and its distribution is close to uniform), with ``gamma = 1.1``: their
  mid-tones are a little darker than a uniform histogram (gamma 1.0: 25.5 dB, 1.1:
  26.2, 1.2: 25.7; one constant for all images, not fitted per image).

Measured on U45: about 26.2 dB PSNR to the authors' outputs. What still differs:
on low-contrast (hazy) images the authors' mid-tones are darker still than our curve
gives, so the darkening is image-dependent in their code; their local (reflectance)
enhancement is not reproduced. The worst images score about 21 dB (U45 34, hazy) while
the median image scores about 27.

A frame of one lightness has no illumination distribution to equalise (the
equalisation would lift any level to ``l_max``: grey 128 to 226), so its L* is kept.

The per-channel correction limits are the global statistic that a stream smooths.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from ..ops.channel_lut import apply_channel_luts
from ..ops.colour_spaces import lab_to_srgb, srgb_to_lab
from ..ops.equalize_histogram import equalize_histogram
from ..ops.histogram_stretch import stretch_between, stretch_luts
from ..ops.mean_std_stretch import mean_std_limits
from ..ops.variational_illumination import smooth_illumination
from .registry import Method, Param

CITATION = (
    "X. Fu, P. Zhuang, Y. Huang, Y. Liao, X.-P. Zhang, X. Ding, 'A retinex-based enhancing approach for "
    "single underwater image', IEEE ICIP 2014, pp. 4572-4576"
)

PARAMS = (
    Param("mu", 3.0, "colour correction: standard deviations on each side of the channel mean", low=0.1, high=10.0),
    Param("alpha", 0.3, "smoothness of the illumination (variational weight, pixels^2)", low=0.0, high=1e4),
    Param("l_max", 90.0, "L* of the brightest enhanced illumination", low=1.0, high=100.0),
    Param("gamma", 1.1, "exponent of the equalised illumination (> 1 darkens the mid-tones)", low=0.1, high=5.0),
    Param("bins", 256, "histogram bins of the illumination equalisation", kind=int, low=2, high=65536),
)

#: Smallest illumination (L*/100) divided by, so that R = L / I stays finite on black.
MIN_ILLUMINATION = 1e-3


def enhance_lightness(lightness: np.ndarray, p: dict[str, Any]) -> np.ndarray:
    """Steps 2-3 on L* (0..100): ``L' = R * l_max * equalize(I)^gamma``, clipped to 0..100."""
    dt = lightness.dtype
    if lightness.min() == lightness.max():  # one level: no illumination to equalise, L* is kept
        return np.clip(lightness, 0.0, 100.0).astype(dt, copy=False)
    s = lightness * dt.type(0.01)
    illum = np.maximum(smooth_illumination(s, alpha=p["alpha"]), dt.type(MIN_ILLUMINATION))
    reflect = np.maximum(s, dt.type(0.0)) / illum
    lifted = np.power(equalize_histogram(illum, bins=p["bins"]), dt.type(p["gamma"]))
    out = reflect * lifted * dt.type(p["l_max"])
    return np.clip(out, 0.0, 100.0).astype(dt, copy=False)


def _estimate(image: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    low, high = mean_std_limits(image, mu=p["mu"])
    return {"low": low, "high": high}


def _render(image: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    """Fast path: correction by tables, OpenCV's float32 L*a*b*, float32 decomposition."""
    corrected = apply_channel_luts(image, stretch_luts(low=stats["low"], high=stats["high"]))
    lab = cv2.cvtColor(corrected.astype(np.float32) * np.float32(1.0 / 255.0), cv2.COLOR_RGB2Lab)
    lab[..., 0] = enhance_lightness(np.ascontiguousarray(lab[..., 0]), p)
    rgb = cv2.cvtColor(lab, cv2.COLOR_Lab2RGB)
    return np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    """Float64 path: exact limits and CIE L*a*b* (D65) of :mod:`clearwater.ops.colour_spaces`."""
    low, high = mean_std_limits(x, mu=p["mu"])
    corrected = stretch_between(x, low=low, high=high).astype(np.float64)
    lab = srgb_to_lab(corrected)
    lab[..., 0] = enhance_lightness(lab[..., 0], p)
    return np.clip(lab_to_srgb(lab), 0.0, 1.0)


METHOD = Method(
    name="retinex-fu2014",
    summary=(
        "Mean/std colour correction, then Retinex on L*: equalised illumination times reflectance (Fu et al. 2014)."
    ),
    citation=CITATION,
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="retinex",
)
