"""The thesis pipeline's parameters, constants and citation (Rajesh 2019)."""

from __future__ import annotations

from ...ops.chromatic_adaptation import CATS
from ...ops.clahe import matlab_clip_limit
from ...ops.grid_dehaze import CITATION as DCP_CITATION
from ...ops.grid_dehaze import MIN_LIGHT
from ...ops.white_estimate import WHITE_METHODS
from ..dcp import P_DCP
from ..registry import Param

__all__ = [
    "CITATION",
    "MIN_LIGHT",
    "MIN_WHITE",
    "P_BALANCE",
    "P_CLAHE",
    "P_DCP",
    "P_SHARPEN",
    "P_STRETCH",
    "P_WHITE",
    "THESIS_CLAHE_CLIP",
    "THESIS_CLAHE_CLIP_OPENCV",
]

CITATION = (
    "V. Rajesh, 'Image Enhancement for Underwater Mining Applications', MSc thesis, ISEP/LSA, 2019; " + DCP_CITATION
)

#: Smallest white used (0..1): keeps divisions finite on black frames (the smallest
#: atmospheric light is :data:`~clearwater.ops.grid_dehaze.MIN_LIGHT`).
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
    Param(
        "clip_percent",
        0.0,
        "percent of pixels saturated at each end by the stretch (0 = Eq. 6.1 min/max)",
        float,
        0.0,
        49.0,
    ),
)
P_SHARPEN = (
    Param("sigma", 1.0, "unsharp mask: Gaussian sigma in pixels", float, 0.3, 10.0),
    Param("amount", 0.8, "unsharp mask: detail gain", float, 0.0, 5.0),
    Param("threshold", 5.0, "unsharp mask: minimum |I - blur| sharpened, 0..255 scale", float, 0.0, 255.0),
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
