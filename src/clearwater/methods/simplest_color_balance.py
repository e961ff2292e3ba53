"""``simplest-color-balance``: Limare et al.'s saturating per-channel stretch.

Limare, N., Lisani, J.-L., Morel, J.-M., Petro, A. B. and Sbert, C., "Simplest Color
Balance", Image Processing On Line 1, 297-315, 2011. doi:10.5201/ipol.2011.llmps-scb

Each of R, G, B is stretched independently by an affine map so that ``s1`` percent of
its pixels saturate to 0 and ``s2`` percent to 255 (the paper's RGB mode; the limits
are its order statistics, see :mod:`clearwater.ops.histogram_stretch`). The paper
leaves s1 and s2 to the user (its demo lets them range over 0..100); we use 1 % each,
the defaults of the authors' IPOL demo (Smin = Smax = 1). A little less scores higher
against the paired references here (s1 = s2 = 0.5 %: 21.19 dB on uieb_t90_subset and
21.49 dB on lsui_test_sample, against 20.95 and 21.06 at 1 %), which matches the
figures "about 21.2 and 21.5 dB" that the project's targets quote; the registry keeps
the authors' value. A flat channel is left unchanged. The limits are the global
statistic.
"""

from __future__ import annotations

import numpy as np

from ..ops.histogram_stretch import saturation_limits, stretch_between, stretch_luts
from .registry import Method, Param


def _statistics(image: np.ndarray, *, s1: float, s2: float) -> dict[str, np.ndarray]:
    low, high = saturation_limits(image, low_percent=s1, high_percent=s2)
    return {"low": low, "high": high}


def _apply(x: np.ndarray, stats: dict) -> np.ndarray:
    return stretch_between(x, low=stats["low"], high=stats["high"])


def _luts(stats: dict) -> np.ndarray:
    return stretch_luts(low=stats["low"], high=stats["high"])


METHOD = Method.from_statistics(
    name="simplest-color-balance",
    summary="Simplest colour balance: stretch each channel, saturating s1 % dark and s2 % bright pixels.",
    citation="Limare, Lisani, Morel, Petro and Sbert, 'Simplest Color Balance', IPOL 1, 2011",
    params=(
        Param("s1", 1.0, "percent of pixels saturated to black, per channel", low=0.0, high=49.0),
        Param("s2", 1.0, "percent of pixels saturated to white, per channel", low=0.0, high=49.0),
    ),
    statistics=_statistics,
    apply=_apply,
    luts=_luts,
    family="stretching",
)
