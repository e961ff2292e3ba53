"""``msrcr``: multi-scale Retinex with colour restoration (Jobson, Rahman and Woodell 1997).

Jobson, D. J., Rahman, Z. and Woodell, G. A., "A multiscale retinex for bridging the
gap between color images and the human observation of scenes", IEEE Transactions on
Image Processing 6(7), 965-976, 1997.

``R_i = C_i * MSR_i`` (see :mod:`clearwater.ops.retinex`): surrounds of 15, 80 and 250
pixels with equal weights, colour restoration with alpha = 125 and beta = 46, all the
paper's values. The paper maps the result to the display with a "canonical" gain and
offset (G = 192, b = -30) tuned to its log base and images; it says the final values
are clipped to the display range. Those constants do not carry over between
implementations, so, like the IPOL analysis of the method (Petro, Sbert and Morel,
"Multiscale Retinex", IPOL 4, 2014), we map by a saturating stretch instead: one pair
of limits for all three channels (so the colour restoration's channel ratios are
kept), cutting ``clip`` = 1 % at each end. Those limits are the global statistic.
A flat image (no spread of the Retinex output) is returned unchanged.
Wide surrounds are computed on a reduced grid for speed (error a few hundredths of a
level; the reference path blurs at full resolution).
"""

from __future__ import annotations

import numpy as np

from .._image import to_uint8
from ..ops.histogram_stretch import saturation_limits, stretch_between
from ..ops.retinex import (
    ALPHA_JOBSON1997,
    BETA_JOBSON1997,
    SIGMAS_JOBSON1997,
    colour_restoration,
    multi_scale_retinex,
)
from .registry import Method, Param

#: Spread of C * MSR below which the image is flat (no Retinex signal; what is left is
#: float32 rounding of the blurs, ~1e-5 here, against a spread of tens on real images): it
#: is returned as is.
FLAT = 1e-3


def _sigmas(sigma_small: float, sigma_mid: float, sigma_large: float) -> tuple[float, float, float]:
    return (sigma_small, sigma_mid, sigma_large)


def msrcr_raw(image255: np.ndarray, *, sigmas: tuple[float, ...], alpha: float, beta: float, exact: bool) -> np.ndarray:
    """``C_i * MSR_i`` of an RGB image in 0..255 (float32, or float64 when ``exact``)."""
    x = image255.astype(np.float64 if exact else np.float32)
    return colour_restoration(x, alpha=alpha, beta=beta) * multi_scale_retinex(x, sigmas=sigmas, exact=exact)


def _limits(raw: np.ndarray, clip: float) -> dict[str, np.ndarray]:
    lo, hi = saturation_limits(raw.reshape(-1, 1), low_percent=clip, high_percent=clip)
    return {"low": lo, "high": hi}


def _estimate(
    image: np.ndarray,
    *,
    sigma_small: float,
    sigma_mid: float,
    sigma_large: float,
    alpha: float,
    beta: float,
    clip: float,
) -> dict[str, np.ndarray]:
    raw = msrcr_raw(image, sigmas=_sigmas(sigma_small, sigma_mid, sigma_large), alpha=alpha, beta=beta, exact=False)
    return _limits(raw, clip)


def _display(raw: np.ndarray, image01: np.ndarray, low: float, high: float) -> np.ndarray:
    if high - low <= FLAT:  # a flat image has no Retinex signal: nothing to enhance
        return image01
    return stretch_between(raw, low=low, high=high)


def _render(
    image: np.ndarray,
    stats: dict,
    *,
    sigma_small: float,
    sigma_mid: float,
    sigma_large: float,
    alpha: float,
    beta: float,
    clip: float,
) -> np.ndarray:
    raw = msrcr_raw(image, sigmas=_sigmas(sigma_small, sigma_mid, sigma_large), alpha=alpha, beta=beta, exact=False)
    return to_uint8(_display(raw, image / 255.0, stats["low"][0], stats["high"][0]))


def _reference(
    image: np.ndarray,
    *,
    sigma_small: float,
    sigma_mid: float,
    sigma_large: float,
    alpha: float,
    beta: float,
    clip: float,
) -> np.ndarray:
    raw = msrcr_raw(
        image * 255.0, sigmas=_sigmas(sigma_small, sigma_mid, sigma_large), alpha=alpha, beta=beta, exact=True
    )
    lim = _limits(raw, clip)
    return _display(raw, image, lim["low"][0], lim["high"][0])


METHOD = Method(
    name="msrcr",
    summary="Multi-scale Retinex with colour restoration (surrounds 15/80/250 px), saturating display stretch.",
    citation="Jobson, Rahman and Woodell, 'A multiscale retinex for bridging the gap between color images and the "
    "human observation of scenes', IEEE TIP 6(7), 1997",
    params=(
        Param("sigma_small", SIGMAS_JOBSON1997[0], "smallest surround, pixels", low=1.0, high=2000.0),
        Param("sigma_mid", SIGMAS_JOBSON1997[1], "middle surround, pixels", low=1.0, high=2000.0),
        Param("sigma_large", SIGMAS_JOBSON1997[2], "largest surround, pixels", low=1.0, high=2000.0),
        Param("alpha", ALPHA_JOBSON1997, "colour restoration non-linearity", low=1.0, high=1000.0),
        Param("beta", BETA_JOBSON1997, "colour restoration gain", low=0.0, high=1000.0),
        Param("clip", 1.0, "percent saturated at each end by the display stretch", low=0.0, high=20.0),
    ),
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="retinex",
)
