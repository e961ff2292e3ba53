"""``dcp``: He's dark channel prior dehazing alone (K. He, J. Sun, X. Tang, CVPR 2009 /
TPAMI 2011), with the guided filter (He, Sun, Tang, ECCV 2010 / TPAMI 2013) refining
the transmission.

Reference path: :func:`clearwater.ops.dark_channel.dehaze` at full resolution in
float64. Fast path: the same method with the dark channel, A, the transmission and the
guided-filter coefficients on a grid ``s`` times smaller (MIN-pooled dark channel,
fast guided filter of He and Sun 2015) and one fused recovery pass at full
resolution (:mod:`clearwater.ops.grid_dehaze`). A (the statistic a stream smooths) is the
mean colour of the brightest 0.1 % of the dark channel (He takes the single brightest
pixel; the mean is steadier between frames and between resolutions).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..ops.dark_channel import dehaze
from ..ops.grid_dehaze import CITATION, MIN_LIGHT, fast_dehaze, grid_atmospheric_light, grid_estimate
from .registry import Method, Param

P_DCP = (
    Param("patch", 15, "dark channel patch side in pixels", int, 1, 101),
    Param(
        "omega",
        0.95,
        "fraction of the haze removed (He et al. keep 1 - omega): t = 1 - omega * dark(I/A)",
        float,
        0.0,
        1.0,
    ),
    Param("t0", 0.1, "lower bound of the transmission", float, 0.01, 1.0),
    Param("radius", 60, "guided filter radius in pixels", int, 1, 500),
    Param("eps", 1e-4, "guided filter regularisation (0..1 guide)", float, 1e-8, 1.0),
    Param("top_fraction", 0.001, "fraction of the brightest dark-channel pixels that give A", float, 1e-5, 0.1),
    Param(
        "grid",
        0,
        "DCP grid factor s (0 = auto, H // 128 clipped to 1..8): A on the grid in both paths, the fast transmission "
        "too",
        int,
        0,
        16,
    ),
)


def _estimate(frame: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    return grid_estimate(frame, p)


def _render(frame: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    return fast_dehaze(frame, stats, p)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    atm = grid_atmospheric_light(x, p)
    return dehaze(
        x,
        patch=p["patch"],
        omega=p["omega"],
        t0=p["t0"],
        radius=p["radius"],
        eps=p["eps"],
        atmospheric=np.maximum(atm, MIN_LIGHT),
    )


METHOD = Method(
    name="dcp",
    summary="Dark channel prior dehazing (He et al. 2011) with a guided-filter transmission.",
    citation=CITATION,
    params=P_DCP,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="restoration",
)
