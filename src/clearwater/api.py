"""The public Python API: :func:`enhance` and :func:`methods`."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._image import check_image, from_uint8_like, gray_to_rgb, rgb_to_gray, to_float, to_uint8
from .methods import get_method, method_names

__all__ = ["enhance", "methods", "DEFAULT_METHOD"]

#: The method used when none is named (clearwater's own).
DEFAULT_METHOD = "clearwater"


def methods() -> list[str]:
    """The names of every registered method."""
    return method_names()


def enhance(image: np.ndarray, method: str = DEFAULT_METHOD, reference: bool = False, **params: Any) -> np.ndarray:
    """Enhance one RGB image with a named method.

    Parameters
    ----------
    image : ndarray
        RGB ``(H, W, 3)`` or grayscale ``(H, W)``; uint8 (0..255) or float32/float64 (0..1).
    method : str
        A name from :func:`methods`.
    reference : bool
        Run the plain float64 reference path instead of the fast path.
    **params
        The method's parameters (see ``clearwater methods``).

    Returns
    -------
    ndarray
        Same shape and dtype as ``image``. The fast path works in 8 bits: a float
        input is quantised as it would be saved, ``clip(rint(x * 255), 0, 255)``.

    Raises
    ------
    ValueError
        Unknown method or parameter (the message lists the valid ones), or a bad image
        (a dtype other than uint8/float32/float64, a wrong shape, an empty side, or
        float values outside 0..1).
    TypeError
        ``image`` is not a numpy array.
    """
    m = get_method(method)
    values = m.resolve(params)
    check_image(image)
    gray = image.ndim == 2
    rgb = gray_to_rgb(image) if gray else image
    if reference:
        impl = m.reference
        if impl is None:
            out_u8 = m.run(np.ascontiguousarray(to_uint8(rgb)), **values)
            out = from_uint8_like(out_u8, rgb)
        else:
            out64 = impl(to_float(rgb, np.float64), **values)
            out = to_uint8(out64) if rgb.dtype == np.uint8 else np.clip(out64, 0, 1).astype(rgb.dtype)
    else:
        u8 = np.ascontiguousarray(to_uint8(rgb))
        out = from_uint8_like(m.run(u8, **values), rgb)
    return rgb_to_gray(out) if gray else out
