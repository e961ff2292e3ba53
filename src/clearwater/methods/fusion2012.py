"""``fusion2012``: Ancuti, Ancuti, Haber and Bekaert's underwater fusion (CVPR 2012).

C. Ancuti, C. O. Ancuti, T. Haber and P. Bekaert, "Enhancing underwater images and
videos by fusion", IEEE CVPR 2012, pp. 81-88. doi:10.1109/CVPR.2012.6247661

Pipeline (the paper's Sec. 4):

1. white balance of the input -> input 1;
2. input 1 denoised by a bilateral filter, then its luminance (CIE L*) equalised by
   CLAHE -> input 2;
3. per input, four weight maps from its luminance ``Y = L*/100``: Laplacian contrast
   ``|lap Y|``, local contrast ``|Y - G_5 Y|``, saliency (Achanta et al. 2009) and
   exposedness ``exp(-(Y - 0.5)^2 / (2 * 0.25^2))``, summed and normalised across the
   two inputs (:mod:`clearwater.ops.fusion_weights`);
4. multi-scale fusion: Laplacian pyramids of the inputs blended with Gaussian
   pyramids of the weights (:func:`clearwater.ops.pyramid.pyramid_fusion`), clipped.

What the paper leaves open, chosen to match the authors' own outputs on U45
(``../shared/datasets/u45/method_outputs/FE_fusion``, see
``benchmarks/bench_faithfulness.py``):

- the white balance. The paper describes a gray-world variant; the authors' outputs
  have every channel spanning 0..255 with about 1 % of the pixels clipped at each
  end, the signature of a per-channel saturating stretch, and Limare's simplest colour
  balance with 1 % at each end (order statistics, :mod:`clearwater.ops.histogram_stretch`)
  matches them best of the white balances we tried (gray world: 16.4 dB, 1 %
  stretch: 25.8 dB, with the rest of a float64 prototype of this pipeline unchanged). The per-channel limits
  are the global statistic that the stream layer smooths;
- CLAHE clip limit 3 (OpenCV units) on 8x8 tiles of L* (clip 2: -1.3 dB);
- the bilateral filter: 5-pixel diameter, sigma_color 0.05 (0..1 units), sigma_space 3;
- 5 pyramid levels (3 to 8 levels change the match by under 0.03 dB);
- the luminance of the weights: CIE L*/100.

Measured on U45 (45 images, 256x256): 27.0 dB PSNR (SSIM 0.934) to the authors'
outputs with these defaults, 28.0 dB without the exposedness weight and the bilateral filter
(``exposedness=False, bilateral=False``). What still differs: the authors' red
channel on the blue images 16-30 (raw red mean about 5/255) is stretched much harder
than a 1 % stretch does (their outputs put red at about 100/255 on average there, ours
at about 50): their white balance is not exactly ours, and those images score 14-18 dB
while the median image scores about 30 dB. The temporal part of the paper (for video)
is the stream layer's smoothing of the white-balance limits here.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from ..ops.channel_lut import apply_channel_luts
from ..ops.clahe import clahe_lab
from ..ops.colour_spaces import srgb_to_lab
from ..ops.fusion_weights import EXPOSEDNESS_SIGMA, exposedness, laplacian_contrast, local_contrast, normalize_weights
from ..ops.histogram_stretch import saturation_limits, stretch_between, stretch_luts
from ..ops.pyramid import pyramid_fusion
from ..ops.saliency import saliency_from_lab
from .registry import Method, Param

CITATION = (
    "C. Ancuti, C. O. Ancuti, T. Haber, P. Bekaert, 'Enhancing underwater images and videos by fusion', "
    "IEEE CVPR 2012, pp. 81-88"
)

PARAMS = (
    Param(
        "saturation", 1.0, "white balance: percent of pixels saturated at each end of each channel", low=0.0, high=20.0
    ),
    Param("clahe_clip", 3.0, "CLAHE clip limit of input 2 (OpenCV units)", low=0.1, high=40.0),
    Param("clahe_tiles", 8, "CLAHE tiles per side", kind=int, low=1, high=64),
    Param("bilateral", True, "denoise input 2 with a bilateral filter before CLAHE", kind=bool),
    Param("sigma_color", 0.05, "bilateral range sigma (0..1 units)", low=0.001, high=1.0),
    Param("sigma_space", 3.0, "bilateral spatial sigma (pixels)", low=0.1, high=50.0),
    Param("exposedness", True, "use the exposedness weight (sigma 0.25)", kind=bool),
    Param("levels", 5, "pyramid levels of the multi-scale fusion", kind=int, low=1, high=16),
)

#: Diameter of the bilateral filter's window (pixels).
BILATERAL_DIAMETER = 5


def lab_u8_to_float(lab_u8: np.ndarray) -> np.ndarray:
    """OpenCV's 8-bit L*a*b* (L* scaled to 0..255, a* and b* offset by 128) as float32 CIE units."""
    lab = lab_u8.astype(np.float32)
    lab[..., 0] *= np.float32(100.0 / 255.0)
    lab[..., 1:] -= np.float32(128.0)
    return lab


