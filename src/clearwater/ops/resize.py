"""Resize (the thesis worked at 600x400; clearwater keeps the input size by default)."""

from __future__ import annotations

import cv2
import numpy as np

from .._checks import one_of

__all__ = ["INTERPOLATIONS", "resize"]

#: Interpolation names -> OpenCV flags. ``area`` is the right choice for shrinking.
INTERPOLATIONS: dict[str, int] = {
    "area": cv2.INTER_AREA,
    "linear": cv2.INTER_LINEAR,
    "cubic": cv2.INTER_CUBIC,
    "nearest": cv2.INTER_NEAREST,
}


def resize(
    image: np.ndarray,
    *,
    size: tuple[int, int] | None = None,
    scale: float | None = None,
    interpolation: str = "area",
) -> np.ndarray:
    """Resize to ``size = (width, height)`` or by ``scale``; neither: a copy at the input size.

    Returns the input dtype (uint8 rounded by OpenCV, float kept in 0..1 for linear,
    area and nearest; cubic can overshoot, so float results are clipped to 0..1).
    """
    a = np.asarray(image)
    if a.ndim not in (2, 3) or a.size == 0:
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {a.shape}")
    one_of(interpolation, INTERPOLATIONS, name="interpolation")
    if size is not None and scale is not None:
        raise ValueError(f"give size or scale, not both (size={size!r}, scale={scale!r})")
    h, w = a.shape[:2]
    if size is None:
        if scale is None:
            return a.copy()
        if not (float(scale) > 0):
            raise ValueError(f"scale must be positive, got {scale!r}")
        size = (max(1, round(w * float(scale))), max(1, round(h * float(scale))))
    try:
        tw, th = int(size[0]), int(size[1])
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"size must be (width, height), got {size!r}") from None
    if tw < 1 or th < 1:
        raise ValueError(f"size must be two positive integers (width, height), got {size!r}")
    if (tw, th) == (w, h):
        return a.copy()
    out = cv2.resize(np.ascontiguousarray(a), (tw, th), interpolation=INTERPOLATIONS[interpolation])
    if a.dtype != np.uint8:
        out = np.clip(out, 0.0, 1.0).astype(a.dtype)
    return out
