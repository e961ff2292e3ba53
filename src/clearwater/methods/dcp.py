"""``dcp``: He's dark channel prior dehazing alone (K. He, J. Sun, X. Tang, CVPR 2009 /
TPAMI 2011), with the guided filter (He, Sun, Tang, ECCV 2010 / TPAMI 2013) refining
the transmission.

Reference path: :func:`clearwater.ops.dark_channel.dehaze` at full resolution in
float64. Fast path: the same method with the dark channel, A, the transmission and the
guided-filter coefficients on a grid ``s`` times smaller (MIN-pooled dark channel,
fast guided filter of He and Sun 2015) and one fused recovery pass at full
resolution (:mod:`clearwater.ops._fused`). A (the statistic a stream smooths) is the
mean colour of the brightest 0.1 % of the dark channel (He takes the single brightest
pixel; the mean is steadier between frames and between resolutions).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..ops.dark_channel import dehaze
from .rajesh2019 import CITATION, MIN_LIGHT, P_DCP, grid_atmospheric_light
from .rajesh2019.fast import _fast_dehaze, _grid_estimate
from .registry import Method


def _estimate(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return _grid_estimate(frame, p, stretch=False, want_white=False)


def _render(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    return _fast_dehaze(frame, stats, p, stretch=False, sharpen=False, matrix=None)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    atm = grid_atmospheric_light(x, p)
    return dehaze(
        x, patch=p["patch"], omega=p["omega"], t0=p["t0"], radius=p["radius"], eps=p["eps"],
        atmospheric=np.maximum(atm, MIN_LIGHT),
    )


METHOD = Method(
    name="dcp",
    summary="Dark channel prior dehazing (He et al. 2011) with a guided-filter transmission.",
    citation=CITATION.split("; K. He, J. Sun, 'Fast")[0].split("; ", 1)[1] + "; K. He, J. Sun, 'Fast guided filter', 2015",
    params=P_DCP,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="restoration",
)
