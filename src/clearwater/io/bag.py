"""Enhance the image topics of a ROS bag after the mission, with ``rosbags`` (no ROS needed).

Reads ROS 1 ``.bag`` files and ROS 2 bag folders (sqlite3 or mcap storage; a folder is
ROS 2 when it holds ``metadata.yaml``, whatever its name), copies every message of every
topic unchanged (same bytes, same bag time, same connection metadata), and adds one
enhanced topic beside each input topic: each ``sensor_msgs/Image`` (or
``sensor_msgs/CompressedImage``) message gives one message of the same type with the
same header and the same bag time, enhanced through the stream layer (temporal
smoothing driven by the header stamps, one smoothing state per input topic), in the
input's encoding (see :mod:`clearwater.ros.image_conv`). Without a topic list every
Image and CompressedImage topic is enhanced; output names follow
:func:`~clearwater.ros.node_logic.enhanced_topic_for`.

The output is written under a hidden sibling folder ``.OUTPUT.partial-<pid>`` and
renamed into place at the end, so a failure (a corrupt input, a full disk, an
interrupt) never leaves a partial bag under the final name. Such a folder left by a
process that was killed outright is removed by the next run
(:func:`remove_stale_partials`).
"""

from __future__ import annotations

import os
import re
import shutil
import sqlite3
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..api import DEFAULT_METHOD
from ..methods import get_method
from ..ros.image_conv import MalformedImage
from ..ros.node_logic import EnhancerCore, enhanced_topic_for, stamp_seconds

__all__ = [
    "BagError",
    "BagSummary",
    "TopicSummary",
    "IMAGE_TYPES",
    "bag_kind",
    "bag_topics",
    "process_bag",
    "remove_stale_partials",
]

#: Message types the processor enhances (ROS 2 names, as rosbags spells them).
IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")

#: Inside a staging folder: the link through which a ROS 2 folder named ``*.bag`` is read.
_INPUT_LINK = "input"


class BagError(ValueError):
    """A bag that cannot be read or processed; the message names the file."""


@dataclass(frozen=True)
class TopicSummary:
    """One enhanced topic of :class:`BagSummary`."""

    topic: str
    out_topic: str
    msgtype: str
    frames_enhanced: int
    frames_malformed: int


@dataclass(frozen=True)
class BagSummary:
    """What :func:`process_bag` did."""

    output: Path
    kind: str  # 'ros1', 'ros2-sqlite3' or 'ros2-mcap'
    topics: tuple[TopicSummary, ...]
    messages_copied: int

    @property
    def frames_enhanced(self) -> int:
        """Frames enhanced on all topics."""
        return sum(t.frames_enhanced for t in self.topics)

    @property
    def frames_malformed(self) -> int:
        """Malformed frames skipped on all topics."""
        return sum(t.frames_malformed for t in self.topics)


def bag_kind(path: Path) -> str:
    """``'ros2-sqlite3'`` / ``'ros2-mcap'`` for a folder with ``metadata.yaml``, ``'ros1'`` for a ``.bag`` file.

    A folder is judged by its content, not its name: ``ros2 bag record -o run1.bag``
    makes a ROS 2 folder called ``run1.bag``.

    Raises
    ------
    BagError
        When ``path`` is neither.
    """
    path = Path(path)
    if path.is_dir():
        if not (path / "metadata.yaml").is_file():
            raise BagError(f"{path} is a folder without metadata.yaml, so not a ROS 2 bag")
        if any(path.glob("*.mcap")):
            return "ros2-mcap"
        if any(path.glob("*.db3")):
            return "ros2-sqlite3"
        raise BagError(f"ROS 2 bag {path}: no .db3 or .mcap storage file beside metadata.yaml")
    if path.is_file() and path.suffix == ".bag":
        return "ros1"
    raise BagError(f"{path} is not a bag: expected a ROS 1 .bag file or a ROS 2 bag folder with metadata.yaml")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_partials(dst: str | os.PathLike) -> list[Path]:
    """Remove the staging folders that killed runs left beside ``dst``; return them.

    A staging folder is ``.NAME.partial-<pid>`` in ``dst``'s folder, holding nothing but
    the bag ``NAME`` being written (and the input link). It is removed only when the
    process ``<pid>`` no longer exists, so a run still in progress keeps its own.
    """
    dst = Path(dst)
    folder = dst.parent
    if not folder.is_dir():
        return []
    pattern = re.compile(r"\.(?P<name>.+)\.partial-(?P<pid>[0-9]+)")
    removed = []
    for entry in folder.iterdir():
        m = pattern.fullmatch(entry.name)
        if m is None or entry.is_symlink() or not entry.is_dir():
            continue
        pid = int(m.group("pid"))
        if pid == os.getpid() or _pid_alive(pid):
            continue
        if not {p.name for p in entry.iterdir()} <= {m.group("name"), _INPUT_LINK}:
            continue  # not laid out as ours: leave it
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return sorted(removed)


