"""Compilation options and constants shared by the fused numba kernels of the fast paths.

The kernels run one pass over a frame each: flat 1-D indexing over contiguous
buffers, ``error_model='numpy'`` (no ZeroDivisionError checks), ``nogil`` so two
frames can be in flight on two cores, ``parallel`` over rows, ``cache=True`` so the
compile happens once per machine, not per process. Neighbourhood filters stay in
OpenCV (GaussianBlur, erode, boxFilter); the kernels do everything per pixel and the
pooling onto the small grids of the fast dark channel prior.

Indexing: every array access inside a loop goes through a per-row slice indexed by
the inner ``range`` variable, or by an unsigned value (a uint8 pixel, a uint32 table
index): numba then emits no negative-index wrap-around check and LLVM vectorises the
loop. With signed computed indices (``row + 3 * x``) the same loops ran 9 times slower.

Importing this module first sets OpenMP's passive wait policy
(:func:`~clearwater._threads.prefer_passive_omp_wait`), before numba loads.
"""

from __future__ import annotations

from .._threads import prefer_passive_omp_wait

prefer_passive_omp_wait()

from typing import Literal, TypedDict  # noqa: E402

import numpy as np  # noqa: E402

__all__ = ["JIT", "JIT_FAST", "LR", "LG", "LB"]


class JitOptions(TypedDict):
    """The keyword options given to ``numba.njit``."""

    nogil: bool
    cache: bool
    error_model: Literal["numpy", "python"]
    fastmath: bool


JIT: JitOptions = {"nogil": True, "cache": True, "error_model": "numpy", "fastmath": False}
#: For the per-pixel passes: lets LLVM use minss/maxss (no NaN can occur in them: every
#: input is a finite uint8 or a clamped float) instead of compare-and-branch clamps.
JIT_FAST: JitOptions = {"nogil": True, "cache": True, "error_model": "numpy", "fastmath": True}

#: Luma weights (Rec. 601) of the gray guide, as float32 for the kernels.
LR, LG, LB = np.float32(0.299), np.float32(0.587), np.float32(0.114)