def fusion_weight(lab: np.ndarray, *, use_exposedness: bool = True) -> np.ndarray:
    """Sum of the 2012 weight maps of one input from its L*a*b* (Laplacian, local contrast,
    saliency, exposedness), with ``Y = L*/100``; in the dtype of ``lab``."""
    y = lab[..., 0] * lab.dtype.type(0.01)
    w = laplacian_contrast(y) + local_contrast(y) + saliency_from_lab(lab)
    if use_exposedness:
        w = w + exposedness(y, sigma=EXPOSEDNESS_SIGMA)
    return w


def fuse_inputs(inputs: list[np.ndarray], labs: list[np.ndarray], p: dict[str, Any]) -> np.ndarray:
    """Step 3 and 4: weights of each input, normalised, then the pyramid blend, clipped to 0..1."""
    dt = inputs[0].dtype
    weights = normalize_weights([fusion_weight(lab, use_exposedness=p["exposedness"]) for lab in labs])
    fused = pyramid_fusion(inputs, [w.astype(dt, copy=False) for w in weights], levels=p["levels"])
    return np.clip(fused, 0.0, 1.0)


def second_input_reference(balanced: np.ndarray, p: dict[str, Any]) -> np.ndarray:
    """Input 2 of the float path: bilateral filter (float32, OpenCV), then CLAHE on L* (float64)."""
    second = balanced
    if p["bilateral"]:
        second = cv2.bilateralFilter(
            np.ascontiguousarray(balanced, dtype=np.float32), BILATERAL_DIAMETER, p["sigma_color"], p["sigma_space"]
        )
        second = np.clip(second, 0.0, 1.0).astype(np.float64)
    tiles = int(p["clahe_tiles"])
    return clahe_lab(second, clip_limit=p["clahe_clip"], tile_grid=(tiles, tiles)).astype(np.float64)


def _estimate(image: np.ndarray, **p: Any) -> dict[str, np.ndarray]:
    low, high = saturation_limits(image, low_percent=p["saturation"], high_percent=p["saturation"])
    return {"low": low, "high": high}


def _render(image: np.ndarray, stats: dict, **p: Any) -> np.ndarray:
    """Fast path: 8-bit white balance (tables), bilateral, CLAHE and L*a*b* (OpenCV), float32 fusion."""
    balanced = apply_channel_luts(image, stretch_luts(low=stats["low"], high=stats["high"]))
    second = balanced
    if p["bilateral"]:
        second = cv2.bilateralFilter(balanced, BILATERAL_DIAMETER, p["sigma_color"] * 255.0, p["sigma_space"])
    tiles = int(p["clahe_tiles"])
    second = clahe_lab(second, clip_limit=p["clahe_clip"], tile_grid=(tiles, tiles))
    inputs = [x.astype(np.float32) * np.float32(1.0 / 255.0) for x in (balanced, second)]
    labs = [lab_u8_to_float(cv2.cvtColor(x, cv2.COLOR_RGB2LAB)) for x in (balanced, second)]
    out = fuse_inputs(inputs, labs, p)
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    """Float64 path: exact order-statistic limits, CIE L*a*b* in float64 (CLAHE itself is 8-bit)."""
    low, high = saturation_limits(x, low_percent=p["saturation"], high_percent=p["saturation"])
    balanced = stretch_between(x, low=low, high=high).astype(np.float64)
    second = second_input_reference(balanced, p)
    return fuse_inputs([balanced, second], [srgb_to_lab(balanced), srgb_to_lab(second)], p)


METHOD = Method(
    name="fusion2012",
    summary="Fusion of a white-balanced and a CLAHE-enhanced input with four weight maps (Ancuti et al. 2012).",
    citation=CITATION,
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="fusion",
)
