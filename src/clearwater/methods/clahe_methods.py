"""``clahe-rgb``, ``clahe-lab``, ``clahe-mix``: contrast-limited adaptive histogram equalisation.

CLAHE itself: Zuiderveld, K., "Contrast limited adaptive histogram equalization",
*Graphics Gems IV*, 474-485, Academic Press, 1994 (OpenCV's implementation is used).

``clahe-rgb``
    CLAHE on each of R, G and B independently.
``clahe-lab``
    CLAHE on the lightness L of CIELAB only, a and b kept (the variant of Kaur et al.
    that the thesis cites; the colour is not corrected, only the local contrast).
``clahe-mix``
    Hitam, M. S., Awalludin, E. A., Yussof, W. N. J. H. W. and Bachok, Z., "Mixture
    contrast limited adaptive histogram equalization for underwater image
    enhancement", Proc. Int. Conf. Computer Applications Technology (ICCAT), 2013.
    CLAHE is applied to R, G, B and, separately, to S and V of HSV; both results are
    brought back to RGB and combined pixel by pixel with the Euclidean norm. The paper
    writes the norm of the two values; we divide it by sqrt(2) (the root mean square,
    ``sqrt((a^2 + b^2) / 2)``) so that white stays white and the result needs no
    renormalisation. The paper used MATLAB's ``adapthisteq`` with a Rayleigh target
    distribution; OpenCV's CLAHE has only the uniform one, which we use.

Defaults: 8 x 8 tiles and a clip limit of 3.55 in OpenCV's units, the equivalent of
MATLAB's default normalised ``ClipLimit`` 0.01 (MATLAB clips each tile histogram at
``N/256 + 0.01 (N - N/256)`` counts, OpenCV at ``limit * N / 256``; the ratio is
``1 + 0.01 * 255 = 3.55``). CLAHE is local: these methods have no global statistics.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..ops.clahe import clahe, clahe_lab, matlab_clip_limit
from .registry import Method, Param

#: OpenCV clip limit equal to MATLAB adapthisteq's default ClipLimit = 0.01 (see module doc).
CLIP_MATLAB_DEFAULT = round(matlab_clip_limit(0.01), 6)

#: Tiles per side, as MATLAB's and OpenCV's defaults (8 x 8).
TILES_DEFAULT = 8


def clahe_channels(image: np.ndarray, *, channels: tuple[int, ...], clip_limit: float, tiles: int) -> np.ndarray:
    """CLAHE (:func:`clearwater.ops.clahe.clahe`) on the listed channels of a 3-channel uint8 array."""
    out = image.copy()
    for c in channels:
        out[:, :, c] = clahe(image[:, :, c], clip_limit=clip_limit, tile_grid=(tiles, tiles))
    return out


def _render_rgb(image: np.ndarray, stats: dict, *, clip_limit: float, tiles: int) -> np.ndarray:
    return clahe_channels(image, channels=(0, 1, 2), clip_limit=clip_limit, tiles=tiles)


def _render_lab(image: np.ndarray, stats: dict, *, clip_limit: float, tiles: int) -> np.ndarray:
    return clahe_lab(image, clip_limit=clip_limit, tile_grid=(tiles, tiles))


def _render_mix(image: np.ndarray, stats: dict, *, clip_limit: float, tiles: int) -> np.ndarray:
    rgb = clahe_channels(image, channels=(0, 1, 2), clip_limit=clip_limit, tiles=tiles).astype(np.float32)
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    hsv = clahe_channels(hsv, channels=(1, 2), clip_limit=clip_limit, tiles=tiles)
    via_hsv = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB).astype(np.float32)
    mixed = np.sqrt((rgb * rgb + via_hsv * via_hsv) * np.float32(0.5))
    return np.clip(np.rint(mixed), 0, 255).astype(np.uint8)


def _params() -> tuple[Param, ...]:
    return (
        Param(
            "clip_limit",
            CLIP_MATLAB_DEFAULT,
            "OpenCV CLAHE clip limit (3.55 = MATLAB ClipLimit 0.01)",
            low=0.1,
            high=100.0,
        ),
        Param("tiles", TILES_DEFAULT, "tiles per side of the CLAHE grid", kind=int, low=1, high=64),
    )


_ZUIDERVELD = "Zuiderveld, 'Contrast limited adaptive histogram equalization', Graphics Gems IV, 1994"

METHODS = {
    "clahe-rgb": Method(
        name="clahe-rgb",
        summary="CLAHE on each of R, G, B.",
        citation=_ZUIDERVELD,
        params=_params(),
        render=_render_rgb,
        family="stretching",
    ),
    "clahe-lab": Method(
        name="clahe-lab",
        summary="CLAHE on CIELAB lightness only (Kaur et al., as the thesis cites).",
        citation="Kaur et al. (CLAHE on CIELAB L, as cited by Rajesh 2019); " + _ZUIDERVELD,
        params=_params(),
        render=_render_lab,
        family="stretching",
    ),
    "clahe-mix": Method(
        name="clahe-mix",
        summary="Mixture CLAHE: CLAHE on RGB and on HSV (S, V), combined by the Euclidean norm.",
        citation="Hitam, Awalludin, Yussof and Bachok, 'Mixture contrast limited adaptive histogram "
        "equalization for underwater image enhancement', ICCAT 2013",
        params=_params(),
        render=_render_mix,
        family="stretching",
    ),
}
