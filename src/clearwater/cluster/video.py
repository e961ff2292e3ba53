"""Enhance a video on a Dask cluster: one segment between keyframes, one task.

Each task reads its span of the source from the shared filesystem, warms its
smoothing up on the frames before it (:mod:`clearwater.stream.segments`) and writes
a part file into a hidden folder beside the output; the client joins the parts in
order with the source's audio and removes the folder. Nothing appears under the
output name unless every segment succeeded.
"""

from __future__ import annotations

import shutil
import time
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..api import DEFAULT_METHOD
from ..io.video import DEFAULT_CODEC, VideoError, probe
from ..io.video_segments import join_parts, keyframes
from ..stream.segments import (
    DEFAULT_SEGMENT_SECONDS,
    DEFAULT_WARMUP_TIME_CONSTANTS,
    SegmentResult,
    enhance_segment,
    plan_segments,
)
from ..stream.transcode import DEFAULT_FLICKER_STEP, DEFAULT_PRESET, VideoResult
from .tasks import Batch

__all__ = ["enhance_video_on_cluster"]


def _segment_task(segment, source: str, parts: str, suffix: str, options: dict) -> SegmentResult:
    part = Path(parts) / f"part-{segment.index:05d}{suffix}"
    return enhance_segment(segment, source, part, **options)


def enhance_video_on_cluster(
    client,
    source,
    output,
    *,
    method: str = DEFAULT_METHOD,
    params: Mapping[str, Any] | None = None,
    smoothing: bool = True,
    time_constant: float = 1.0,
    scene_cut: float = 0.2,
    codec: str = DEFAULT_CODEC,
    crf: int | None = None,
    preset: str = DEFAULT_PRESET,
    side_by_side: bool = False,
    overwrite: bool = False,
    flicker_step: int = DEFAULT_FLICKER_STEP,
    segment_seconds: float = DEFAULT_SEGMENT_SECONDS,
    warmup_seconds: float | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> VideoResult:
    """:func:`clearwater.stream.transcode.enhance_video` with the segments run on ``client``'s workers.

    ``segment_seconds`` is the length segments are cut to (at keyframes);
    ``warmup_seconds`` the smoothing's warm-up before each (default 5 time constants;
    none without smoothing). ``progress(frames_done, frames_total)`` is called as
    segments finish. Raises what :func:`enhance_video` raises; the first failing
    segment cancels the others.
    """
    from ..methods import get_method

    source = Path(source)
    output = Path(output)
    if output.exists() and not overwrite:
        raise FileExistsError(f"{output}: already exists (use --overwrite to replace it)")
    if output.resolve() == source.resolve():
        raise VideoError(f"{output}: the output would replace the input it is read from")
    m = get_method(method)
    values = m.resolve(dict(params or {}))
    info = probe(source)
    if warmup_seconds is None:
        warmup_seconds = DEFAULT_WARMUP_TIME_CONSTANTS * time_constant if smoothing else 0.0
    segments = plan_segments(
        keyframes(source), info.time_base, segment_seconds=segment_seconds, warmup_seconds=warmup_seconds
    )
    output.parent.mkdir(parents=True, exist_ok=True)
    parts = output.parent / f".{output.name}.parts-{uuid.uuid4().hex[:8]}"
    parts.mkdir()
    options = dict(
        method=m.name,
        params=values,
        smoothing=smoothing,
        time_constant=time_constant,
        scene_cut=scene_cut,
        codec=codec,
        crf=crf,
        preset=preset,
        side_by_side=side_by_side,
        flicker_step=flicker_step,
    )
    start = time.perf_counter()
    try:
        results: list[SegmentResult] = []
        with Batch(
            client,
            _segment_task,
            segments,
            str(source.resolve()),
            str(parts.resolve()),
            output.suffix,
            options,
            name="video",
            threads=0,
        ) as batch:
            for done in batch.as_completed():
                results.append(done.result())  # the first failure leaves the block: the rest are cancelled
                if progress is not None:
                    progress(sum(r.frames for r in results), info.frames)
        results.sort(key=lambda r: r.index)
        _video, audio = join_parts(
            [r.part for r in results], output, source=source, codec=codec, crf=crf, preset=preset, overwrite=overwrite
        )
    finally:
        shutil.rmtree(parts, ignore_errors=True)
    seconds = time.perf_counter() - start
    frames = sum(r.frames for r in results)
    times = [t for r in results for t in (r.first, r.last) if t is not None]
    duration = (max(times) - min(times)) + 1.0 / float(info.fps) if frames else 0.0
    pairs = sum(r.flicker_pairs for r in results)
    flicker = sum(r.flicker_sum for r in results) / pairs if pairs else float("nan")
    return VideoResult(output, frames, duration, seconds, flicker, sum(r.scene_cuts for r in results), audio)
