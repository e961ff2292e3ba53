"""The thesis pipeline's parameters, constants and citation (Rajesh 2019)."""

from __future__ import annotations

from ...ops.chromatic_adaptation import CATS
from ...ops.clahe import matlab_clip_limit
from ...ops.white_estimate import WHITE_METHODS
from ..registry import Param

CITATION = (
    "V. Rajesh, 'Image Enhancement for Underwater Mining Applications', MSc thesis, ISEP/LSA, 2019; "
    "K. He, J. Sun, X. Tang, 'Single image haze removal using dark channel prior', TPAMI 2011; "
    "K. He, J. Sun, X. Tang, 'Guided image filtering', TPAMI 2013; K. He, J. Sun, 'Fast guided filter', 2015"
)

#: Smallest atmospheric light and white used (0..1): keeps divisions finite on black frames.
MIN_LIGHT = 1.0 / 255.0
MIN_WHITE = 1e-4
#: MATLAB adapthisteq ClipLimit of the thesis' CLAHE step (Rajesh 2019 Sec. 6), and
#: the same on OpenCV's scale (:func:`~clearwater.ops.clahe.matlab_clip_limit`): 136.15.
#: That is almost plain AHE: the transfer function's slope reaches 136, so noise and
#: any difference of its input are multiplied by up to 136. The method's default is
#: OpenCV's customary 2.0; ``--set clip_limit=136.15`` gives the thesis' value.
THESIS_CLAHE_CLIP = 0.53
THESIS_CLAHE_CLIP_OPENCV = matlab_clip_limit(THESIS_CLAHE_CLIP)

# --------------------------------------------------------------------------- params

P_STRETCH = (
    Param("clip_percent", 0.0, "percent of pixels saturated at each end by the stretch (0 = Eq. 6.1 min/max)", float, 0.0, 49.0),
)
P_SHARPEN = (
    Param("sigma", 1.0, "unsharp mask: Gaussian sigma in pixels", float, 0.3, 10.0),
    Param("amount", 0.8, "unsharp mask: detail gain", float, 0.0, 5.0),
    Param("threshold", 5.0, "unsharp mask: minimum |I - blur| sharpened, 0..255 scale", float, 0.0, 255.0),
)
P_DCP = (
    Param("patch", 15, "dark channel patch side in pixels", int, 1, 101),
    Param("omega", 0.95, "fraction of the haze removed (He et al. keep 1 - omega): t = 1 - omega * dark(I/A)", float, 0.0, 1.0),
    Param("t0", 0.1, "lower bound of the transmission", float, 0.01, 1.0),
    Param("radius", 60, "guided filter radius in pixels", int, 1, 500),
    Param("eps", 1e-4, "guided filter regularisation (0..1 guide)", float, 1e-8, 1.0),
    Param("top_fraction", 0.001, "fraction of the brightest dark-channel pixels that give A", float, 1e-5, 0.1),
    Param("grid", 0, "DCP grid factor s (0 = auto, H // 128 clipped to 1..8): A on the grid in both paths, the fast transmission too", int, 0, 16),
)
P_WHITE = (
    Param("white", "gray-world", "white estimate the adaptation starts from", str, choices=WHITE_METHODS),
    Param("white_percentile", 99.0, "percentile for white=percentile", float, 50.0, 100.0),
    Param("cat", "rajesh2019", "cone space of the von Kries step", str, choices=CATS),
)
P_BALANCE = (
    Param("balance", False, "apply the simple colour balance last", bool),
    Param("balance_clip", 0.5, "simple colour balance: percent saturated at each end", float, 0.0, 49.0),
)
P_CLAHE = (
    Param("clip_limit", 2.0, "CLAHE clip limit, OpenCV scale (the thesis' MATLAB 0.53 is 136.15)", float, 0.01, 1000.0),
    Param("tiles", 8, "CLAHE tile grid (tiles x tiles)", int, 1, 64),
)