def _typestore(kind: str):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)


def _open_writer(kind: str, path: Path):
    if kind == "ros1":
        from rosbags.rosbag1 import Writer as Writer1

        return Writer1(path)
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2

    plugin = StoragePlugin.MCAP if kind == "ros2-mcap" else StoragePlugin.SQLITE3
    return Writer2(path, version=8, storage_plugin=plugin)


def _copy_connection(writer: Any, kind: str, conn: Any, typestore: Any) -> Any:
    """Add a connection to the writer with the input connection's metadata."""
    if kind == "ros1":
        return writer.add_connection(
            conn.topic,
            conn.msgtype,
            msgdef=conn.msgdef.data,
            md5sum=conn.digest,
            callerid=conn.ext.callerid,
            latching=conn.ext.latching,
        )
    if conn.msgdef.data and conn.digest:
        return writer.add_connection(
            conn.topic,
            conn.msgtype,
            msgdef=conn.msgdef.data,
            rihs01=conn.digest,
            serialization_format=conn.ext.serialization_format,
            offered_qos_profiles=conn.ext.offered_qos_profiles,
        )
    return writer.add_connection(
        conn.topic,
        conn.msgtype,
        typestore=typestore,
        serialization_format=conn.ext.serialization_format,
        offered_qos_profiles=conn.ext.offered_qos_profiles,
    )


