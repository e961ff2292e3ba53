"""A bag in time windows: the image topic enhanced window by window, then joined in order.

:func:`plan_windows` cuts the bag time of an image topic into windows;
:func:`enhance_window` enhances the topic's messages of one window (its smoothing
warmed up on the messages before it, as :mod:`clearwater.stream.segments` does for
video) into a part file of serialised messages; :func:`join_windows` copies the bag
with every message unchanged, as :func:`clearwater.io.bag.process_bag` does, and
adds the enhanced messages from the parts in order. The output appears under its
name only when complete.
"""

from __future__ import annotations

import os
import pickle
import tempfile
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..ros.image_conv import MalformedImage
from ..ros.node_logic import EnhancerCore, enhanced_topic_for, stamp_seconds
from .bag import (
    IMAGE_TYPES,
    BagError,
    BagSummary,
    TopicSummary,
    _copy_connection,
    _messages,
    _open_writer,
    _remove,
    _typestore,
    bag_kind,
)

__all__ = ["Window", "WindowResult", "plan_windows", "enhance_window", "join_windows"]


@dataclass(frozen=True)
class Window:
    """Messages with bag time ``start <= t < stop`` (ns), smoothing warmed up from ``warm``."""

    index: int
    warm: int
    start: int
    stop: int


@dataclass(frozen=True)
class WindowResult:
    """A window's part file and how many of its frames were enhanced or malformed."""

    index: int
    part: Path
    enhanced: int
    malformed: int


def _read_errors() -> tuple:
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error

    return (AnyReaderError, Reader1Error, Reader2Error, OSError, EOFError, KeyError, IndexError, ValueError)


class _Bag:
    """An open reader with the image topic's connections checked (a context manager)."""

    def __init__(self, src: Path, topic: str, out_topic: str | None = None) -> None:
        from rosbags.highlevel import AnyReader

        self.src = Path(src)
        if not self.src.exists():
            raise BagError(f"input bag {self.src} does not exist")
        self.kind = bag_kind(self.src)
        try:
            self.reader = AnyReader([self.src], default_typestore=_typestore(self.kind))
            self.reader.open()
        except _read_errors() as exc:
            raise BagError(f"cannot read bag {self.src}: {exc}") from exc
        conns = [c for c in self.reader.connections if c.topic == topic]
        problem = None
        if not conns:
            images = sorted({c.topic for c in self.reader.connections if c.msgtype in IMAGE_TYPES})
            problem = f"bag {self.src} has no topic {topic!r}; image topics: {', '.join(images) or '(none)'}"
        elif any(c.msgtype not in IMAGE_TYPES for c in conns) or len({c.msgtype for c in conns}) > 1:
            problem = f"topic {topic!r} in {self.src} is {conns[0].msgtype}; expected one of {', '.join(IMAGE_TYPES)}"
        elif out_topic is not None and any(c.topic == out_topic for c in self.reader.connections):
            problem = f"bag {self.src} already has the output topic {out_topic!r}; pass another --out-topic"
        if problem:
            self.reader.close()
            raise BagError(problem)
        self.conns = conns
        self.msgtype = conns[0].msgtype

    def __enter__(self) -> _Bag:
        return self

    def __exit__(self, *exc) -> None:
        self.reader.close()


def plan_windows(src, topic: str, *, window_seconds: float, warmup_seconds: float) -> list[Window]:
    """Windows of ``window_seconds`` of bag time over the topic's messages."""
    if not window_seconds > 0:
        raise ValueError(f"window_seconds must be positive, got {window_seconds!r}")
    with _Bag(Path(src), topic) as bag:
        times = [t for _, t, _ in bag.reader.messages(connections=bag.conns)]
    if not times:
        raise BagError(f"topic {topic!r} in {src} has no messages")
    step, warm = int(window_seconds * 1e9), int(max(warmup_seconds, 0.0) * 1e9)
    windows, start = [], times[0]
    while start <= times[-1]:
        stop = start + step
        windows.append(Window(len(windows), max(times[0], start - warm), start, stop))
        start = stop
    return windows


