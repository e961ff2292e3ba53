"""``shades-of-gray``: Finlayson and Trezzi's Minkowski-norm colour constancy.

Finlayson, G. D. and Trezzi, E., "Shades of gray and colour constancy", Proc. IS&T/SID
12th Color Imaging Conference, 37-41, 2004.

The illuminant is estimated by the Minkowski p-norm mean of each channel,

    e_c = ( mean over pixels of I_c^p )^(1/p),

which is gray world at p = 1 and white patch as p -> infinity; the paper found p = 6
best on its data set (the default). The image is corrected with the von Kries gains
``g_c = mean(e) / e_c`` (the paper normalises e but leaves the output brightness open;
we keep the mean of the estimate, like ``gray-world``), capped at ``max_gain``; a black
channel keeps gain 1. ``e`` is the global statistic.
"""

from __future__ import annotations

import numpy as np

from ..ops.channel_lut import affine_luts
from ..ops.white_estimate import estimate_white
from .gray_world import gray_world_gains
from .registry import Method, Param

#: The Minkowski norm the paper found best on its data (Finlayson and Trezzi 2004).
P_PAPER = 6.0


def _statistics(image: np.ndarray, *, p: float) -> dict[str, np.ndarray]:
    return {"illuminant": estimate_white(image, method="shades-of-gray", p=p)}


def _apply(x: np.ndarray, stats: dict, *, max_gain: float) -> np.ndarray:
    return np.clip(x * gray_world_gains(stats["illuminant"], max_gain=max_gain), 0.0, 1.0)


def _luts(stats: dict, *, max_gain: float) -> np.ndarray:
    return affine_luts(gain=gray_world_gains(stats["illuminant"], max_gain=max_gain))


METHOD = Method.from_statistics(
    name="shades-of-gray",
    summary="Shades of gray: illuminant from the Minkowski p-norm of each channel (p = 6), von Kries gains.",
    citation="Finlayson and Trezzi, 'Shades of gray and colour constancy', IS&T/SID Color Imaging Conf. 2004",
    params=(
        Param("p", P_PAPER, "Minkowski norm (1 = gray world, large = white patch)", low=1.0, high=64.0),
        Param("max_gain", 10.0, "largest per-channel gain", low=1.0, high=100.0),
    ),
    statistics=_statistics,
    apply=_apply,
    luts=_luts,
    uses=("max_gain",),
    family="colour-constancy",
)