def _remove(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists():
        path.unlink()


def _messages(reader: Any, src: Path, errors: tuple) -> Iterator[tuple[Any, int, bytes]]:
    """``reader.messages()`` with read failures turned into BagError naming the file."""
    it = reader.messages()
    n = 0
    while True:
        try:
            item = next(it)
        except StopIteration:
            return
        except errors as exc:
            raise BagError(f"bag {src} is corrupt after {n} messages: {type(exc).__name__}: {exc}") from exc
        n += 1
        yield item


def _read_errors() -> tuple[type[BaseException], ...]:
    import apsw  # rosbags reads sqlite3 storage with apsw (a dependency of rosbags)
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error

    return (
        AnyReaderError,
        Reader1Error,
        Reader2Error,
        apsw.Error,
        sqlite3.Error,
        OSError,
        EOFError,
        KeyError,
        IndexError,
        ValueError,
    )


def _open_reader(src: Path, kind: str, link_dir: Path) -> Any:
    """An open ``AnyReader`` on ``src``, BagError naming it when that fails.

    ``AnyReader`` takes every path ending in ``.bag`` for a ROS 1 file, so a ROS 2 folder
    of that name is read through a link named :data:`_INPUT_LINK` inside ``link_dir``.
    """
    from rosbags.highlevel import AnyReader

    path = src
    if kind != "ros1" and src.suffix == ".bag":
        path = link_dir / _INPUT_LINK
        path.symlink_to(src.resolve(), target_is_directory=True)
    try:
        reader = AnyReader([path], default_typestore=_typestore(kind))
        reader.open()
    except _read_errors() as exc:
        raise BagError(f"cannot read bag {src}: {exc}") from exc
    return reader


def _plan(
    src: Path, connections: Sequence[Any], topics: Sequence[str] | None, out_topic: str | None
) -> dict[str, tuple[str, str]]:
    """``{input topic: (output topic, message type)}`` for the bag's ``connections``."""
    types: dict[str, set[str]] = {}
    for c in connections:
        types.setdefault(c.topic, set()).add(c.msgtype)
    images = sorted(t for t, ms in types.items() if ms & set(IMAGE_TYPES))
    if topics is None or len(topics) == 0:
        if not images:
            listed = ", ".join(f"{t} ({'/'.join(sorted(ms))})" for t, ms in sorted(types.items())) or "(none)"
            raise BagError(f"bag {src} has no Image or CompressedImage topic; topics: {listed}")
        chosen = images
    else:
        chosen = list(dict.fromkeys(topics))  # a topic named twice is enhanced once
    for topic in chosen:
        if topic not in types:
            raise BagError(f"bag {src} has no topic {topic!r}; image topics: {', '.join(images) or '(none)'}")
        bad = sorted(types[topic] - set(IMAGE_TYPES))
        if bad:
            raise BagError(f"topic {topic!r} in {src} is {bad[0]}; expected one of {', '.join(IMAGE_TYPES)}")
        if len(types[topic]) > 1:
            raise BagError(f"topic {topic!r} in {src} mixes message types {sorted(types[topic])}")
    if out_topic is not None and len(chosen) != 1:
        raise BagError(
            f"out_topic {out_topic!r} names one output topic, so it needs exactly one input topic; "
            f"got {len(chosen)}: {', '.join(chosen)}"
        )
    plan: dict[str, tuple[str, str]] = {}
    by_output: dict[str, str] = {}
    for topic in chosen:
        out = out_topic if out_topic is not None else enhanced_topic_for(topic)
        if out in by_output:
            raise BagError(
                f"topics {by_output[out]!r} and {topic!r} of {src} would both be written to {out!r}; "
                "choose the topics with --topic and name the output with --out-topic"
            )
        if out in types:
            raise BagError(
                f"the output topic {out!r} for {topic!r} is already in bag {src}; "
                "choose the topics with --topic and name the output with --out-topic"
            )
        by_output[out] = topic
        plan[topic] = (out, next(iter(types[topic])))
    return plan


def bag_topics(
    src: str | os.PathLike, *, topics: Sequence[str] | None = None, out_topic: str | None = None
) -> dict[str, str]:
    """The topics :func:`process_bag` would enhance: ``{input topic: output topic}``.

    Parameters are those of :func:`process_bag`; nothing is written.

    Raises
    ------
    BagError
        As :func:`process_bag` does for the input and the topics.
    """
    src = Path(src)
    if not src.exists():
        raise BagError(f"input bag {src} does not exist")
    kind = bag_kind(src)
    with tempfile.TemporaryDirectory(prefix="clearwater-bag-") as tmp:  # for the link of _open_reader
        reader = _open_reader(src, kind, Path(tmp))
        try:
            plan = _plan(src, reader.connections, topics, out_topic)
        finally:
            reader.close()
    return {t: out for t, (out, _) in plan.items()}


def _write_error(dst: Path, exc: BaseException) -> BagError:
    reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    return BagError(f"cannot write the output bag {dst}: {reason}")


def process_bag(
    src: str | os.PathLike,
    dst: str | os.PathLike,
    *,
    topics: Sequence[str] | None = None,
    out_topic: str | None = None,
    method: str = DEFAULT_METHOD,
    params: Mapping[str, Any] | None = None,
    smoothing: bool = True,
    time_constant: float = 1.0,
    scene_cut: float = 0.35,
    jpeg_quality: int = 90,
    progress: Callable[[int, int], None] | None = None,
) -> BagSummary:
    """Copy a bag and add an enhanced topic beside each image topic.

    Parameters
    ----------
    src : path
        A ROS 1 ``.bag`` file or a ROS 2 bag folder (sqlite3 or mcap).
    dst : path
        The output, of the same kind; must not exist; its folder must.
    topics : sequence of str, optional
        The image topics to enhance (``sensor_msgs/Image`` or ``CompressedImage``);
        default every such topic of the bag.
    out_topic : str, optional
        The enhanced topic when ``topics`` holds one topic; default
        :func:`~clearwater.ros.node_logic.enhanced_topic_for` (``/cam/image_raw`` ->
        ``/cam/image_enhanced``, ``/cam/image_raw/compressed`` ->
        ``/cam/image_enhanced/compressed``, ``/cam/depth`` -> ``/cam/depth_enhanced``).
    method, params
        The method and its parameters (validated before any output is written).
    smoothing, time_constant, scene_cut
        The stream layer's temporal smoothing (:class:`~clearwater.stream.StreamEnhancer`),
        one state per input topic.
    jpeg_quality : int
        For CompressedImage JPEG inputs.
    progress : callable, optional
        ``progress(done, total)`` after each frame of the enhanced topics.

    Raises
    ------
    FileExistsError
        ``dst`` exists.
    BagError
        Unreadable or corrupt input; a topic that is missing or not an image; two
        inputs that would share an output topic, or an output topic already in the
        bag; a missing output folder; a failed write (a full disk). No output is left
        behind.
    ValueError
        Unknown method or invalid parameter values.
    """
    src, dst = Path(src), Path(dst)
    if dst.exists() or dst.is_symlink():
        raise FileExistsError(f"output {dst} exists; choose a new name or remove it first")
    if not src.exists():
        raise BagError(f"input bag {src} does not exist")
    if not dst.parent.is_dir():
        raise BagError(f"output folder {dst.parent} does not exist (for {dst})")
    kind = bag_kind(src)
    get_method(method).resolve(params)  # unknown or invalid parameters fail here, naming them
    settings = {
        "method": method,
        "smoothing": smoothing,
        "time_constant": time_constant,
        "scene_cut": scene_cut,
        "jpeg_quality": jpeg_quality,
        **dict(params or {}),
    }
    EnhancerCore(settings)  # invalid stream settings fail before anything is written
    from rosbags.rosbag1 import WriterError as Writer1Error
    from rosbags.rosbag2 import WriterError as Writer2Error

    write_errors = (OSError, Writer1Error, Writer2Error, sqlite3.Error)  # reading errors are BagErrors by now
    read_errors = _read_errors()
    staging = dst.parent / f".{dst.name}.partial-{os.getpid()}"
    target = staging / dst.name
    copied = 0
    try:
        try:
            staging.mkdir()
        except OSError as exc:
            raise _write_error(dst, exc) from None
        reader = _open_reader(src, kind, staging)
        try:
            plan = _plan(src, reader.connections, topics, out_topic)
            conns = [c for c in reader.connections if c.topic in plan]
            total = sum(c.msgcount for c in conns)
            cores = {topic: EnhancerCore(settings) for topic in plan}  # each camera smooths on its own
            counts = {topic: [0, 0] for topic in plan}  # enhanced, malformed
            ts = reader.typestore
            serialize = ts.serialize_ros1 if kind == "ros1" else ts.serialize_cdr
            try:
                with _open_writer(kind, target) as writer:
                    mapping = {c.id: _copy_connection(writer, kind, c, ts) for c in reader.connections}
                    outs = {}
                    for topic, (out_name, msgtype) in plan.items():
                        first = next(c for c in conns if c.topic == topic)
                        if kind == "ros1":
                            outs[topic] = writer.add_connection(
                                out_name, msgtype, typestore=ts, callerid=first.ext.callerid
                            )
                        else:
                            outs[topic] = writer.add_connection(
                                out_name, msgtype, typestore=ts, offered_qos_profiles=first.ext.offered_qos_profiles
                            )
                    done = 0
                    for conn, stamp, raw in _messages(reader, src, read_errors):
                        writer.write(mapping[conn.id], stamp, raw)
                        copied += 1
                        if conn.topic not in plan:
                            continue
                        out_msg = _enhance(
                            reader, cores[conn.topic], conn, raw, plan[conn.topic][1], ts, src, copied, read_errors
                        )
                        if out_msg is None:
                            counts[conn.topic][1] += 1
                        else:
                            writer.write(outs[conn.topic], stamp, serialize(out_msg, plan[conn.topic][1]))
                            counts[conn.topic][0] += 1
                        done += 1
                        if progress is not None:
                            progress(done, total)
            except write_errors as exc:
                raise _write_error(dst, exc) from None
        finally:
            reader.close()
        try:
            os.replace(target, dst)
        except OSError as exc:
            raise _write_error(dst, exc) from None
    finally:
        _remove(staging)
    summaries = tuple(TopicSummary(t, out, msgtype, *counts[t]) for t, (out, msgtype) in plan.items())
    return BagSummary(dst, kind, summaries, copied)


def _enhance(
    reader: Any,
    core: EnhancerCore,
    conn: Any,
    raw: bytes,
    msgtype: str,
    ts: Any,
    src: Path,
    index: int,
    read_errors: tuple,
) -> Any | None:
    """The enhanced message for one input message, or None when the image is malformed."""
    try:
        msg = reader.deserialize(raw, conn.msgtype)
    except read_errors as exc:
        raise BagError(f"bag {src}: message {index} on {conn.topic} does not deserialize: {exc}") from exc
    t = stamp_seconds(msg.header.stamp)
    out_cls = ts.types[msgtype]
    try:
        if msgtype.endswith("/CompressedImage"):
            fmt, data = core.process_compressed(msg, t)
            return out_cls(header=msg.header, format=fmt, data=data)
        img, _ = core.process_image(msg, t)
    except MalformedImage:
        return None
    return out_cls(
        header=msg.header,
        height=img.height,
        width=img.width,
        encoding=img.encoding,
        is_bigendian=img.is_bigendian,
        step=img.step,
        data=img.data,
    )
