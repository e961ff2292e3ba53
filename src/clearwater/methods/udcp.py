"""``udcp``: the underwater dark channel prior of Drews et al.

P. L. J. Drews, E. R. Nascimento, S. S. C. Botelho and M. F. M. Campos, "Underwater
depth estimation and image restoration based on single images", IEEE Computer
Graphics and Applications 36(2), 24-35, 2016 (and Drews et al., "Transmission
estimation in underwater single images", ICCV Workshops 2013).

The image-formation model ``I = J t + A (1 - t)`` as in He et al.'s DCP, with the dark
channel taken over green and blue only (:mod:`clearwater.ops.underwater_dark_channel`):

1. ``dark = min_patch min(G, B)``, patch 15 x 15;
2. background light A: among the 0.1 % pixels of largest ``dark``, the colour of the
   brightest (largest R+G+B) input pixel
   (:func:`clearwater.ops.dark_channel.atmospheric_light`, ``mode="brightest"``);
3. ``t = 1 - omega * min_patch min_{G,B}(I_c / A_c)``, omega = 0.95;
4. t refined (Drews et al. use Levin's soft matting) and ``J = (I - A) / max(t, t0) + A``,
   t0 = 0.1, for all three channels, clipped to 0..1.

What we chose to match the authors' outputs on U45
(``../shared/datasets/u45/method_outputs/UDCP``; see ``benchmarks/bench_faithfulness.py``):
the refinement is He et al.'s guided filter (radius 50, eps 1e-3, the Rec. 601 gray
image as guide) in place of soft matting (without refinement: 25.0 dB; radius 30: 28.8;
80: 29.8); the brightest of the top 0.1 % (the mean of their colours: 29.1 dB; patch 9:
24.3; these alternatives were scored with a float64 prototype of the same pipeline).
Measured on U45: 30.2 dB PSNR (SSIM 0.942) to the authors' outputs, with the fast path
as with the float64 reference (30.16 and 30.20 dB). What still differs:
on hazy scenes with a bright bluish background (U45 22, 31-36) the authors' result
has a much brighter red channel (their A_red is lower than ours: they pick the light
elsewhere), and those images score 10-20 dB while the median image scores about 31 dB.

A is the global statistic that a stream smooths.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from ..ops.dark_channel import atmospheric_light, luma, recover
from ..ops.guided_filter import fast_guided_filter, guided_filter
from ..ops.underwater_dark_channel import underwater_dark_channel, underwater_transmission
from .registry import Method, Param

CITATION = (
    "P. L. J. Drews, E. R. Nascimento, S. S. C. Botelho, M. F. M. Campos, 'Underwater depth estimation and "
    "image restoration based on single images', IEEE CG&A 36(2), 2016; Drews et al., ICCV Workshops 2013"
)

PARAMS = (
    Param("patch", 15, "side of the dark-channel square (pixels)", kind=int, low=1, high=101),
    Param("omega", 0.95, "fraction of the haze removed", low=0.0, high=1.0),
    Param("t0", 0.1, "lower bound of the transmission", low=0.01, high=1.0),
    Param("top_fraction", 0.001, "fraction of the largest dark-channel pixels searched for A", low=1e-6, high=1.0),
    Param("radius", 50, "guided-filter radius refining t (pixels)", kind=int, low=1, high=500),
    Param("eps", 1e-3, "guided-filter regularisation", low=1e-8, high=1.0),
)

#: Largest grid reduction of the fast path's guided filter (He and Sun 2015 use 4).
FAST_SCALE = 4
#: Image side (pixels) per step of grid reduction: 256x256 filters at full resolution,
#: 720p on a grid 2 times smaller, 1080p and above 4 times.
SIDE_PER_SCALE = 256


def grid_scale(shape: tuple[int, ...]) -> int:
    """Grid reduction for the fast guided filter: ``clip(min(H, W) // 256, 1, 4)``."""
    return int(min(max(min(shape[0], shape[1]) // SIDE_PER_SCALE, 1), FAST_SCALE))


#: Smallest background light per channel (0..1 scale): keeps I / A finite on black frames.
MIN_LIGHT = 1.0 / 255.0


def _estimate(image: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    dark = underwater_dark_channel(image, patch=p["patch"])
    atm = atmospheric_light(image, dark, top_fraction=p["top_fraction"], mode="brightest")
    return {"atmospheric": np.maximum(atm, MIN_LIGHT)}


def restore(x: np.ndarray, atmospheric: np.ndarray, p: dict[str, Any]) -> np.ndarray:
    """Steps 3-4 on a float RGB image (0..1) with background light A; float64, 0..1."""
    t = underwater_transmission(x, atmospheric, omega=p["omega"], patch=p["patch"])
    t = guided_filter(luma(x), t, radius=p["radius"], eps=p["eps"])
    return recover(x, np.clip(t, 0.0, 1.0), atmospheric, t0=p["t0"])


def _render(image: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    """Fast path: the same steps in float32, the guided filter on a grid up to 4 times
    smaller for large frames (He and Sun's fast guided filter,
    :func:`clearwater.ops.guided_filter.fast_guided_filter`; see :func:`grid_scale`)."""
    A = np.asarray(stats["atmospheric"], dtype=np.float64)
    x = image.astype(np.float32) * np.float32(1.0 / 255.0)
    inv_a = (1.0 / np.maximum(A, MIN_LIGHT)).astype(np.float32)
    t = np.float32(1.0) - np.float32(p["omega"]) * underwater_dark_channel(x * inv_a, patch=p["patch"])
    guide = cv2.cvtColor(x, cv2.COLOR_RGB2GRAY)
    t = fast_guided_filter(guide, t, radius=p["radius"], eps=p["eps"], scale=grid_scale(image.shape))
    inv_t = np.float32(1.0) / np.clip(t, np.float32(p["t0"]), np.float32(1.0))
    a32 = A.astype(np.float32)
    out = (x - a32) * inv_t[..., None] + a32
    return np.clip(np.rint(out * np.float32(255.0)), 0, 255).astype(np.uint8)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    return restore(x, _estimate(x, **p)["atmospheric"], p)


METHOD = Method(
    name="udcp",
    summary=(
        "Underwater dark channel prior (green and blue only) with a guided-filter transmission (Drews et al. 2016)."
    ),
    citation=CITATION,
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="restoration",
)
