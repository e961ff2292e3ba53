"""Enhance a video file: decode, enhance with smoothed statistics, encode, measure flicker.

Three threads share the work: one decodes (:class:`~clearwater.io.video.VideoReader`),
the caller's thread enhances (:class:`~clearwater.stream.enhancer.StreamEnhancer`) and
measures the flicker (:class:`~clearwater.stream.flicker.FlickerMeter`), one encodes
(:class:`~clearwater.io.video.VideoWriter`). Frame timestamps, the frame rate and the
audio are kept; the output appears under its final name only when all went well.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..api import DEFAULT_METHOD
from ..io.video import DEFAULT_CODEC, VideoError, VideoFrame, VideoReader, VideoWriter
from .enhancer import StreamEnhancer
from .flicker import FlickerMeter

__all__ = ["VideoResult", "enhance_video", "DEFAULT_PRESET", "DEFAULT_FLICKER_STEP"]

#: x264 preset used by default: on two cores only ultrafast leaves room for twice real
#: time at 720p beside decoding and the default method; pass ``preset="superfast"``
#: (``--preset``) for files about a third the size.
DEFAULT_PRESET = "ultrafast"
#: Pixel subsampling of the flicker fit: every 4th row and column (1/16 of the pixels,
#: 57,600 at 720p: enough for the fit, at a fraction of the cost of all of them).
DEFAULT_FLICKER_STEP = 4


@dataclass(frozen=True)
class VideoResult:
    """What :func:`enhance_video` did."""

    output: Path
    frames: int
    duration: float
    seconds: float
    flicker: float
    scene_cuts: int
    audio: str

    @property
    def speed(self) -> float:
        """Media seconds processed per wall-clock second (x real time)."""
        return self.duration / self.seconds if self.seconds > 0 else float("nan")


def enhance_video(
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
    progress: Callable[[int, int], None] | None = None,
) -> VideoResult:
    """Enhance every frame of ``source`` into ``output``.

    Parameters
    ----------
    source, output : path-like
        Input video and destination (its suffix picks the container).
    method, params
        Method name and its parameters, as for :func:`clearwater.enhance`.
    smoothing, time_constant, scene_cut
        Temporal smoothing of the method's statistics (see :class:`StreamEnhancer`).
    codec, crf, preset
        Encoder settings (see :class:`~clearwater.io.video.VideoWriter`).
    side_by_side : bool
        Write the raw frame on the left and the enhanced one on the right.
    overwrite : bool
        Replace an existing ``output``; otherwise FileExistsError before any work.
    flicker_step : int
        Pixel subsampling of the flicker fit (see :func:`~clearwater.stream.flicker.affine_fit`).
    progress : callable or None
        Called as ``progress(frames_done, frames_total)`` (total 0 when unknown).

    Returns
    -------
    VideoResult
        Frames, media duration, wall time, flicker (levels 0..255), scene cuts, audio handling.

    Raises
    ------
    FileExistsError
        ``output`` exists and ``overwrite`` is false.
    VideoError
        Unreadable or broken input, or an encoder problem; no file is left at ``output``.
    ValueError
        Unknown method or parameter.
    """
    source = Path(source)
    output = Path(output)
    if output.exists() and not overwrite:
        raise FileExistsError(f"{output}: already exists (use --overwrite to replace it)")
    if output.resolve() == source.resolve():
        raise VideoError(f"{output}: the output would replace the input it is read from")
    enhancer = StreamEnhancer(
        method, time_constant=time_constant, smoothing=smoothing, scene_cut=scene_cut, **dict(params or {})
    )
    meter = FlickerMeter(step=flicker_step)
    start = time.perf_counter()
    with VideoReader(source) as reader:
        info = reader.info
        enhancer.fps = float(info.fps)
        writer = None
        try:
            writer = VideoWriter(
                output,
                width=info.width * (2 if side_by_side else 1),
                height=info.height,
                fps=info.fps,
                time_base=info.time_base,
                codec=codec,
                crf=crf,
                preset=preset,
                audio_template=reader.audio_stream,
                overwrite=overwrite,
            )
            audio = "none" if reader.audio_stream is None else ("re-encoded" if writer.reencodes_audio else "copied")
            done = 0
            first: float | None = None
            last: float | None = None
            for item in reader:
                if not isinstance(item, VideoFrame):
                    writer.write_audio(item)
                    continue
                out = enhancer.process(item.rgb, item.time)
                meter.update(item.rgb, out)
                writer.write(np.concatenate([item.rgb, out], axis=1) if side_by_side else out, item.pts)
                first = item.time if first is None else first
                last = item.time
                done += 1
                if progress is not None:
                    progress(done, info.frames)
            writer.close()
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
    seconds = time.perf_counter() - start
    duration = (last - first) + 1.0 / float(info.fps) if first is not None and last is not None else 0.0
    return VideoResult(output, done, duration, seconds, meter.value, enhancer.scene_cuts, audio)
