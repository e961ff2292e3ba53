"""Thread counts for the two pools clearwater uses: OpenCV's and numba's."""

from __future__ import annotations

import os
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import cv2

__all__ = [
    "set_threads",
    "get_threads",
    "helper_pool",
    "on_one_thread",
    "prefer_passive_omp_wait",
    "prefer_wide_vectors",
]


def prefer_passive_omp_wait() -> None:
    """Let idle OpenMP workers sleep instead of spinning, unless the user chose otherwise.

    Spinning workers take the cores the other threads and processes need on a small,
    shared machine (on two cores under load they made rajesh2019 at 1080p about 2.5
    times slower). OpenMP reads ``OMP_WAIT_POLICY`` once, when numba first starts its threading layer,
    so this runs at import, before any parallel kernel or ``numba.set_num_threads``.
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def prefer_wide_vectors() -> None:
    """On an AVX-512 CPU, let numba's loops use 512-bit vectors, unless the user chose
    the target (``NUMBA_CPU_FEATURES`` or ``NUMBA_CPU_NAME``) or numba is loaded already.

    LLVM tunes Intel's AVX-512 server cores (Skylake-SP to Emerald Rapids) to prefer
    256-bit vectors (its ``prefer-256-bit`` feature), which halves the lanes of the
    fused per-pixel kernels (with 512 bits rajesh2019 takes about a sixth less time a
    frame). numba reads the variable once, when it
    is first imported; the feature string is the host's, so the code still runs only
    where it was compiled (numba's cache is keyed on it).
    """
    if "numba" in sys.modules or os.environ.get("NUMBA_CPU_FEATURES") or os.environ.get("NUMBA_CPU_NAME"):
        return
    try:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features().flatten()
    except Exception:  # pragma: no cover - llvmlite comes with numba; without it nothing to tune
        return
    if "+avx512f" in features.split(","):
        os.environ["NUMBA_CPU_FEATURES"] = features + ",-prefer-256-bit"


prefer_passive_omp_wait()
prefer_wide_vectors()


def set_threads(n: int) -> int:
    """Use ``n`` threads in OpenCV and in numba's parallel kernels; ``0`` = all CPUs.

    Returns the number set. Raises ValueError for a negative or non-integer ``n``.
    numba cannot exceed the count it started with (``NUMBA_NUM_THREADS``, default all
    CPUs); a larger request is capped there.
    """
    if isinstance(n, bool) or int(n) != n or n < 0:
        raise ValueError(f"threads must be a non-negative integer (0 = all CPUs), got {n!r}")
    import numba

    n = int(n) or (os.cpu_count() or 1)
    n = min(n, numba.config.NUMBA_NUM_THREADS)
    cv2.setNumThreads(n)
    numba.set_num_threads(n)
    return n


def get_threads() -> tuple[int, int]:
    """(OpenCV threads, numba threads) in use now."""
    import numba

    return cv2.getNumThreads(), numba.get_num_threads()


_pool: tuple[int, int, ThreadPoolExecutor] | None = None  # (process id, threads, pool)
_pool_lock = threading.Lock()


def helper_pool(n: int) -> ThreadPoolExecutor:
    """At least ``n`` threads for the parts of one frame that run beside the calling
    thread (the fast paths' kernels release the GIL): made once per process (a forked
    child has none of its parent's threads), grown when more are asked for."""
    global _pool
    with _pool_lock:
        if _pool is None or _pool[0] != os.getpid() or _pool[1] < n:
            _pool = (os.getpid(), n, ThreadPoolExecutor(max_workers=n, thread_name_prefix="clearwater-helper"))
        return _pool[2]


def on_one_thread(fn, *args):
    """``fn(*args)`` with numba's kernels on one thread (the thread count is per thread;
    two halves at once each take one core)."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return fn(*args)
    finally:
        numba.set_num_threads(n)
