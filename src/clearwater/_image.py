"""The one image contract of clearwater.

Inside the library an image is an RGB array of shape ``(H, W, 3)``:

========  ===========  ==========================================
dtype     range        where
========  ===========  ==========================================
uint8     0 .. 255     fast paths, camera frames, what is saved
float32   0.0 .. 1.0   the public float form (also float64)
========  ===========  ==========================================

Grayscale ``(H, W)`` arrays are accepted by :func:`clearwater.enhance` and
returned in the same shape. Only :mod:`clearwater.io` knows about BGR, 16-bit
files and alpha.
"""

from __future__ import annotations

import numpy as np

__all__ = ["check_image", "to_uint8", "to_float", "from_uint8_like", "gray_to_rgb", "rgb_to_gray"]

#: ITU-R BT.601 luma weights, as OpenCV's ``COLOR_RGB2GRAY`` uses them.
LUMA_BT601 = np.array([0.299, 0.587, 0.114])


def check_image(image: np.ndarray, *, name: str = "image", allow_gray: bool = True) -> np.ndarray:
    """Validate an image against the contract and return it as an ndarray.

    Raises
    ------
    TypeError
        If ``image`` is not a numpy array.
    ValueError
        If the dtype is not uint8, float32 or float64, the shape is not ``(H, W, 3)``
        (or ``(H, W)`` where allowed), a side is 0, or a float image holds NaN or values
        outside 0..1.
    """
    if not isinstance(image, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(image).__name__}")
    if image.dtype not in (np.uint8, np.float32, np.float64):
        raise ValueError(f"{name} must be uint8 (0..255) or float32/float64 (0..1), got dtype {image.dtype}")
    shapes = "(H, W, 3) or (H, W)" if allow_gray else "(H, W, 3)"
    if image.ndim == 3 and image.shape[2] == 3:
        pass
    elif image.ndim == 2 and allow_gray:
        pass
    else:
        raise ValueError(f"{name} must have shape {shapes}, got {image.shape}")
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"{name} is empty: shape {image.shape}")
    if image.dtype != np.uint8:
        lo, hi = (float(image.min()), float(image.max()))
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise ValueError(f"{name} holds NaN or infinite values")
        if lo < 0.0 or hi > 1.0:
            raise ValueError(f"{name} is float but spans {lo:.4g}..{hi:.4g}; float images must lie in 0..1")
    return image


def to_uint8(image: np.ndarray) -> np.ndarray:
    """Quantise as the image would be saved: ``clip(rint(x * 255), 0, 255)``."""
    if image.dtype == np.uint8:
        return image
    return np.clip(np.rint(image * 255.0), 0, 255).astype(np.uint8)


def to_float(image: np.ndarray, dtype=np.float32) -> np.ndarray:
    """uint8 -> float in 0..1; float input is cast (not rescaled)."""
    if image.dtype == np.uint8:
        return image.astype(dtype) * dtype(1.0 / 255.0)
    return image.astype(dtype, copy=False)


def from_uint8_like(image_u8: np.ndarray, like: np.ndarray) -> np.ndarray:
    """Return a uint8 result in the dtype of ``like``."""
    if like.dtype == np.uint8:
        return image_u8
    return image_u8.astype(like.dtype) / like.dtype.type(255.0)


def gray_to_rgb(image: np.ndarray) -> np.ndarray:
    """Replicate an ``(H, W)`` image into three channels."""
    return np.repeat(image[:, :, None], 3, axis=2)


def rgb_to_gray(image: np.ndarray) -> np.ndarray:
    """BT.601 luma of an RGB image, in the input's dtype."""
    y = image.astype(np.float64) @ LUMA_BT601
    if image.dtype == np.uint8:
        return np.clip(np.rint(y), 0, 255).astype(np.uint8)
    return np.clip(y, 0.0, 1.0).astype(image.dtype)
