"""Enhance a bag's image topic on a Dask cluster: one window of bag time, one task.

Each task reads its window from the shared filesystem and writes its enhanced
messages to a part file in a hidden folder beside the output; the client copies the
bag and adds them in order (:mod:`clearwater.io.bag_windows`), then removes the folder.
"""

from __future__ import annotations

import os
import shutil
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..api import DEFAULT_METHOD
from ..io.bag import BagSummary
from ..io.bag_windows import WindowResult, enhance_window, join_windows, plan_windows
from ..stream.segments import DEFAULT_SEGMENT_SECONDS, DEFAULT_WARMUP_TIME_CONSTANTS
from .tasks import Batch

__all__ = ["process_bag_on_cluster"]


def _window_task(window, src: str, topic: str, parts: str, options: dict) -> WindowResult:
    return enhance_window(window, src, topic, Path(parts) / f"window-{window.index:05d}.pickle", **options)


def process_bag_on_cluster(
    client,
    src: str | os.PathLike,
    dst: str | os.PathLike,
    *,
    topic: str,
    out_topic: str | None = None,
    method: str = DEFAULT_METHOD,
    params: Mapping[str, Any] | None = None,
    smoothing: bool = True,
    time_constant: float = 1.0,
    scene_cut: float = 0.35,
    jpeg_quality: int = 90,
    window_seconds: float = DEFAULT_SEGMENT_SECONDS,
    progress: Callable[[int, int], None] | None = None,
) -> BagSummary:
    """:func:`clearwater.io.bag.process_bag` with the topic's windows run on ``client``'s workers."""
    from ..methods import get_method

    src, dst = Path(src), Path(dst)
    if dst.exists() or dst.is_symlink():
        raise FileExistsError(f"output {dst} exists; choose a new name or remove it first")
    get_method(method).resolve(params)
    warmup = DEFAULT_WARMUP_TIME_CONSTANTS * time_constant if smoothing else 0.0
    windows = plan_windows(src, topic, window_seconds=window_seconds, warmup_seconds=warmup)
    parts = dst.parent / f".{dst.name}.parts-{uuid.uuid4().hex[:8]}"
    parts.mkdir(parents=True)
    options = dict(
        method=method,
        params=dict(params or {}),
        smoothing=smoothing,
        time_constant=time_constant,
        scene_cut=scene_cut,
        jpeg_quality=jpeg_quality,
    )
    try:
        results: list[WindowResult] = []
        with Batch(
            client,
            _window_task,
            windows,
            str(src.resolve()),
            topic,
            str(parts.resolve()),
            options,
            name="bag",
            threads=0,
        ) as batch:
            for done in batch.as_completed():
                results.append(done.result())
        results.sort(key=lambda r: r.index)
        return join_windows(
            src, dst, topic=topic, out_topic=out_topic, parts=[r.part for r in results], progress=progress
        )
    finally:
        shutil.rmtree(parts, ignore_errors=True)
