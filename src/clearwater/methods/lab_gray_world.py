"""``lab-gray-world``: Bianco et al.'s gray world in Ruderman's l-alpha-beta space.

Bianco, G., Muzzupappa, M., Bruno, F., Garcia, R. and Neumann, L., "A new color
correction method for underwater imaging", Int. Archives of the Photogrammetry,
Remote Sensing and Spatial Information Sciences XL-5/W5, 25-32, 2015.

The image is converted to l-alpha-beta (:mod:`clearwater.ops.lalphabeta`), where the
chromatic axes are nearly decorrelated; the gray-world assumption becomes "the mean
chromaticity is neutral", so the means of alpha and beta are subtracted (a shift of
the white point to the achromatic axis). The luminance is then enhanced by a
histogram cut and stretch. The paper leaves the cut and the domain of the stretch
open: we stretch the linear luminance ``Y = 10^(l / sqrt 3)`` (the geometric mean of
L, M, S) between its ``clip`` and ``100 - clip`` percentiles (1 % by default) onto
0..1, keeping alpha and beta. The means and the luminance limits are the global
statistics.
"""

from __future__ import annotations

import numpy as np

from ..ops.histogram_stretch import saturation_limits, stretch_between
from ..ops.lalphabeta import LMS_FLOOR, lab_ruderman_to_rgb, rgb_to_lab_ruderman
from .registry import Method, Param

SQRT3 = np.sqrt(3.0)


def _luminance(lum: np.ndarray) -> np.ndarray:
    return np.power(lum.dtype.type(10.0), lum * lum.dtype.type(1.0 / SQRT3))


def lab_gray_world_stats(x: np.ndarray, *, clip: float) -> dict[str, np.ndarray]:
    """Mean alpha, beta and the luminance stretch limits of a float RGB image in 0..1."""
    lab = rgb_to_lab_ruderman(x)
    ab = lab[..., 1:].reshape(-1, 2).mean(axis=0)
    lo, hi = saturation_limits(_luminance(lab[..., 0]), low_percent=clip, high_percent=clip)
    return {"ab_mean": ab, "y_low": lo, "y_high": hi}


def lab_gray_world_apply(x: np.ndarray, stats: dict) -> np.ndarray:
    """The method with given statistics; float64 RGB in 0..1."""
    lab = rgb_to_lab_ruderman(x)
    lab[..., 1:] -= np.asarray(stats["ab_mean"], dtype=lab.dtype)
    y = stretch_between(_luminance(lab[..., 0]), low=stats["y_low"][0], high=stats["y_high"][0])
    lab[..., 0] = lab.dtype.type(SQRT3) * np.log10(np.maximum(y, lab.dtype.type(LMS_FLOOR)))
    return np.clip(lab_ruderman_to_rgb(lab), 0.0, 1.0)


METHOD = Method.from_statistics(
    name="lab-gray-world",
    summary="Gray world in l-alpha-beta (centre alpha and beta) with a luminance cut-and-stretch.",
    citation="Bianco, Muzzupappa, Bruno, Garcia and Neumann, 'A new color correction method for underwater "
    "imaging', ISPRS Archives XL-5/W5, 2015",
    params=(Param("clip", 1.0, "percent of luminance cut at each end before the stretch", low=0.0, high=20.0),),
    statistics=lab_gray_world_stats,
    apply=lab_gray_world_apply,
    family="colour-constancy",
)
