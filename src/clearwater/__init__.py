"""clearwater: underwater robot image enhancement.

>>> import numpy as np, clearwater
>>> frame = np.full((4, 6, 3), 90, np.uint8)
>>> clearwater.enhance(frame, method="identity").shape
(4, 6, 3)
"""

import importlib.metadata as _metadata

from . import _threads  # noqa: F401  (first: sets numba's and OpenMP's environment before numba loads)

# isort: split
from . import _jit

_jit.configure_cache()  # numba's cache folder, chosen before any kernel compiles

# the cache folder is set before these modules import numba
from .api import DEFAULT_METHOD, enhance, methods  # noqa: E402
from .io import (  # noqa: E402
    ImageMeta,
    ImageReadError,
    ImageWriteError,
    read_image,
    read_image_with_meta,
    write_image,
)

__all__ = [
    "enhance",
    "methods",
    "DEFAULT_METHOD",
    "read_image",
    "read_image_with_meta",
    "write_image",
    "ImageMeta",
    "ImageReadError",
    "ImageWriteError",
]
try:
    __version__ = _metadata.version("clearwater")  # declared once, in pyproject.toml
except _metadata.PackageNotFoundError:  # a source tree on sys.path that was never installed
    __version__ = "0+unknown"
