"""``fusion2018``: Ancuti, Ancuti, De Vleeschouwer and Bekaert's colour balance and fusion.

C. O. Ancuti, C. Ancuti, C. De Vleeschouwer and P. Bekaert, "Color balance and fusion
for underwater image enhancement", IEEE Trans. Image Processing 27(1), 379-393, 2018.
doi:10.1109/TIP.2017.2759252

Pipeline (the paper's Sec. III-IV):

1. red compensation, Eq. 4 with alpha = 1:
   ``I_rc = I_r + alpha (mean I_g - mean I_r)(1 - I_r) I_g``
   (:mod:`clearwater.ops.channel_compensation`; blue compensation, Eq. 5, is off by
   default as in the paper, which uses it only for turbid water);
2. gray-world white balance of the compensated image: each channel scaled so that its
   mean equals the mean of the three, clipped;
3. input 1: the white-balanced image gamma corrected, ``I^gamma``;
4. input 2: the white-balanced image sharpened by normalised unsharp masking, Eq. 6
   (:func:`clearwater.ops.normalized_unsharp.normalized_unsharp_mask`);
5. weights per input: Laplacian contrast, saliency (Achanta et al. 2009) and
   saturation, summed; normalised with the regulariser delta = 0.1
   (:mod:`clearwater.ops.fusion_weights`);
6. multi-scale fusion (Eq. 11, :func:`clearwater.ops.pyramid.pyramid_fusion`), clipped.

What the paper leaves open, and we chose: gamma = 2 (a darkening gamma, as the paper
describes the gamma input as increasing the contrast of bright regions: "the gamma
corrected image increases the difference between darker and lighter regions"); the
unsharp mask's Gaussian sigma = 3 pixels; the luminance of the weights is CIE L*/100;
5 pyramid levels. There is no authors' output in the shared data to check against;
the method is tested against its own float64 reference and on synthetic cases.

The compensation gain and the white-balance gains are the global statistics that the
stream layer smooths.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from ..ops.channel_compensation import compensate_channels, compensation_gains
from ..ops.colour_spaces import srgb_to_lab
from ..ops.fusion_weights import NORMALIZE_DELTA, laplacian_contrast, normalize_weights, saturation_weight
from ..ops.normalized_unsharp import normalized_unsharp_mask
from ..ops.pyramid import pyramid_fusion
from ..ops.saliency import saliency_from_lab
from .fusion2012 import lab_u8_to_float
from .registry import Method, Param

CITATION = (
    "C. O. Ancuti, C. Ancuti, C. De Vleeschouwer, P. Bekaert, 'Color balance and fusion for underwater image "
    "enhancement', IEEE TIP 27(1), 379-393, 2018"
)

PARAMS = (
    Param("alpha", 1.0, "red compensation strength (Eq. 4)", low=0.0, high=5.0),
    Param("alpha_blue", 0.0, "blue compensation strength (Eq. 5; for turbid water)", low=0.0, high=5.0),
    Param("gamma", 2.0, "gamma of input 1 (I^gamma)", low=0.1, high=5.0),
    Param("sigma", 3.0, "Gaussian sigma of the normalised unsharp mask (pixels)", low=0.3, high=50.0),
    Param("levels", 5, "pyramid levels of the multi-scale fusion", kind=int, low=1, high=16),
)

#: Smallest channel mean divided by in the gray-world gains (0..1 scale).
MIN_MEAN = 1.0 / 255.0


def balance_statistics(x: np.ndarray, *, alpha: float, alpha_blue: float) -> dict[str, np.ndarray]:
    """Compensation gains (red, blue) and gray-world gains (R, G, B) of a float image (0..1)."""
    means = np.array(cv2.mean(np.ascontiguousarray(x))[:3])
    comp = compensation_gains(means, red=alpha, blue=alpha_blue)
    # mean of the compensated channels: m_c + g_c * mean((1 - I_c) I_g), c = R, B
    g = x[..., 1]
    m = means.copy()
    if comp[0] > 0:
        m[0] += comp[0] * float(np.mean((1.0 - x[..., 0]) * g, dtype=np.float64))
    if comp[1] > 0:
        m[2] += comp[1] * float(np.mean((1.0 - x[..., 2]) * g, dtype=np.float64))
    m = np.minimum(m, 1.0)
    gains = m.mean() / np.maximum(m, MIN_MEAN)
    return {"compensation": comp, "gains": gains}


def white_balanced(x: np.ndarray, stats: dict) -> np.ndarray:
    """Steps 1-2 with given statistics: compensate, scale by the gray-world gains, clip; float64."""
    comp = compensate_channels(x, gains=np.asarray(stats["compensation"], dtype=np.float64))
    return np.clip(comp * np.asarray(stats["gains"], dtype=np.float64), 0.0, 1.0)


def fusion_weight(rgb: np.ndarray, lab: np.ndarray) -> np.ndarray:
    """Laplacian + saliency + saturation weight of one input (TIP 2018 Sec. IV-B)."""
    y = lab[..., 0] * lab.dtype.type(0.01)
    return laplacian_contrast(y) + saliency_from_lab(lab) + saturation_weight(rgb.astype(y.dtype, copy=False), y)


def fuse(balanced: np.ndarray, p: dict[str, Any], lab_of) -> np.ndarray:
    """Steps 3-6 on the white-balanced float image; ``lab_of`` converts an input to L*a*b*.

    A flat image (every channel one value) is returned as it is: it has no contrast for
    the gamma input to increase and no detail for the sharpened one, every weight map is
    zero, and the fusion would only average two tone curves (black would become 32).
    """
    dt = balanced.dtype
    flat = balanced.reshape(-1, balanced.shape[-1])
    if (flat.min(axis=0) == flat.max(axis=0)).all():
        return balanced
    first = np.power(balanced, dt.type(p["gamma"]))
    second = normalized_unsharp_mask(balanced, sigma=p["sigma"])
    inputs = [first, second]
    weights = normalize_weights([fusion_weight(x, lab_of(x)) for x in inputs], delta=NORMALIZE_DELTA)
    fused = pyramid_fusion(inputs, [w.astype(dt, copy=False) for w in weights], levels=p["levels"])
    return np.clip(fused, 0.0, 1.0)


def _lab_fast(x: np.ndarray) -> np.ndarray:
    u8 = np.clip(np.rint(x * np.float32(255.0)), 0, 255).astype(np.uint8)
    return lab_u8_to_float(cv2.cvtColor(u8, cv2.COLOR_RGB2LAB))


def _estimate(image: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    x = image.astype(np.float32) * np.float32(1.0 / 255.0) if image.dtype == np.uint8 else image
    return balance_statistics(x, alpha=p["alpha"], alpha_blue=p["alpha_blue"])


def _render(image: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    """Fast path: float32, the weights' L*a*b* from OpenCV's 8-bit conversion."""
    x = image.astype(np.float32) * np.float32(1.0 / 255.0)
    comp = np.asarray(stats["compensation"], dtype=np.float32)
    green = x[..., 1]
    if comp[0] > 0:
        x[..., 0] += comp[0] * (np.float32(1.0) - x[..., 0]) * green
    if comp[1] > 0:
        x[..., 2] += comp[1] * (np.float32(1.0) - x[..., 2]) * green
    balanced = np.clip(x * np.asarray(stats["gains"], dtype=np.float32), 0.0, 1.0)
    out = fuse(balanced, p, _lab_fast)
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    stats = balance_statistics(x, alpha=p["alpha"], alpha_blue=p["alpha_blue"])
    return fuse(white_balanced(x, stats), p, srgb_to_lab)


METHOD = Method(
    name="fusion2018",
    summary="Red compensation, gray world, then fusion of a gamma and a sharpened input (Ancuti et al. 2018).",
    citation=CITATION,
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="fusion",
)
