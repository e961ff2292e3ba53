"""``clearwater``: the project's own default method.

A short chain of global operations, each from the literature, whose statistics are
estimated on a small copy of the frame and applied at full resolution in one fused
pass (the frame is read once for the statistics and once by the pass that writes the result):

1. **Lamp compensation** (:mod:`clearwater.ops.lamp_compensation`). On scenes lit
   unevenly by the robot's own lamps, divide out part of a smoothed illumination
   field ``L`` (Retinex's illumination-reflectance model):
   ``I1 = min(I * clip((mean L / L) ** (lamp * w), 1/4, 4), 1)``, with ``w`` in 0..1
   rising with the coefficient of variation of ``L`` (0 for evenly lit scenes).
2. **Red and blue compensation** (Ancuti et al., TIP 2018, Eq. 4-5;
   :mod:`clearwater.ops.channel_compensation`):
   ``I2_r = I1_r + red * max(m_g - m_r, 0) * (1 - I1_r) * I1_g``, likewise blue with
   ``blue``; ``m`` the channel means of ``I1``.
3. **Percentile stretch** per channel (Limare et al., IPOL 2011, "Simplest Color
   Balance"; :mod:`clearwater.ops.histogram_stretch`): ``low_c`` and ``high_c`` saturate
   ``low_percent`` and ``high_percent`` of the pixels of ``I2``;
   ``I3 = clip((I2 - low) / (high - low), 0, 1)``, a span under ``MIN_SPAN`` widened
   to it about the level it then keeps (:func:`_span`). Stretching each
   channel to the full range is the white balance (a von Kries-type diagonal
   adaptation with an offset); red compensation first keeps the red channel from
   being stretched out of noise alone, which is Ancuti et al.'s point.
4. **Tone and saturation**: ``I4 = M_s T(I3)`` with the cubic tone curve
   ``T(y) = y + y (1 - y) (midtone + contrast (2 y - 1))`` (``T(0) = 0``, ``T(1) = 1``;
   ``midtone < 0`` darkens the middle tones, ``contrast > 0`` is an S-curve; monotone
   while ``|midtone| + |contrast| <= 1``) and ``M_s`` the luma-preserving saturation
   matrix (:mod:`clearwater.ops.saturation_matrix`): stretching a strongly cast image
   oversaturates it, and ``saturation < 1`` gives it back a natural look. A
   polynomial rather than a power law, so the fused kernel computes it exactly with
   a few multiplications.
5. **Blend**: ``out = (1 - mix) * I4 + mix * I``; a little of the input keeps texture
   that the stretch clipped and tempers the strongest corrections.

Global statistics (``estimate``, computed on a copy block-averaged by a power of
two so that its long side is at most ``stats_size``): ``lamp_gain`` (a 9x16 gain
grid), ``compensation`` (the two gains of step 2), ``low`` and ``high`` (step 3).
``render`` applies them with the fused numba kernel
:func:`clearwater.ops._global_colour_pass.render_kernel`; ``reference`` is the same
computation written plainly in float64.

Parameters were chosen on ``lsui_test_sample`` only (a coordinate search on mean PSNR
+ 30 mean SSIM); ``uieb_t90_subset`` and the EUVP sets are held out. See
docs/default-method.md for the results.
"""

from __future__ import annotations

from typing import Any

import cv2
import numba
import numpy as np

from .._threads import helper_pool
from ..ops._channel_means import channel_means
from ..ops._compensated_planes import compensated_planes
from ..ops._global_colour_pass import render_kernel
from ..ops._halve import halve_u8_to_f32
from ..ops.channel_compensation import compensate_channels, compensation_gains
from ..ops.histogram_stretch import saturation_limits
from ..ops.lamp_compensation import (
    GRID_COLS,
    GRID_ROWS,
    gain_grid,
    illumination_grid,
    nonuniformity_weight,
    upsample_grid,
)
from ..ops.saturation_matrix import saturation_matrix
from .registry import Method, Param, checked_stats

__all__ = ["METHOD", "MIN_SPAN", "STAT_KEYS", "BAND_PIXELS"]

#: Smallest stretch span (0..1 scale): a channel is amplified at most 20 times, and a
#: flat channel keeps its level instead of becoming black or white.
MIN_SPAN = 0.05
#: The statistics ``estimate`` returns and ``render`` needs, with their shapes.
STAT_KEYS = {"lamp_gain": (GRID_ROWS, GRID_COLS), "compensation": (2,), "low": (3,), "high": (3,)}

#: Fewest pixels worth a band of their own when ``render`` splits a frame over threads
#: (smaller bands cost more in hand-offs between threads than they save).
BAND_PIXELS = 2**18

