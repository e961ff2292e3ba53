"""Timing a method on frames in memory (``clearwater speed``, ``benchmarks/``).

The frame is synthetic and deterministic: a smooth, hazy, colour-cast scene with
texture and sensor noise, so that every stage of a method does its real work (no
flat image that a histogram or a dark channel would short-cut).
"""

from __future__ import annotations

import resource
import statistics
import sys
import time
from typing import Any

import cv2
import numpy as np

from .methods import get_method

__all__ = [
    "synthetic_frame",
    "time_method",
    "time_method_in_flight",
    "peak_rss_mib",
    "current_rss_mib",
    "reset_peak_rss",
]


def synthetic_frame(width: int, height: int, *, seed: int = 0) -> np.ndarray:
    """A deterministic RGB uint8 test frame ``(height, width, 3)``: a blue-green hazy scene."""
    if width < 1 or height < 1:
        raise ValueError(f"width and height must be positive, got {width}x{height}")
    rng = np.random.default_rng(seed)
    coarse = rng.random((max(2, height // 60), max(2, width // 60), 3)).astype(np.float32)
    scene = cv2.resize(coarse, (width, height), interpolation=cv2.INTER_CUBIC)
    yy = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None, None]
    haze = np.float32(0.55) + np.float32(0.3) * yy  # denser haze lower in the frame
    cast = np.array([0.45, 0.85, 0.8], np.float32)
    frame = (scene * np.float32(0.6) + np.float32(0.2)) * (1 - haze) * cast + haze * cast * np.float32(0.9)
    frame += rng.normal(0.0, 0.01, frame.shape).astype(np.float32)
    return np.clip(np.rint(frame * 255.0), 0, 255).astype(np.uint8)


def current_rss_mib() -> float:
    """Resident memory now (MiB), from /proc/self/status; -1 where unavailable."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return -1.0


def reset_peak_rss() -> bool:
    """Reset the kernel's peak-RSS mark (Linux ``clear_refs`` 5); False where not allowed."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def peak_rss_mib() -> float:
    """Peak resident memory (MiB): VmHWM (resettable), else getrusage's ru_maxrss."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024.0 * 1024.0) if sys.platform == "darwin" else rss / 1024.0


def time_method(
    method: str,
    frame: np.ndarray,
    *,
    frames: int = 20,
    warmup: int = 2,
    params: dict[str, Any] | None = None,
    stream: bool = False,
) -> dict[str, float]:
    """Median milliseconds per frame of the method's fast path on ``frame`` (uint8 RGB).

    The path of one image, :meth:`~clearwater.methods.registry.Method.run` (what
    :func:`clearwater.enhance` does); with ``stream``, ``estimate`` then ``render``, what
    a stream does per frame (without its smoothing). Also the median process CPU time
    per frame (all threads summed): on a shared, busy machine it is the steadier figure.
    The first ``warmup`` frames (numba compilation or cache load, OpenCV buffers) are not
    counted.
    """
    if frames < 1 or warmup < 0:
        raise ValueError(f"frames must be >= 1 and warmup >= 0, got frames={frames}, warmup={warmup}")
    m = get_method(method)
    values = m.resolve(params or {})

    def one() -> None:
        if stream:
            m.render(frame, m.estimate(frame, **values), **values)
        else:
            m.run(frame, **values)

    for _ in range(warmup):
        one()
    times = []
    cpu = []
    for _ in range(frames):
        t0, c0 = time.perf_counter(), time.process_time()
        one()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    ms = 1000.0 * statistics.median(times)
    return {
        "ms_per_frame": ms,
        "fps": 1000.0 / ms if ms > 0 else float("inf"),
        "min_ms": 1000.0 * min(times),
        "cpu_ms_per_frame": 1000.0 * statistics.median(cpu),
    }


def time_method_in_flight(
    method: str,
    frame: np.ndarray,
    *,
    frames: int = 20,
    warmup: int = 2,
    workers: int = 2,
    params: dict[str, Any] | None = None,
) -> dict[str, float]:
    """Throughput with ``workers`` frames in flight: each worker thread runs whole frames
    (``estimate`` + ``render``) with one thread inside the kernels.

    On a 2-core machine two frames in flight use both cores for the whole frame, also
    for the serial parts (OpenCV calls on the small grid, numpy glue) that splitting one
    frame over two threads leaves on one core. The kernels release the GIL (numba
    ``nogil``, OpenCV) and each thread has its own working buffers.

    Returns ``ms_per_frame`` = elapsed wall time / frames processed (the throughput
    figure: NOT the latency of one frame), ``fps`` and ``latency_ms`` (median wall time
    of one frame, start to end, with the other frame competing). OpenCV's thread count
    is process-wide: it is set to 1 for the run and restored after.
    """
    import threading

    import numba

    if frames < 1 or warmup < 0 or workers < 1:
        raise ValueError(
            f"frames and workers must be >= 1 and warmup >= 0, got frames={frames}, workers={workers}, warmup={warmup}"
        )
    m = get_method(method)
    values = m.resolve(params or {})
    cv_threads = cv2.getNumThreads()
    latencies: list[float] = []
    lock = threading.Lock()
    start = threading.Barrier(workers + 1)
    per_worker = [frames // workers + (1 if k < frames % workers else 0) for k in range(workers)]

    def work(count: int) -> None:
        numba.set_num_threads(1)  # thread-local in numba
        for _ in range(warmup):
            m.render(frame, m.estimate(frame, **values), **values)
        start.wait()
        for _ in range(count):
            t0 = time.perf_counter()
            m.render(frame, m.estimate(frame, **values), **values)
            dt = time.perf_counter() - t0
            with lock:
                latencies.append(dt)

    cv2.setNumThreads(1)
    try:
        threads = [threading.Thread(target=work, args=(n,)) for n in per_worker]
        for t in threads:
            t.start()
        start.wait()
        t_start = time.perf_counter()
        c_start = time.process_time()
        for t in threads:
            t.join()
        elapsed = time.perf_counter() - t_start
        cpu = time.process_time() - c_start
    finally:
        cv2.setNumThreads(cv_threads)
    ms = 1000.0 * elapsed / frames
    return {
        "ms_per_frame": ms,
        "fps": 1000.0 / ms if ms > 0 else float("inf"),
        "latency_ms": 1000.0 * statistics.median(latencies),
        "cpu_ms_per_frame": 1000.0 * cpu / frames,
    }
