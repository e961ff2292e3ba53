"""``red-channel-prior``: Galdran et al.'s automatic red-channel restoration.

Galdran, A., Pardo, D., Picon, A. and Alvarez-Gila, A., "Automatic Red-Channel
underwater image restoration", Journal of Visual Communication and Image
Representation 26, 132-145, 2015.

The dark channel prior (He et al. 2011) fails underwater because red is absorbed: the
red channel of a haze-free underwater image is dark only after inversion. The paper's
red channel prior is

    J^RED(x) = min_{y in Omega(x)} min(1 - J_R(y), J_G(y), J_B(y)) ~ 0,

which with the formation model ``I = J t + A (1 - t)`` gives the transmission

    t(x) = 1 - omega * min_{y in Omega(x)} min((1 - I_R(y)) / (1 - A_R), I_G(y) / A_G, I_B(y) / A_B),

refined with the guided filter and inverted, ``J = (I - A) / max(t, t0) + A``.

Choices where the paper leaves room: the background light A is the mean colour of the
0.1 % pixels where the red channel of the input is largest (the paper takes A from the
brightest red-channel pixels; the mean is steadier on video); Omega is 15 x 15,
omega = 0.95 and t0 = 0.1, He's DCP values, which the method builds on (our choice); the refinement is the
fast guided filter of :mod:`clearwater.ops.guided_filter` (radius 60, eps 1e-4, on a
grid 4 times smaller), guided by the luma. For artificially lit scenes the paper
adds the saturation to the minimum, ``min(..., lambda * min_Omega Sat)`` with
``Sat = (max - min) / max`` of each pixel, so that the white light of a lamp is not
taken for haze; it is here as ``saturation_weight`` (lambda), off by default (0)
because the paper's value could not be checked. A is the global statistic.
"""

from __future__ import annotations

import cv2
import numpy as np

from .._image import to_uint8
from ..ops.dark_channel import atmospheric_light, luma, recover
from ..ops.guided_filter import fast_guided_filter
from .registry import Method, Param

#: Keeps 1 - A_R and A_G, A_B away from zero in the normalisation of t.
A_FLOOR = 1e-3


def _min_filter(x: np.ndarray, patch: int) -> np.ndarray:
    return x if patch == 1 else cv2.erode(x, np.ones((patch, patch), np.uint8))


def red_channel(x: np.ndarray, *, patch: int) -> np.ndarray:
    """``min over Omega of min(1 - R, G, B)`` of a float RGB image in 0..1 (float32 (H, W))."""
    x = x.astype(np.float32, copy=False)
    m = np.minimum(np.minimum(1.0 - x[..., 0], x[..., 1]), x[..., 2])
    return _min_filter(m, patch)


def saturation(x: np.ndarray) -> np.ndarray:
    """HSV saturation ``(max - min) / max`` of a float RGB image (0 where max = 0), float32."""
    x = x.astype(np.float32, copy=False)
    mx = np.maximum(np.maximum(x[..., 0], x[..., 1]), x[..., 2])
    mn = np.minimum(np.minimum(x[..., 0], x[..., 1]), x[..., 2])
    return np.where(mx > 0, (mx - mn) / np.maximum(mx, np.float32(1e-12)), np.float32(0.0)).astype(np.float32)


def red_transmission(
    x: np.ndarray, background: np.ndarray, *, omega: float, patch: int, saturation_weight: float = 0.0
) -> np.ndarray:
    """Coarse transmission of the red channel prior (module formula), float32 (H, W)."""
    A = np.asarray(background, dtype=np.float64)
    x = x.astype(np.float32, copy=False)
    r = (1.0 - x[..., 0]) * np.float32(1.0 / max(1.0 - A[0], A_FLOOR))
    g = x[..., 1] * np.float32(1.0 / max(A[1], A_FLOOR))
    b = x[..., 2] * np.float32(1.0 / max(A[2], A_FLOOR))
    m = np.minimum(np.minimum(r, g), b)
    if saturation_weight > 0.0:
        m = np.minimum(m, np.float32(saturation_weight) * saturation(x))
    return 1.0 - np.float32(omega) * _min_filter(m, patch)


def _estimate(
    image: np.ndarray, *, patch: int, omega: float, t0: float, radius: int, eps: float, saturation_weight: float
) -> dict[str, np.ndarray]:
    x = image.astype(np.float32) / np.float32(255.0)
    # A from the pixels where the red channel prior is largest (the most haze-like)
    return {"background": atmospheric_light(x, red_channel(x, patch=patch), top_fraction=0.001, mode="mean")}


def _render(
    image: np.ndarray,
    stats: dict,
    *,
    patch: int,
    omega: float,
    t0: float,
    radius: int,
    eps: float,
    saturation_weight: float,
) -> np.ndarray:
    x = image.astype(np.float32) / np.float32(255.0)
    t = red_transmission(x, stats["background"], omega=omega, patch=patch, saturation_weight=saturation_weight)
    t = fast_guided_filter(luma(x).astype(np.float32), t, radius=radius, eps=eps, scale=4)
    return to_uint8(recover(x, np.clip(t, 0.0, 1.0), stats["background"], t0=t0))


METHOD = Method(
    name="red-channel-prior",
    summary="Red channel prior: DCP on (1 - R, G, B) for underwater haze, guided-filter transmission.",
    citation="Galdran, Pardo, Picon and Alvarez-Gila, 'Automatic Red-Channel underwater image restoration', "
    "J. Visual Communication and Image Representation 26, 2015",
    params=(
        Param("patch", 15, "side of the minimum-filter square Omega, pixels", kind=int, low=1, high=101),
        Param("omega", 0.95, "fraction of the haze removed", low=0.0, high=1.0),
        Param("t0", 0.1, "lower bound of the transmission", low=0.01, high=1.0),
        Param("radius", 60, "guided filter radius, pixels", kind=int, low=1, high=500),
        Param("eps", 1e-4, "guided filter regularisation", low=1e-8, high=1.0),
        Param(
            "saturation_weight", 0.0, "lambda of the saturation term for artificial light (0 = off)", low=0.0, high=10.0
        ),
    ),
    render=_render,
    estimate=_estimate,
    family="restoration",
)
