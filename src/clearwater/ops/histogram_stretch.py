"""Saturating linear stretch of each channel between two order statistics.

The limits are those of Limare, Lisani, Morel, Petro and Sbert, "Simplest Color
Balance", Image Processing On Line 1 (2011): with the N values of a channel sorted
ascending, ``low = x_(floor(N s1 / 100))`` and ``high = x_(ceil(N (1 - s2 / 100)) - 1)``
(0-based), so that s1 % of the pixels saturate to the bottom and s2 % to the top. The
stretch is then ``y = clip((x - low) / (high - low), 0, 1)``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

__all__ = ["saturation_limits", "stretch_between", "stretch_luts"]


def _order_index(n: int, low_percent: float, high_percent: float) -> tuple[int, int]:
    lo = min(int(math.floor(n * low_percent / 100.0)), n - 1)
    hi = max(int(math.ceil(n * (1.0 - high_percent / 100.0))) - 1, 0)
    return lo, max(hi, lo)


def saturation_limits(
    values: np.ndarray, *, low_percent: float = 1.0, high_percent: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel stretch limits that saturate ``low_percent`` and ``high_percent`` of pixels.

    Parameters
    ----------
    values : ndarray, (H, W, C) or (H, W)
        Any real dtype. uint8 input is counted with a histogram (exact, fast).
    low_percent, high_percent : float
        Percent of the pixels (0..100, sum below 100) sent to the bottom and top.

    Returns
    -------
    low, high : ndarray, shape (C,) float64 (C = 1 for a 2-D input)
        ``low <= high``; equal on a flat channel.
    """
    if not (0.0 <= low_percent < 100.0 and 0.0 <= high_percent < 100.0 and low_percent + high_percent < 100.0):
        raise ValueError(
            f"low_percent={low_percent!r} and high_percent={high_percent!r} must lie in [0, 100) and sum below 100"
        )
    x = values.reshape(values.shape[0], values.shape[1], -1)
    n = x.shape[0] * x.shape[1]
    ilo, ihi = _order_index(n, low_percent, high_percent)
    lows, highs = [], []
    for c in range(x.shape[2]):
        ch = x[:, :, c]
        if ch.dtype == np.uint8:
            cum = np.cumsum(np.bincount(ch.ravel(), minlength=256))
            # the k-th smallest (0-based) is the first level whose cumulative count exceeds k
            lows.append(float(np.searchsorted(cum, ilo, side="right")))
            highs.append(float(np.searchsorted(cum, ihi, side="right")))
        else:
            flat = np.asarray(ch, dtype=np.float64).ravel()
            part = np.partition(flat, (ilo, ihi))
            lows.append(float(part[ilo]))
            highs.append(float(part[ihi]))
    return np.array(lows), np.array(highs)


def stretch_between(
    values: np.ndarray,
    *,
    low: float | np.ndarray,
    high: float | np.ndarray,
    out_low: float | np.ndarray = 0.0,
    out_high: float | np.ndarray = 1.0,
) -> np.ndarray:
    """``out_low + (out_high - out_low) * clip((x - low) / (high - low), 0, 1)``, per channel.

    ``low``, ``high``, ``out_low`` and ``out_high`` are scalars or one value per channel
    (last axis). float32 input stays float32; anything else is computed in float64. A
    flat channel (``high == low``) is left where it is (clipped to the output range),
    since no stretch is defined for it.
    """
    x = np.asarray(values)
    dt = x.dtype if x.dtype in (np.float32, np.float64) else np.dtype(np.float64)
    lo = np.asarray(low, dtype=np.float64)
    hi = np.asarray(high, dtype=np.float64)
    ol = np.asarray(out_low, dtype=np.float64)
    oh = np.asarray(out_high, dtype=np.float64)
    span = hi - lo
    flat = span <= 1e-12
    scale = np.where(flat, 0.0, 1.0 / np.where(flat, 1.0, span))
    a = scale * (oh - ol)
    b = ol - lo * a
    bottom, top = np.minimum(ol, oh), np.maximum(ol, oh)
    if x.ndim == 3 and x.shape[2] == 3 and dt == np.float32:
        # one pass of OpenCV's per-pixel 3x4 transform: much faster than numpy broadcasting
        m = np.zeros((3, 4))
        m[np.arange(3), np.arange(3)] = np.broadcast_to(a, (3,))
        m[:, 3] = np.broadcast_to(b, (3,))
        y = cv2.transform(np.ascontiguousarray(x), m).reshape(x.shape)
    else:
        y = x.astype(dt, copy=False) * a.astype(dt)
        y += b.astype(dt)
    y = np.clip(y, bottom.astype(dt), top.astype(dt), out=y if np.ndim(bottom) == 0 else None)
    if np.any(flat):
        y = np.where(flat, np.clip(x, bottom, top), y).astype(dt, copy=False)
    return y


def stretch_luts(*, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(3, 256) tables of :func:`stretch_between` for uint8 channels, limits in 0..255."""
    levels = np.arange(256, dtype=np.float64)[None, :]
    lo = np.asarray(low, dtype=np.float64).reshape(3, 1)
    hi = np.asarray(high, dtype=np.float64).reshape(3, 1)
    return 255.0 * stretch_between(levels / 255.0, low=lo / 255.0, high=hi / 255.0)
