"""A video in segments: where to cut, and one segment enhanced as a whole run would.

A video is cut at keyframes into segments of about ``segment_seconds``. Each segment
is enhanced on its own (on another core or machine) and written to a part file with
its frames' original timestamps; :func:`clearwater.io.video_segments.join_parts`
joins the parts. So that a segment's frames look as they do in one run over the whole
video, its temporal smoothing is first warmed up on the frames before it, from the
keyframe at or before ``warmup`` seconds earlier: the smoothed statistics forget
where they started as ``exp(-t / time_constant)``, so a warm-up of 5 time constants
leaves 0.7 % of the difference (a scene cut in the warm-up makes it exact).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from ..io.video import VideoWriter, probe
from ..io.video_segments import read_span
from .enhancer import StreamEnhancer
from .flicker import FlickerMeter

__all__ = [
    "Segment",
    "SegmentResult",
    "plan_segments",
    "enhance_segment",
    "DEFAULT_SEGMENT_SECONDS",
    "DEFAULT_WARMUP_TIME_CONSTANTS",
]

#: Target length of a segment: long enough that the warm-up stays a fraction of the
#: work, short enough that a 5-minute video gives every worker of a small cluster a share.
DEFAULT_SEGMENT_SECONDS = 10.0
#: Warm-up before each segment, in smoothing time constants (exp(-5) = 0.0067).
DEFAULT_WARMUP_TIME_CONSTANTS = 5.0


@dataclass(frozen=True)
class Segment:
    """Frames ``start <= pts < end`` (``end`` None: to the end), warmed up from ``warm``."""

    index: int
    warm: int
    start: int
    end: int | None


@dataclass(frozen=True)
class SegmentResult:
    """What one segment gave: frames, first and last time (s), scene cuts, flicker sum and pairs."""

    index: int
    part: Path
    frames: int
    first: float | None
    last: float | None
    scene_cuts: int
    flicker_sum: float
    flicker_pairs: int


def plan_segments(
    keyframes: list[int],
    time_base: Fraction,
    *,
    segment_seconds: float = DEFAULT_SEGMENT_SECONDS,
    warmup_seconds: float = 0.0,
) -> list[Segment]:
    """Cut at the first keyframe at least ``segment_seconds`` after the previous cut."""
    if not segment_seconds > 0:
        raise ValueError(f"segment_seconds must be positive, got {segment_seconds!r}")
    if not warmup_seconds >= 0:
        raise ValueError(f"warmup_seconds must be >= 0, got {warmup_seconds!r}")
    if not keyframes:
        raise ValueError("keyframes: need at least one")
    tb = Fraction(time_base)
    cuts = [keyframes[0]]
    for k in keyframes[1:]:
        if (k - cuts[-1]) * tb >= segment_seconds:
            cuts.append(k)
    segments = []
    for i, start in enumerate(cuts):
        earlier = [k for k in keyframes if k <= start and (start - k) * tb >= warmup_seconds]
        warm = earlier[-1] if (earlier and warmup_seconds > 0) else (keyframes[0] if warmup_seconds > 0 else start)
        end = cuts[i + 1] if i + 1 < len(cuts) else None
        segments.append(Segment(i, warm, start, end))
    return segments


def enhance_segment(
    segment: Segment,
    source,
    part,
    *,
    method: str,
    params: Mapping[str, Any] | None = None,
    smoothing: bool = True,
    time_constant: float = 1.0,
    scene_cut: float = 0.2,
    codec: str,
    crf: int | None,
    preset: str,
    side_by_side: bool = False,
    flicker_step: int = 4,
) -> SegmentResult:
    """Enhance one segment of ``source`` into the file ``part`` (replaced if it exists)."""
    source = Path(source)
    part = Path(part)
    info = probe(source)
    enhancer = StreamEnhancer(
        method, time_constant=time_constant, smoothing=smoothing, scene_cut=scene_cut, **dict(params or {})
    )
    enhancer.fps = float(info.fps)
    meter = FlickerMeter(step=flicker_step)
    writer = VideoWriter(
        part,
        width=info.width * (2 if side_by_side else 1),
        height=info.height,
        fps=info.fps,
        time_base=info.time_base,
        codec=codec,
        crf=crf,
        preset=preset,
        overwrite=True,
    )
    try:
        frames = 0
        first = last = None
        cuts_before = 0
        previous = None  # the last warm-up frame: rendered so the flicker across the cut is counted
        for item in read_span(source, segment.warm, segment.end):
            if item.pts < segment.start:
                if previous is not None:
                    enhancer.observe(previous.rgb, previous.time)
                previous = item
                continue
            if previous is not None:
                meter.update(previous.rgb, enhancer.process(previous.rgb, previous.time))
                previous = None
                cuts_before = enhancer.scene_cuts
            out = enhancer.process(item.rgb, item.time)
            meter.update(item.rgb, out)
            writer.write(np.concatenate([item.rgb, out], axis=1) if side_by_side else out, item.pts)
            first = item.time if first is None else first
            last = item.time
            frames += 1
        writer.close()
    except BaseException:
        writer.abort()
        raise
    pairs = max(meter.frames - 1, 0)
    total = meter.value * pairs if pairs else 0.0
    return SegmentResult(segment.index, part, frames, first, last, enhancer.scene_cuts - cuts_before, total, pairs)
