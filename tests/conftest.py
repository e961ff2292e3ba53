"""Shared fixtures: the datasets folder beside the repository (skip when absent)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("CLEARWATER_SHARED", ROOT.parent / "shared"))
DATASETS = SHARED / "datasets"
REFERENCE = SHARED / "reference"


@pytest.fixture(scope="session")
def datasets() -> Path:
    """``../shared/datasets``; the test is skipped where it is missing."""
    if not DATASETS.is_dir():
        pytest.skip(f"datasets folder not found at {DATASETS}")
    return DATASETS


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """``../shared/reference``; the test is skipped where it is missing."""
    if not REFERENCE.is_dir():
        pytest.skip(f"reference folder not found at {REFERENCE}")
    return REFERENCE


def _write_camera_bag(path: Path, kind: str, streams: dict) -> None:
    """A real bag: ``{topic: [RGB uint8 frames]}`` interleaved in time, plus a ``/note`` String topic.

    ``kind`` is ``'ros1'``, ``'ros2-sqlite3'`` or ``'ros2-mcap'``. Topics ending in
    ``/compressed`` get PNG ``CompressedImage`` messages, the others bgr8 ``Image``.
    Frame ``i`` of camera ``k`` is stamped ``100 s + i * 50 ms + k * 1 ms`` and written
    7 us later in bag time (so stamps and bag times differ); frame ``i`` of the first
    camera is followed by note ``"frame i"``.
    """
    import cv2
    import numpy as np
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
    T = ts.types
    if kind == "ros1":
        writer, ser = Writer1(path), ts.serialize_ros1
    else:
        plugin = StoragePlugin.MCAP if kind == "ros2-mcap" else StoragePlugin.SQLITE3
        writer, ser = Writer2(path, version=9, storage_plugin=plugin), ts.serialize_cdr
    with writer:
        conns = {}
        for topic in streams:
            msgtype = "sensor_msgs/msg/CompressedImage" if topic.endswith("/compressed") else "sensor_msgs/msg/Image"
            conns[topic] = (writer.add_connection(topic, msgtype, typestore=ts), msgtype)
        note = writer.add_connection("/note", "std_msgs/msg/String", typestore=ts)
        for i in range(max(len(f) for f in streams.values())):
            for k, (topic, frames) in enumerate(streams.items()):
                if i >= len(frames):
                    continue
                f = frames[i]
                t_ns = 100 * 10**9 + i * 50_000_000 + k * 1_000_000
                stamp = T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
                seq = {"seq": i} if kind == "ros1" else {}  # ROS 2 headers have no seq
                hdr = T["std_msgs/msg/Header"](**seq, stamp=stamp, frame_id="cam")
                conn, msgtype = conns[topic]
                if msgtype.endswith("CompressedImage"):
                    msg = T[msgtype](header=hdr, format="png", data=cv2.imencode(".png", f[:, :, ::-1])[1].reshape(-1))
                else:
                    msg = T[msgtype](
                        header=hdr,
                        height=f.shape[0],
                        width=f.shape[1],
                        encoding="bgr8",
                        is_bigendian=0,
                        step=f.shape[1] * 3,
                        data=np.ascontiguousarray(f[:, :, ::-1]).reshape(-1),
                    )
                writer.write(conn, t_ns + 7_000, ser(msg, msgtype))
                if k == 0:
                    text = T["std_msgs/msg/String"](data=f"frame {i}")
                    writer.write(note, t_ns + 7_001, ser(text, "std_msgs/msg/String"))


@pytest.fixture(scope="session")
def camera_bag():
    """``camera_bag(path, kind, {topic: frames})`` writes a real bag with ``rosbags``."""
    return _write_camera_bag
