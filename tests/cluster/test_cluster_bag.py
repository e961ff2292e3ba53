"""A bag in time windows on a real Dask cluster, joined in order: the same bag as a local run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.cluster.bag import process_bag_on_cluster
from clearwater.io.bag import process_bag

TS = get_typestore(Stores.ROS1_NOETIC)


def _bag(path: Path, n: int) -> None:
    """``n`` bgr8 frames 0.2 s apart on /cam/image_raw (light drifting), and a /note beside each."""
    T = TS.types
    rng = np.random.default_rng(2)
    texture = rng.integers(0, 50, (36, 48, 3))
    with Writer(path) as writer:
        cam = writer.add_connection("/cam/image_raw", "sensor_msgs/msg/Image", typestore=TS)
        note = writer.add_connection("/note", "std_msgs/msg/String", typestore=TS)
        for i in range(n):
            t_ns = 100 * 10**9 + i * 200_000_000
            frame = np.clip(texture + np.array([30 + 2 * i, 80 + 30 * np.sin(i / 5), 110]), 0, 255).astype(np.uint8)
            hdr = T["std_msgs/msg/Header"](
                seq=i, stamp=T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id="cam"
            )
            msg = T["sensor_msgs/msg/Image"](
                header=hdr, height=36, width=48, encoding="bgr8", is_bigendian=0, step=144, data=frame.reshape(-1)
            )
            writer.write(cam, t_ns + 5_000, TS.serialize_ros1(msg, "sensor_msgs/msg/Image"))
            writer.write(
                note,
                t_ns + 6_000,
                TS.serialize_ros1(T["std_msgs/msg/String"](data=f"frame {i}"), "std_msgs/msg/String"),
            )


def _messages(path: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([path], default_typestore=TS) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


def _pixels(raw: bytes) -> np.ndarray:
    msg = TS.deserialize_ros1(raw, "sensor_msgs/msg/Image")
    return np.asarray(msg.data, np.float64).reshape(msg.height, msg.width, 3)


def test_bag_windows_joined_in_order_match_the_local_run(tmp_path, dask_client):
    src = tmp_path / "in.bag"
    _bag(src, 60)  # 12 s of bag time: four windows of 3 s, three of them warmed up
    local = process_bag(src, tmp_path / "local.bag", topics=["/cam/image_raw"])
    joined = process_bag_on_cluster(
        dask_client, src, tmp_path / "cluster.bag", topic="/cam/image_raw", window_seconds=3
    )
    assert (
        (joined.messages_copied, joined.frames_enhanced) == (local.messages_copied, local.frames_enhanced) == (120, 60)
    )
    ours, theirs = _messages(tmp_path / "cluster.bag"), _messages(tmp_path / "local.bag")
    assert [(topic, t) for topic, t, _ in ours] == [(topic, t) for topic, t, _ in theirs]
    plain = [(m, n) for m, n in zip(ours, theirs, strict=True) if m[0] != "/cam/image_enhanced"]
    assert all(m == n for m, n in plain) and len(plain) == 120
    enhanced = [(m, n) for m, n in zip(ours, theirs, strict=True) if m[0] == "/cam/image_enhanced"]
    worst = min(
        10 * np.log10(255.0**2 / max(np.mean((_pixels(m[2]) - _pixels(n[2])) ** 2), 1e-12)) for m, n in enhanced
    )
    assert worst >= 40.0, f"an enhanced frame is {worst:.1f} dB from the local run"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_bag_command_on_local_cluster_adds_the_topic(tmp_path):
    src = tmp_path / "in.bag"
    _bag(src, 10)
    result = CliRunner().invoke(
        app, ["bag", str(src), str(tmp_path / "out.bag"), "--topic", "/cam/image_raw", "--scheduler", "local:2"]
    )
    assert result.exit_code == 0, result.output
    assert "20 messages copied, 10 frames on /cam/image_enhanced" in " ".join(result.output.split())