PARAMS = (
    Param("red", 1.2, "red compensation strength alpha (Ancuti et al. 2018, Eq. 4; paper: 1)", float, 0.0, 3.0),
    Param("blue", 0.2, "blue compensation strength (Ancuti et al. 2018, Eq. 5), for turbid water", float, 0.0, 3.0),
    Param("low_percent", 0.5, "percent of pixels saturated to black in each channel", float, 0.0, 20.0),
    Param("high_percent", 0.16, "percent of pixels saturated to white in each channel", float, 0.0, 20.0),
    Param("midtone", -0.075, "tone curve: < 0 darkens, > 0 brightens the middle tones", float, -0.5, 0.5),
    Param("contrast", 0.1, "tone curve: > 0 an S-curve (more contrast), < 0 flatter", float, -0.5, 0.5),
    Param("saturation", 0.71, "saturation after the stretch (1 = unchanged, 0 = grey)", float, 0.0, 2.0),
    Param("mix", 0.1, "weight of the input blended into the output", float, 0.0, 1.0),
    Param("lamp", 0.25, "strength of lamp hot-spot/fall-off compensation on unevenly lit scenes", float, 0.0, 1.0),
    Param("stats_size", 256, "long side (px) of the copy the statistics are estimated on", int, 16, 4096),
)


def _small(image: np.ndarray, stats_size: int) -> np.ndarray:
    """Block means over ``f x f`` pixels, ``f`` the smallest power of two that brings
    the long side to at most ``stats_size``.

    Done as ``log2 f`` halvings, each an exact 2x2 mean (OpenCV's bilinear resize at
    scale 1/2 averages each 2x2 block; an odd last row or column is dropped first).
    In float64 this equals an ``f x f`` area average exactly; on uint8 each halving
    rounds once, in the first halving (the rest run in float32), and costs less than
    ``cv2.resize(..., INTER_AREA)``. The second
    halving of an RGB uint8 frame reads the rounded uint8 half directly (one compiled
    pass, the same float32 values as converting it first and halving with OpenCV).
    """
    x = image
    while _halves(x, stats_size):
        h, w = x.shape[0] // 2, x.shape[1] // 2
        x = cv2.resize(x[: 2 * h, : 2 * w], (w, h), interpolation=cv2.INTER_LINEAR)
        if x.dtype == np.uint8:  # round once only: the later, smaller halvings in float
            rgb = x.ndim == 3 and x.shape[2] == 3
            x = _halve_to_float32(x) if rgb and _halves(x, stats_size) else x.astype(np.float32)
    return x


def _halves(x: np.ndarray, stats_size: int) -> bool:
    return max(x.shape[0], x.shape[1]) > stats_size and min(x.shape[0], x.shape[1]) >= 2


def _halve_to_float32(x: np.ndarray) -> np.ndarray:
    """``cv2.resize(x.astype(np.float32))`` at scale 1/2 for uint8 RGB ``x``, to the bit, in one pass."""
    hh, ww = x.shape[0], x.shape[1]
    h, w = hh // 2, ww // 2
    out = np.empty((h, w, 3), np.float32)
    halve_u8_to_f32(np.ascontiguousarray(x).reshape(hh, ww * 3), out.reshape(h, w * 3))
    return out


def _stats_from_small(
    small: np.ndarray,
    *,
    red: float,
    blue: float,
    low_percent: float,
    high_percent: float,
    lamp: float,
    plain: bool = False,
) -> dict[str, np.ndarray]:
    """All global statistics from a small float64 RGB frame in 0..1.

    The fast path (``plain=False``, the estimate of a C-contiguous frame) takes the
    channel means and the compensated channels from compiled kernels that give numpy's
    values to the bit (:mod:`clearwater.ops._channel_means`,
    :mod:`clearwater.ops._compensated_planes`); ``plain`` (the
    reference) uses numpy and the operations themselves.
    """
    if low_percent + high_percent >= 100.0:
        raise ValueError(f"low_percent + high_percent must be below 100, got {low_percent!r} + {high_percent!r}")
    illum = illumination_grid(small)
    strength = lamp * nonuniformity_weight(illum)
    gain = gain_grid(illum, strength=strength)
    lit = np.minimum(small * upsample_grid(gain, small.shape[:2])[..., None], 1.0) if strength > 0 else small
    fast = not plain and lit.dtype == np.float64 and lit.ndim == 3 and lit.shape[2] == 3 and lit.flags.c_contiguous
    comp = compensation_gains(channel_means(lit) if fast else lit.mean(axis=(0, 1)), red=red, blue=blue)
    if fast:  # channel planes: (H, W, 3) views whose channels are contiguous for the order statistics
        compensated = np.moveaxis(compensated_planes(lit, comp).reshape(3, *lit.shape[:2]), 0, -1)
    else:
        compensated = compensate_channels(lit, gains=comp)
    low, high = saturation_limits(compensated, low_percent=low_percent, high_percent=high_percent)
    return {"lamp_gain": gain, "compensation": comp, "low": low, "high": high}


def _estimate(
    image: np.ndarray,
    *,
    red: float,
    blue: float,
    low_percent: float,
    high_percent: float,
    lamp: float,
    stats_size: int,
    **_: Any,
) -> dict[str, np.ndarray]:
    """Global statistics of a uint8 RGB frame (computed on a small copy)."""
    small = _small(image, stats_size).astype(np.float64) * (1.0 / 255.0)  # uint8 or float32 0..255
    return _stats_from_small(small, red=red, blue=blue, low_percent=low_percent, high_percent=high_percent, lamp=lamp)


