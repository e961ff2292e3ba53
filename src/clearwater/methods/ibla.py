"""``ibla``: Peng and Cosman's restoration from image blurriness and light absorption.

Y.-T. Peng and P. C. Cosman, "Underwater image restoration based on image blurriness
and light absorption", IEEE Trans. Image Processing 26(4), 1579-1594, 2017.
doi:10.1109/TIP.2017.2663846

With ``S(a, v) = 1 / (1 + exp(-s (a - v)))``, s = 32, and ``F_s`` a min-max stretch
to 0..1:

1. blurriness (Eq. 7-9, :mod:`clearwater.ops.blurriness`): ``P_init`` from four
   Gaussian scales, ``P_r`` its local maximum (7x7), ``C_r`` holes filled;
2. background light B (Sec. III-B): three candidates, the mean colour of (a) the
   0.1 % blurriest pixels of ``C_r(P_r)`` (smallest values), (b) the lowest-variance
   and (c) the blurriest region found by a quadtree search
   (:mod:`clearwater.ops.quadtree`); per channel
   ``B_k = alpha * max_cand + (1 - alpha) * min_cand`` with
   ``alpha = S(fraction of gray pixels > 0.5, 0.2)``: a bright scene takes the
   brighter candidate;
3. depth (Sec. III-C): ``d_r = 1 - F_s(max_patch I_r)`` (red channel),
   ``d_d = 1 - F_s(max_patch I_r - max_patch max(I_g, I_b))`` (maximum intensity
   prior), ``d_b = 1 - F_s(C_r(P_r))`` (blurriness), blended
   ``d_n = theta_b [theta_a d_d + (1 - theta_a) d_r] + (1 - theta_b) d_b`` with
   ``theta_a = S(mean_k B_k, 0.5)``, ``theta_b = S(mean I_r, 0.1)``, refined by the
   guided filter; ``d_0 = 1 - max_{x,k} |B_k - I_k(x)| / max(B_k, 1 - B_k)`` and the
   distance ``d_a = D_inf (d_n + d_0)``, D_inf = 8 m;
4. transmission (Sec. III-D): ``t_r = exp(-beta_r d_a)``, beta_r = 1/7 per metre;
   ``t_k = t_r ^ (beta_k / beta_r)`` with the ratio of Zhao et al.
   ``beta_k / beta_r = B_r (m lambda_k + i) / (B_k (m lambda_r + i))``,
   m = -0.00113, i = 1.62517, lambda = 620, 540, 450 nm;
5. ``J_k = (I_k - B_k) / clip(t_k, 0.1, 0.9) + B_k``, clipped to 0..1.

Open details we chose (no authors' output is in the shared data to check them
against): "blurriest" is the smallest ``P`` (``P`` is large where the image is sharp);
``C_r`` is a grey closing instead of morphological reconstruction; the quadtree stops at
regions of at most 1/16 of the smaller side (at least 4 pixels); the guided filter
refining the depth has radius 30 and eps 1e-3 on the gray image; the alpha rule of
step 2 above.

B is the global statistic that a stream smooths.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from ..ops.blurriness import blurriness_init, blurriness_max, close_holes
from ..ops.guided_filter import fast_guided_filter, guided_filter
from ..ops.quadtree import quadtree_region
from .registry import Method, Param
from .udcp import grid_scale

CITATION = (
    "Y.-T. Peng, P. C. Cosman, 'Underwater image restoration based on image blurriness and light absorption', "
    "IEEE TIP 26(4), 1579-1594, 2017"
)

PARAMS = (
    Param(
        "patch", 7, "local-maximum square of the blurriness and red-channel maps (pixels)", kind=int, low=1, high=101
    ),
    Param("distance", 8.0, "D_inf: distance of the farthest scene point (metres)", low=0.1, high=100.0),
    Param("beta_red", 1.0 / 7.0, "attenuation coefficient of red (1/metre)", low=0.001, high=10.0),
    Param("t_low", 0.1, "lower bound of the transmissions", low=0.01, high=1.0),
    Param("t_high", 0.9, "upper bound of the transmissions", low=0.01, high=1.0),
    Param("radius", 30, "guided-filter radius refining the depth (pixels)", kind=int, low=1, high=500),
    Param("eps", 1e-3, "guided-filter regularisation", low=1e-8, high=1.0),
)

#: Steepness of the sigmoid S(a, v) (Peng and Cosman 2017, Eq. 14).
SIGMOID_SLOPE = 32.0
#: Wavelengths of R, G, B (nm) and the fit of Zhao et al. for the attenuation ratios (Eq. 22).
WAVELENGTHS_NM = np.array([620.0, 540.0, 450.0])
RATIO_M = -0.00113
RATIO_I = 1.62517
#: Fraction of the blurriest pixels averaged for the first background-light candidate.
TOP_FRACTION = 0.001
#: Smallest background light per channel (0..1 scale).
MIN_LIGHT = 1.0 / 255.0
#: Rec. 601 luma weights of the gray image.
LUMA = np.array([0.299, 0.587, 0.114])


def sigmoid(a: float, v: float) -> float:
    """``S(a, v) = 1 / (1 + exp(-s (a - v)))`` with s = 32 (Eq. 14)."""
    return float(1.0 / (1.0 + np.exp(-SIGMOID_SLOPE * (float(a) - float(v)))))


def _unit(x: np.ndarray) -> np.ndarray:
    """``F_s``: min-max stretch to 0..1 (a flat map becomes 0)."""
    lo, hi = float(x.min()), float(x.max())
    return (x - lo) * (1.0 / (hi - lo)) if hi > lo else np.zeros_like(x)


def _maps(x: np.ndarray, patch: int) -> tuple[np.ndarray, np.ndarray]:
    """(gray, C_r(P_r)) of a float RGB image."""
    gray = x @ LUMA.astype(x.dtype)
    blur = close_holes(blurriness_max(blurriness_init(gray), patch=patch), patch=patch)
    return gray, blur


def background_light(x: np.ndarray, gray: np.ndarray, blur: np.ndarray) -> np.ndarray:
    """Step 2: B from the three candidates, float64 (3,), 0..1 scale."""
    flat = x.reshape(-1, 3)
    n = max(1, int(blur.size * TOP_FRACTION))
    idx = np.argpartition(blur.reshape(-1), n - 1)[:n]
    cands = [flat[idx].astype(np.float64).mean(axis=0)]
    min_side = max(4, min(x.shape[:2]) // 16)
    for score, stat in ((gray, "var"), (blur, "mean")):
        top, bottom, left, right = quadtree_region(score, statistic=stat, min_side=min_side)
        cands.append(x[top:bottom, left:right].reshape(-1, 3).astype(np.float64).mean(axis=0))
    c = np.array(cands)
    alpha = sigmoid(float(np.mean(gray > 0.5)), 0.2)
    return np.maximum(alpha * c.max(axis=0) + (1.0 - alpha) * c.min(axis=0), MIN_LIGHT)


def restore(x: np.ndarray, B: np.ndarray, p: dict[str, Any], *, fast: bool) -> np.ndarray:
    """Steps 1, 3-5 with background light B on a float RGB image; same dtype, 0..1."""
    dt = x.dtype
    k = int(p["patch"])
    kernel = np.ones((k, k), np.uint8)
    gray, blur = _maps(x, k)
    red_max = cv2.dilate(np.ascontiguousarray(x[..., 0]), kernel)
    gb_max = cv2.dilate(np.ascontiguousarray(np.maximum(x[..., 1], x[..., 2])), kernel)
    d_r = 1.0 - _unit(red_max)
    d_d = 1.0 - _unit(red_max - gb_max)
    d_b = 1.0 - _unit(blur)
    theta_a = sigmoid(float(np.mean(B)), 0.5)
    theta_b = sigmoid(float(x[..., 0].mean(dtype=np.float64)), 0.1)
    d_n = theta_b * (theta_a * d_d + (1.0 - theta_a) * d_r) + (1.0 - theta_b) * d_b
    if fast:
        d_n = fast_guided_filter(gray, d_n.astype(dt), radius=p["radius"], eps=p["eps"], scale=grid_scale(x.shape))
    else:
        d_n = guided_filter(gray, d_n.astype(dt), radius=p["radius"], eps=p["eps"])
    d_n = np.clip(d_n, 0.0, 1.0)
    Bc = B.astype(np.float64)
    span = np.maximum(Bc, 1.0 - Bc)
    d_0 = 1.0 - float(np.max([np.abs(x[..., c] - Bc[c]).max() / span[c] for c in range(3)]))
    d_a = p["distance"] * (d_n + max(d_0, 0.0))
    t_r = np.exp(-p["beta_red"] * d_a)
    ratios = Bc[0] * (RATIO_M * WAVELENGTHS_NM + RATIO_I) / (Bc * (RATIO_M * WAVELENGTHS_NM[0] + RATIO_I))
    out = np.empty_like(x)
    for c in range(3):
        t = np.clip(t_r ** ratios[c], p["t_low"], max(p["t_high"], p["t_low"]))
        out[..., c] = (x[..., c] - dt.type(Bc[c])) / t.astype(dt) + dt.type(Bc[c])
    return np.clip(out, 0.0, 1.0)


def _estimate(image: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    x = image.astype(np.float32) * np.float32(1.0 / 255.0) if image.dtype == np.uint8 else image
    gray, blur = _maps(x, int(p["patch"]))
    return {"background": background_light(x, gray, blur)}


def _render(image: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    x = image.astype(np.float32) * np.float32(1.0 / 255.0)
    out = restore(x, np.asarray(stats["background"], dtype=np.float64), p, fast=True)
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    x = x.astype(np.float64)
    return restore(x, _estimate(x, **p)["background"], p, fast=False)


METHOD = Method(
    name="ibla",
    summary=(
        "Restoration with depth from blurriness, red and max-intensity priors, per-channel attenuation (Peng and "
        "Cosman 2017)."
    ),
    citation=CITATION,
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="restoration",
)
