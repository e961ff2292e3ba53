"""Video cut at keyframes and joined again: the I/O half of enhancing a video in segments.

- :func:`keyframes`: the presentation timestamps of the first video stream's
  keyframes, from the container's packets (nothing is decoded).
- :func:`read_span`: the decoded frames whose timestamps lie in ``[start, end)``,
  seeking to the keyframe at or before ``start``.
- :func:`join_parts`: segment files (each holding its frames with their original
  timestamps) into one file, with the source's audio copied. The video packets are
  copied as they are when the parts' streams are alike and their decode order runs
  on across the joins; otherwise the parts are decoded and encoded once more. The
  result appears under its name only when complete.
"""

from __future__ import annotations

import heapq
import os
import queue
import tempfile
import threading
from collections.abc import Iterable, Iterator
from fractions import Fraction
from pathlib import Path

from .video import _AUDIO_REMUX, VideoError, VideoFrame, VideoReader, VideoWriter, _container_kind, _open_input

__all__ = ["keyframes", "read_span", "join_parts"]

_AHEAD = 8  # decoded frames waiting for the caller at most
_END = object()


def keyframes(path) -> list[int]:
    """Timestamps (in the video stream's ``time_base``) of the keyframes, in order."""
    path = Path(path)
    container = _open_input(path)
    try:
        stream = container.streams.video[0]
        found = sorted({p.pts for p in container.demux(stream) if p.is_keyframe and p.pts is not None})
    finally:
        container.close()
    if not found:
        raise VideoError(f"{path}: no keyframe found")
    return found