def enhance_window(
    window: Window,
    src,
    topic: str,
    part,
    *,
    method: str,
    params: Mapping[str, Any] | None = None,
    smoothing: bool = True,
    time_constant: float = 1.0,
    scene_cut: float = 0.35,
    jpeg_quality: int = 90,
) -> WindowResult:
    """Enhance the topic's messages of ``window`` into the part file ``part`` (written atomically)."""
    part = Path(part)
    core = EnhancerCore(
        {
            "method": method,
            "smoothing": smoothing,
            "time_constant": time_constant,
            "scene_cut": scene_cut,
            "jpeg_quality": jpeg_quality,
            **dict(params or {}),
        }
    )
    out: list[tuple[int, bytes | None]] = []
    with _Bag(Path(src), topic) as bag:
        ts = bag.reader.typestore
        serialize = ts.serialize_ros1 if bag.kind == "ros1" else ts.serialize_cdr
        out_cls = ts.types[bag.msgtype]
        for conn, stamp, raw in bag.reader.messages(connections=bag.conns, start=window.warm, stop=window.stop):
            try:
                msg = bag.reader.deserialize(raw, conn.msgtype)
            except _read_errors() as exc:
                raise BagError(f"bag {src}: a message on {topic} at {stamp} ns does not deserialize: {exc}") from exc
            t = stamp_seconds(msg.header.stamp)
            try:
                if bag.msgtype.endswith("/CompressedImage"):
                    fmt, data = core.process_compressed(msg, t)
                    result = out_cls(header=msg.header, format=fmt, data=data)
                else:
                    img, _ = core.process_image(msg, t)
                    result = out_cls(
                        header=msg.header,
                        height=img.height,
                        width=img.width,
                        encoding=img.encoding,
                        is_bigendian=img.is_bigendian,
                        step=img.step,
                        data=img.data,
                    )
            except MalformedImage:
                result = None
            if stamp >= window.start:
                out.append((stamp, None if result is None else bytes(serialize(result, bag.msgtype))))
    part.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=part.parent, prefix=f".{part.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(out, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, part)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return WindowResult(window.index, part, sum(d is not None for _, d in out), sum(d is None for _, d in out))


def _enhanced(parts: list[Path]) -> Iterator[tuple[int, bytes | None]]:
    for part in parts:
        with open(part, "rb") as fh:
            yield from pickle.load(fh)  # our own part files, written by enhance_window


def join_windows(
    src,
    dst,
    *,
    topic: str,
    out_topic: str | None,
    parts: list[Path],
    progress: Callable[[int, int], None] | None = None,
) -> BagSummary:
    """Copy ``src`` into ``dst`` with every message, adding the enhanced messages of ``parts`` (in order)."""
    src, dst = Path(src), Path(dst)
    if dst.exists() or dst.is_symlink():
        raise FileExistsError(f"output {dst} exists; choose a new name or remove it first")
    out_topic = out_topic or enhanced_topic_for(topic)
    staging = dst.parent / f".{dst.name}.partial-{os.getpid()}"
    target = staging / dst.name
    copied = enhanced = malformed = 0
    try:
        with _Bag(src, topic, out_topic) as bag:
            staging.mkdir()
            ts = bag.reader.typestore
            ids = {c.id for c in bag.conns}
            total = sum(c.msgcount for c in bag.conns)
            pending = _enhanced(parts)
            with _open_writer(bag.kind, target) as writer:
                mapping = {c.id: _copy_connection(writer, bag.kind, c, ts) for c in bag.reader.connections}
                first = bag.conns[0]
                if bag.kind == "ros1":
                    out_conn = writer.add_connection(out_topic, bag.msgtype, typestore=ts, callerid=first.ext.callerid)
                else:
                    out_conn = writer.add_connection(
                        out_topic, bag.msgtype, typestore=ts, offered_qos_profiles=first.ext.offered_qos_profiles
                    )
                for conn, stamp, raw in _messages(bag.reader, src, _read_errors()):
                    writer.write(mapping[conn.id], stamp, raw)
                    copied += 1
                    if conn.id not in ids:
                        continue
                    at, data = next(pending, (None, None))
                    if at != stamp:
                        raise BagError(f"bag {src}: the enhanced windows do not line up with {topic} at {stamp} ns")
                    if data is None:
                        malformed += 1
                    else:
                        writer.write(out_conn, stamp, data)
                        enhanced += 1
                    if progress is not None:
                        progress(enhanced + malformed, total)
        os.replace(target, dst)
    finally:
        _remove(staging)
    return BagSummary(dst, bag.kind, (TopicSummary(topic, out_topic, bag.msgtype, enhanced, malformed),), copied)
