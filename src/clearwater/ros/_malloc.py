"""Keep freed frame buffers in the process instead of returning them to the OS (glibc).

A node or a bag run allocates several frame-sized buffers per frame (decoded RGB, the
method's output, the encoded message, its serialisation: 6 MB each at 1080p). glibc
serves blocks that large with ``mmap`` and gives them back on ``free``, so every frame
page-faults its buffers in again. Raising the mmap threshold to its maximum and the
trim threshold well above it keeps them in the heap for reuse, which makes a 1080p
frame's decode, copy and encode several times faster (``benchmarks/bench_ros.py``).

Only for processes that are clearwater's own (the node entry points, ``clearwater
bag``); the library never changes allocator settings on import.
"""

from __future__ import annotations

import ctypes
import ctypes.util

__all__ = ["keep_large_buffers", "M_TRIM_THRESHOLD", "M_MMAP_THRESHOLD"]

#: ``mallopt`` parameter numbers from glibc's ``<malloc.h>``.
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: glibc's largest accepted mmap threshold on 64-bit (``HEAP_MAX_SIZE / 2``).
MMAP_THRESHOLD_MAX = 32 * 2**20
TRIM_THRESHOLD = 256 * 2**20


def keep_large_buffers() -> bool:
    """Apply the two ``mallopt`` settings; False where libc is not glibc (no change)."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_MAX)) and bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