def _span(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stretch limits widened to at least MIN_SPAN so that their middle ``m`` keeps its
    level: ``low = m (1 - MIN_SPAN)``, which the stretch maps to 0 and ``m`` to ``m``
    (widened about ``m`` itself, a flat channel went to 0.5: black to grey 110)."""
    span = high - low
    narrow = span < MIN_SPAN
    mid = 0.5 * (low + high)
    low = np.where(narrow, mid * (1.0 - MIN_SPAN), low)
    span = np.where(narrow, MIN_SPAN, span)
    return low, span


def _tone(y: np.ndarray, midtone: float, contrast: float) -> np.ndarray:
    """The cubic tone curve ``T(y) = y + y (1 - y) (midtone + contrast (2 y - 1))``."""
    return y + y * (1.0 - y) * (midtone + contrast * (2.0 * y - 1.0))


def _render(
    image: np.ndarray, stats: dict, *, midtone: float, contrast: float, saturation: float, mix: float, **_: Any
) -> np.ndarray:
    """Fast path: one fused pass over the uint8 frame with the given statistics."""
    s = checked_stats(stats, STAT_KEYS, method="clearwater")
    src = np.ascontiguousarray(image)
    if src.dtype != np.uint8 or src.ndim != 3 or src.shape[2] != 3:
        raise ValueError(f"clearwater render needs an (H, W, 3) uint8 image, got {src.dtype} {src.shape}")
    low, span = _span(s["low"], s["high"])
    matrix = (1.0 - mix) * saturation_matrix(saturation=saturation)
    coef = np.concatenate([s["compensation"], low, 1.0 / span, [midtone, contrast], matrix.ravel(), [mix]]).astype(
        np.float32
    )
    gain = np.ascontiguousarray(s["lamp_gain"])
    use_gain = bool(np.any(gain != 1.0))
    out = np.empty_like(src)
    _render_bands(src, out, gain, use_gain, coef)
    return out


def _render_bands(src: np.ndarray, out: np.ndarray, gain: np.ndarray, use_gain: bool, coef: np.ndarray) -> None:
    """Run the kernel on bands of rows, one per numba thread (``numba.get_num_threads``).

    The kernel releases the GIL, so the bands run at once; the calling thread renders
    the last one. The thread count is numba's, thread-local, so a caller with frames in
    flight (``numba.set_num_threads(1)`` in each worker) renders each frame in one band.
    Rows are independent: the output is the same for any number of bands.
    """
    h, w = src.shape[:2]
    flat_src, flat_out = src.reshape(h, w * 3), out.reshape(h, w * 3)
    bands = max(1, min(numba.get_num_threads(), (h * w) // BAND_PIXELS, h))
    if bands == 1:
        render_kernel(flat_src, flat_out, gain, use_gain, coef, 0, h)
        return
    edges = [h * k // bands for k in range(bands + 1)]
    pool = helper_pool(bands - 1)
    jobs = [
        pool.submit(render_kernel, flat_src[a:b], flat_out[a:b], gain, use_gain, coef, a, h)
        for a, b in zip(edges[:-2], edges[1:-1], strict=True)
    ]
    render_kernel(flat_src[edges[-2] :], flat_out[edges[-2] :], gain, use_gain, coef, edges[-2], h)
    for job in jobs:
        job.result()


def _reference(
    image: np.ndarray,
    *,
    red: float,
    blue: float,
    low_percent: float,
    high_percent: float,
    midtone: float,
    contrast: float,
    saturation: float,
    mix: float,
    lamp: float,
    stats_size: int,
) -> np.ndarray:
    """The same computation, plainly, in float64 on a 0..1 RGB image."""
    x = np.asarray(image, dtype=np.float64)
    s = _stats_from_small(
        _small(x, stats_size),
        red=red,
        blue=blue,
        low_percent=low_percent,
        high_percent=high_percent,
        lamp=lamp,
        plain=True,
    )
    gain = upsample_grid(s["lamp_gain"], x.shape[:2])[..., None]
    lit = np.minimum(x * gain, 1.0)
    compensated = compensate_channels(lit, gains=s["compensation"])
    low, span = _span(s["low"], s["high"])
    stretched = np.clip((compensated - low) / span, 0.0, 1.0)
    toned = _tone(stretched, midtone, contrast) @ saturation_matrix(saturation=saturation).T
    return np.clip((1.0 - mix) * toned + mix * x, 0.0, 1.0)


METHOD = Method(
    name="clearwater",
    summary="clearwater's default: lamp and red compensation, percentile stretch, tone and saturation; real time",
    citation=(
        "this project; builds on Ancuti et al., IEEE TIP 27(1) 2018 (red compensation) and "
        "Limare et al., IPOL 2011 (simplest colour balance)"
    ),
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="clearwater",
)
