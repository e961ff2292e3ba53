"""``rghs``: Huang et al.'s relative global histogram stretching for shallow water.

Huang, D., Wang, Y., Song, W., Sequeira, J. and Mavromatis, S., "Shallow-water image
enhancement using relative global histogram stretching based on adaptive parameter
acquisition", Proc. MultiMedia Modeling (MMM 2018), LNCS 10704, 453-465, 2018.

1. Contrast correction: gray-world equalisation of G and B only (red is the channel
   the water has eaten and is left to the stretch): ``theta_c = 0.5 / mean(I_c)`` moves
   the mean of each to mid-gray (0.5 on the 0..1 scale), capped at ``max_gain``.
2. Relative global histogram stretching of each of R, G, B,
   ``p_out = (p_in - I_min) (O_max - O_min) / (I_max - I_min) + O_min``, the input
   limits cut ``cut`` percent at each end of the channel's histogram.
3. Colour correction in CIELAB: L stretched linearly onto 0..100; a and b through the
   paper's S-shaped curve ``x' = x * phi^(1 - |x| / 128)`` with ``phi = 1.3``.

What the paper leaves open or we simplified: the paper derives the output range
``[O_min, O_max]`` of each channel adaptively from a Rayleigh fit of its histogram
and the channel's attenuation; we use the full range ``[0, 1]`` for all three (its
value when the fit allows full stretch), and ``cut`` = 0.5 %; the L stretch cuts
0.1 % at each end (``L_CUT``, our choice: a linear stretch between the extremes
would be driven by a few specular pixels). The paper's bilateral
denoising before step 3 is omitted (it does not change colour or contrast). Since
step 2 is an affine map per channel, step 1 changes the result only through the
values it saturates at 1 (the limits are taken after it); a flat channel is left as
it is. Gains and limits are the global statistics.
"""

from __future__ import annotations

import cv2
import numpy as np

from .._image import to_uint8
from ..ops.histogram_stretch import saturation_limits, stretch_between
from .registry import Method, Param

#: Curve base of the a/b S-model (Huang et al. 2018).
PHI_PAPER = 1.3
#: Percent cut at each end of L before its stretch (our choice, see the module notes).
L_CUT = 0.1
#: Mean that the G and B equalisation moves each channel to (0..1 scale; Huang et al. 2018).
GRAY_TARGET = 0.5
#: Mean below which a channel counts as empty (gain 1).
MIN_MEAN = 1e-6


def rghs_stats(x: np.ndarray, *, cut: float, max_gain: float) -> dict[str, np.ndarray]:
    """Gains and limits of RGHS for a float32 RGB image in 0..1."""
    means = x.reshape(-1, 3).mean(axis=0, dtype=np.float64)
    gain = np.ones(3)
    for c in (1, 2):
        if means[c] > MIN_MEAN:
            gain[c] = min(GRAY_TARGET / means[c], max_gain)
    y = np.clip(x * gain.astype(x.dtype), 0.0, 1.0)
    lo, hi = saturation_limits(y, low_percent=cut, high_percent=cut)
    stats = {"gain": gain, "low": lo, "high": hi}
    lab = cv2.cvtColor(_rgb_step(x, stats), cv2.COLOR_RGB2LAB)
    stats["l_low"], stats["l_high"] = saturation_limits(lab[..., 0], low_percent=L_CUT, high_percent=L_CUT)
    return stats


def _rgb_step(x: np.ndarray, stats: dict) -> np.ndarray:
    g = np.asarray(stats["gain"], dtype=np.float64)
    flat = (stats["high"] - stats["low"]) <= 1e-12
    g = np.where(flat, 1.0, g)  # a flat channel has no contrast to correct: left as it is
    # gain then clip then stretch is one clipped affine map (0 <= low <= high <= 1)
    return stretch_between(x, low=stats["low"] / g, high=stats["high"] / g)


def rghs_apply(x: np.ndarray, stats: dict, *, phi: float) -> np.ndarray:
    """RGHS with given statistics; float32 RGB 0..1 in and out."""
    lab = cv2.cvtColor(_rgb_step(x.astype(np.float32), stats), cv2.COLOR_RGB2LAB)
    lab[..., 0] = stretch_between(
        lab[..., 0], low=stats["l_low"][0], high=stats["l_high"][0], out_low=0.0, out_high=100.0
    )
    ab = lab[..., 1:]
    ab *= np.power(np.float32(phi), 1.0 - np.abs(ab) * np.float32(1.0 / 128.0))
    return np.clip(cv2.cvtColor(lab, cv2.COLOR_LAB2RGB), 0.0, 1.0)


def _estimate(image: np.ndarray, *, cut: float, phi: float, max_gain: float) -> dict[str, np.ndarray]:
    return rghs_stats(image.astype(np.float32) / np.float32(255.0), cut=cut, max_gain=max_gain)


def _render(image: np.ndarray, stats: dict, *, cut: float, phi: float, max_gain: float) -> np.ndarray:
    return to_uint8(rghs_apply(image.astype(np.float32) / np.float32(255.0), stats, phi=phi))


METHOD = Method(
    name="rghs",
    summary=(
        "Relative global histogram stretching: G/B equalisation, per-channel stretch, CIELAB L stretch and a/b S-curve."
    ),
    citation="Huang, Wang, Song, Sequeira and Mavromatis, 'Shallow-water image enhancement using relative global "
    "histogram stretching based on adaptive parameter acquisition', MMM 2018",
    params=(
        Param("cut", 0.5, "percent of each RGB histogram cut at each end", low=0.0, high=10.0),
        Param("phi", PHI_PAPER, "base of the a/b S-curve (1 = no colour boost)", low=1.0, high=3.0),
        Param("max_gain", 10.0, "largest G/B equalisation gain", low=1.0, high=100.0),
    ),
    render=_render,
    estimate=_estimate,
    family="stretching",
)
