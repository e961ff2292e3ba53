"""The reference path of the three methods: float64 at full resolution, plain numpy and
OpenCV calls of :mod:`clearwater.ops` (A on the dark-channel grid, as both paths
define it: :func:`~clearwater.ops.grid_dehaze.grid_atmospheric_light`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...ops.chromatic_adaptation import matrix_rgb_adaptation
from ...ops.clahe import clahe_lab_continuous
from ...ops.colour_balance import colour_balance
from ...ops.colour_spaces import linear_to_srgb, srgb_to_linear
from ...ops.contrast_stretch import contrast_stretch, stretch_limits
from ...ops.dark_channel import LUMA, recover, transmission
from ...ops.grid_dehaze import MIN_LIGHT, grid_atmospheric_light
from ...ops.guided_filter import guided_filter
from ...ops.unsharp_mask import unsharp_mask
from .white import _white


def _ref_dehaze(x: np.ndarray, atm: np.ndarray, p: dict) -> np.ndarray:
    """He's recovery of ``x`` with a full-resolution guided filter (float64)."""
    t = transmission(x, atm, omega=p["omega"], patch=p["patch"])
    t = guided_filter(x @ LUMA, t, radius=p["radius"], eps=p["eps"])
    return recover(x, t, atm, t0=p["t0"])


def _ref_stats(x: np.ndarray, p: dict, *, stretch: bool, want_white: bool):
    if stretch:
        lo, hi = stretch_limits(x, clip_percent=p["clip_percent"])
        pst = contrast_stretch(x, low=lo, high=hi)
    else:
        pst = x
    atm = np.maximum(grid_atmospheric_light(pst, p), MIN_LIGHT)
    white = _white(_ref_dehaze(pst, atm, p), p) if want_white else None
    return pst, atm, white


def _reference(x: np.ndarray, **p: Any) -> np.ndarray:
    pst, atm, white = _ref_stats(x, p, stretch=True, want_white=True)
    sharp = unsharp_mask(pst, sigma=p["sigma"], amount=p["amount"], threshold=p["threshold"])
    j = _ref_dehaze(sharp, atm, p)
    m = matrix_rgb_adaptation(white, cat=p["cat"])
    out = linear_to_srgb(np.clip(srgb_to_linear(j) @ m.T, 0.0, 1.0))
    return colour_balance(out, clip_percent=p["balance_clip"]) if p["balance"] else out


def _reference_clahe(x: np.ndarray, **p: Any) -> np.ndarray:
    pst, atm, _ = _ref_stats(x, p, stretch=True, want_white=False)
    sharp = unsharp_mask(pst, sigma=p["sigma"], amount=p["amount"], threshold=p["threshold"])
    j = _ref_dehaze(sharp, atm, p)
    return clahe_lab_continuous(j, clip_limit=p["clip_limit"], tile_grid=(p["tiles"], p["tiles"]))


def _reference_cc(x: np.ndarray, **p: Any) -> np.ndarray:
    lin = srgb_to_linear(x)
    m = matrix_rgb_adaptation(_white(x, p), cat=p["cat"])
    out = linear_to_srgb(np.clip(lin @ m.T, 0.0, 1.0))
    return colour_balance(out, clip_percent=p["balance_clip"]) if p["balance"] else out
