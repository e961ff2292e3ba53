"""Turning a caller's image into the 8-bit RGB array every metric definition starts from."""

from __future__ import annotations

import numpy as np
from PIL import Image

from .._image import check_image, to_uint8
from ._bicubic import imresize_bicubic

__all__ = ["RESAMPLE_FILTERS", "as_rgb_u8", "resize_rgb_u8"]

#: Resampling filters for the optional resize before scoring. The Pillow ones are what
#: Python protocols use (FUnIE-GAN resizes with ``Image.resize``, default BICUBIC, which
#: antialiases when shrinking); ``matlab-bicubic`` is MATLAB's ``imresize`` default.
_PIL_FILTERS: dict[str, Image.Resampling] = {
    "bicubic": Image.Resampling.BICUBIC,
    "bilinear": Image.Resampling.BILINEAR,
    "lanczos": Image.Resampling.LANCZOS,
    "nearest": Image.Resampling.NEAREST,
    "box": Image.Resampling.BOX,
}
RESAMPLE_FILTERS: dict[str, Image.Resampling | str] = {**_PIL_FILTERS, "matlab-bicubic": "matlab-bicubic"}


def as_rgb_u8(image: np.ndarray, *, name: str = "image") -> np.ndarray:
    """Validate an RGB image and quantise a float one as it would be saved.

    ``uint8`` passes through; float32/float64 in 0..1 becomes
    ``clip(rint(x * 255), 0, 255)`` (the library's image contract).
    """
    check_image(image, name=name, allow_gray=False)
    return to_uint8(image)


def resize_rgb_u8(image: np.ndarray, *, size: tuple[int, int] | None = None, resample: str = "bicubic") -> np.ndarray:
    """Resize an RGB uint8 image to ``size = (W, H)`` with a named filter; ``None`` returns it unchanged.

    ``matlab-bicubic`` rounds half away from zero and saturates to uint8, as MATLAB's
    ``imresize`` does for uint8 input.
    """
    if resample not in RESAMPLE_FILTERS:
        raise ValueError(f"resample must be one of {', '.join(RESAMPLE_FILTERS)}; got {resample!r}")
    if size is None:
        return image
    if len(size) != 2 or int(size[0]) < 1 or int(size[1]) < 1:
        raise ValueError(f"resize must be (W, H) with positive integers, got {size!r}")
    width, height = int(size[0]), int(size[1])
    if image.shape[:2] == (height, width):
        return image
    if resample == "matlab-bicubic":
        out = imresize_bicubic(image, size=(height, width), antialias=True)
        # MATLAB's round is half away from zero; values here are >= -something, so clip first
        out = np.clip(out, 0.0, 255.0)
        return np.floor(out + 0.5).astype(np.uint8)
    pil = Image.fromarray(np.ascontiguousarray(image))
    return np.asarray(pil.resize((width, height), resample=_PIL_FILTERS[resample]))