def read_span(path, start: int, end: int | None) -> Iterator[VideoFrame]:
    """Decode the frames with ``start <= pts < end`` (``end`` None: to the end of the file).

    The decoding runs in a background thread a few frames ahead of the caller (PyAV
    releases the GIL in the decoder), as :class:`~clearwater.io.video.VideoReader` does.
    """
    items: queue.Queue = queue.Queue(maxsize=_AHEAD)
    stop = threading.Event()

    def produce() -> None:
        try:
            for frame in _decode_span(Path(path), start, end):
                while not stop.is_set():
                    try:
                        items.put(frame, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
            items.put(_END)
        except BaseException as exc:  # handed to the caller's thread
            items.put(exc)

    thread = threading.Thread(target=produce, name="clearwater-decode-span", daemon=True)
    thread.start()
    try:
        while True:
            item = items.get()
            if item is _END:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        while thread.is_alive():
            try:
                items.get(timeout=0.1)
            except queue.Empty:
                pass


def _decode_span(path: Path, start: int, end: int | None) -> Iterator[VideoFrame]:
    import av

    container = _open_input(path)
    try:
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        tb = stream.time_base or Fraction(1, 90000)
        if start > 0:
            container.seek(int(start), stream=stream, backward=True, any_frame=False)
        last = None
        try:
            for packet in container.demux(stream):
                for frame in packet.decode():
                    pts = frame.pts if frame.pts is not None else (0 if last is None else last + 1)
                    last = pts
                    if pts < start:
                        continue
                    if end is not None and pts >= end:
                        return
                    yield VideoFrame(frame.to_ndarray(format="rgb24"), int(pts), float(pts * tb))
        except (av.FFmpegError, ValueError, OSError) as exc:
            raise VideoError(f"{path}: decoding failed near pts {last} ({exc})") from None
    finally:
        container.close()


def _packets(path: Path, kind: str, stream_out, order: int) -> Iterator[tuple[float, int, object]]:
    """``(decode time in s, order, packet)`` of the first ``kind`` ("video"/"audio") stream,
    retargeted to ``stream_out``."""
    container = _open_input(path)
    try:
        stream = getattr(container.streams, kind)[0]
        for packet in container.demux(stream):
            if packet.dts is None:  # the demuxer's empty flush packet
                continue
            packet.stream = stream_out
            yield float(packet.dts * packet.time_base), order, packet
    finally:
        container.close()


def _copyable(parts: list[Path]) -> bool:
    """Whether the parts' video packets can follow each other in one stream unchanged."""
    headers = set()
    last_dts = None
    for part in parts:
        container = _open_input(part)
        try:
            cc = container.streams.video[0].codec_context
            headers.add((cc.name, cc.width, cc.height, cc.pix_fmt, bytes(cc.extradata or b"")))
            dts = [p.dts * p.time_base for p in container.demux(container.streams.video[0]) if p.dts is not None]
        finally:
            container.close()
        if not dts or (last_dts is not None and dts[0] <= last_dts):
            return False
        last_dts = dts[-1]
    return len(headers) == 1


def _temporary(output: Path) -> Path:
    fd, tmp = tempfile.mkstemp(dir=output.parent, prefix=f".{output.stem}.", suffix=f".partial{output.suffix}")
    os.close(fd)
    return Path(tmp)


def join_parts(
    parts: Iterable[str | Path], output, *, source, codec: str, crf: int | None, preset: str, overwrite: bool = False
) -> tuple[str, str]:
    """Join ``parts`` (in order) into ``output`` with the audio of ``source``.

    Returns ``(video, audio)``: how each was joined, ``"copied"`` or ``"re-encoded"``
    (audio ``"none"`` when ``source`` has none). Raises VideoError naming the file
    at fault; nothing is left at ``output`` then.
    """
    import av

    parts = [Path(p) for p in parts]
    output = Path(output)
    source = Path(source)
    if output.exists() and not overwrite:
        raise FileExistsError(f"{output}: already exists (use --overwrite to replace it)")
    if not parts:
        raise VideoError(f"{output}: no segment to join")
    probe_src = _open_input(source)
    try:
        audio_template = probe_src.streams.audio[0] if probe_src.streams.audio else None
        audio_name = audio_template.codec_context.name if audio_template is not None else None
    finally:
        probe_src.close()
    kind = _container_kind(av.format.ContainerFormat(_format_name(output), "w").name)
    allowed = _AUDIO_REMUX.get(kind, set())
    audio_copies = audio_name is not None and (allowed is None or audio_name in allowed)
    if _copyable(parts) and (audio_name is None or audio_copies):
        _remux(parts, output, source if audio_name else None, overwrite)
        return "copied", ("copied" if audio_name else "none")
    return "re-encoded", _reencode(parts, output, source, codec=codec, crf=crf, preset=preset, overwrite=overwrite)


def _format_name(output: Path) -> str:
    suffix = output.suffix.lower().lstrip(".")
    return {"mkv": "matroska", "m4v": "mp4", "ts": "mpegts", "qt": "mov"}.get(suffix, suffix)


def _remux(parts: list[Path], output: Path, source: Path | None, overwrite: bool) -> None:
    import av

    from .image import replacement_mode

    tmp = _temporary(output)
    try:
        os.chmod(tmp, replacement_mode(output))
        out = av.open(str(tmp), "w", format=_format_name(output))
        try:
            first = _open_input(parts[0])
            src = _open_input(source) if source is not None else None
            try:
                vs = out.add_stream_from_template(first.streams.video[0])
                streams = [_chain(_packets(p, "video", vs, 0) for p in parts)]
                if src is not None:
                    streams.append(_packets(source, "audio", out.add_stream_from_template(src.streams.audio[0]), 1))
                for _, _, packet in heapq.merge(*streams, key=lambda item: (item[0], item[1])):
                    out.mux(packet)
            finally:
                first.close()
                if src is not None:
                    src.close()
        finally:
            out.close()
        if output.exists() and not overwrite:
            raise FileExistsError(f"{output}: appeared while the parts were joined; not replaced")
        os.replace(tmp, output)
    except av.FFmpegError as exc:
        raise VideoError(f"{output}: joining the segments failed ({exc})") from None
    finally:
        tmp.unlink(missing_ok=True)


def _chain(iterators) -> Iterator:
    for it in iterators:
        yield from it


def _reencode(
    parts: list[Path], output: Path, source: Path, *, codec: str, crf: int | None, preset: str, overwrite: bool
) -> str:
    with VideoReader(parts[0], audio=False) as first:
        width, height = first.info.width, first.info.height
    src = _open_input(source)
    try:
        vs = src.streams.video[0]
        tb = Fraction(vs.time_base or Fraction(1, 90000))
        rate = Fraction(vs.average_rate or vs.guessed_rate or Fraction(30, 1))
        audio = src.streams.audio[0] if src.streams.audio else None
        writer = VideoWriter(
            output,
            width=width,
            height=height,
            fps=rate,
            time_base=tb,
            codec=codec,
            crf=crf,
            preset=preset,
            audio_template=audio,
            overwrite=overwrite,
        )
        try:
            frames = ((f.time, 0, f) for f in _chain(read_span(p, 0, None) for p in parts))
            streams = [frames] + ([_packets(source, "audio", audio, 1)] if audio is not None else [])
            for _, is_audio, item in heapq.merge(*streams, key=lambda entry: (entry[0], entry[1])):
                if is_audio:
                    writer.write_audio(item)
                else:
                    writer.write(item.rgb, int(round(item.time / float(tb))))
            writer.close()
        except BaseException:
            writer.abort()
            raise
        return "none" if audio is None else ("re-encoded" if writer.reencodes_audio else "copied")
    finally:
        src.close()
