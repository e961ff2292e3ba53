"""Bag processing: copies, enhanced topic, formats, smoothing, refusal and corruption."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

import clearwater
from clearwater.io.bag import BagError, process_bag
from clearwater.methods import get_method
from clearwater.stream import StreamEnhancer

KINDS = ("ros1", "ros2-sqlite3", "ros2-mcap")
TOPIC = "/cam/image_raw"


def _stats_method() -> str:
    """A cheap method with global statistics (so smoothing matters); identity if absent."""
    for name in ("simplest-color-balance", "gray-world"):
        try:
            get_method(name)
            return name
        except (ImportError, ValueError):
            continue
    return "identity"


def _frames(n: int, h: int = 36, w: int = 48) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    out = []
    for i in range(n):
        base = np.linspace(30 + 10 * i, 170, w)[None, :, None] * np.array([0.4, 0.8, 1.0])
        out.append(np.clip(base + rng.integers(0, 50, size=(h, w, 3)), 0, 255).astype(np.uint8))
    return out


def _read(path: Path, kind: str) -> dict[str, list]:
    ts = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
    out: dict[str, list] = {}
    with AnyReader([path], default_typestore=ts) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw), r.deserialize(raw, conn.msgtype)))
    return out


def _name(kind: str) -> str:
    return "in.bag" if kind == "ros1" else "in_bag"


def _hdr(h) -> tuple:
    """A header as plain values (each reader builds its own message classes)."""
    return (getattr(h, "seq", None), h.stamp.sec, h.stamp.nanosec, h.frame_id)


def _image(msg) -> np.ndarray:
    return np.asarray(msg.data).reshape(msg.height, msg.width, 3)[:, :, ::-1]


@pytest.mark.parametrize("kind", KINDS)
def test_bag_copies_every_message_and_adds_enhanced_topic(tmp_path, kind, camera_bag):
    frames = _frames(4)
    src = tmp_path / _name(kind)
    camera_bag(src, kind, {TOPIC: frames})
    dst = tmp_path / ("out.bag" if kind == "ros1" else "out_bag")
    method = _stats_method()
    summary = process_bag(src, dst, topics=[TOPIC], method=method, smoothing=False)
    assert [t.out_topic for t in summary.topics] == ["/cam/image_enhanced"] and summary.frames_enhanced == 4
    assert summary.messages_copied == 8 and summary.kind == kind
    before, after = _read(src, kind), _read(dst, kind)
    assert set(after) == {TOPIC, "/note", "/cam/image_enhanced"}
    for topic in (TOPIC, "/note"):  # copied unchanged: same bag times, same bytes
        assert [(t, raw) for t, raw, _ in after[topic]] == [(t, raw) for t, raw, _ in before[topic]]
    for (t_in, _, m_in), (t_out, _, m_out), frame in zip(
        before[TOPIC], after["/cam/image_enhanced"], frames, strict=True
    ):
        assert t_out == t_in
        assert _hdr(m_out.header) == _hdr(m_in.header)
        assert m_out.encoding == "bgr8"
        np.testing.assert_array_equal(_image(m_out), clearwater.enhance(frame, method))


def test_bag_smoothing_follows_the_stream_layer_with_header_stamps(tmp_path, camera_bag):
    frames = _frames(5)
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {TOPIC: frames})
    method = _stats_method()
    process_bag(src, dst, topics=[TOPIC], method=method, time_constant=0.2)
    stream = StreamEnhancer(method, time_constant=0.2)
    expected = [stream.process(f, 100 + i * 0.05) for i, f in enumerate(frames)]
    got = [_image(m) for _, _, m in _read(dst, "ros1")["/cam/image_enhanced"]]
    for g, e in zip(got, expected, strict=True):
        np.testing.assert_array_equal(g, e)


@pytest.mark.parametrize("kind", ["ros1", "ros2-mcap"])
def test_bag_compressed_png_topic_gives_compressed_enhanced_topic(tmp_path, kind, camera_bag):
    frames = _frames(2)
    src = tmp_path / _name(kind)
    camera_bag(src, kind, {TOPIC + "/compressed": frames})
    dst = tmp_path / ("out.bag" if kind == "ros1" else "out_bag")
    method = _stats_method()
    summary = process_bag(src, dst, topics=[TOPIC + "/compressed"], method=method, smoothing=False)
    assert [t.out_topic for t in summary.topics] == ["/cam/image_enhanced/compressed"]
    outs = _read(dst, kind)["/cam/image_enhanced/compressed"]
    assert len(outs) == 2
    for (_, _, m), frame in zip(outs, frames, strict=True):
        assert "png" in m.format
        rgb = cv2.imdecode(np.asarray(m.data), cv2.IMREAD_COLOR)[:, :, ::-1]
        np.testing.assert_array_equal(rgb, clearwater.enhance(frame, method))


def test_bag_refuses_an_existing_output(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(1)})
    dst.write_bytes(b"keep me")
    with pytest.raises(FileExistsError, match="out.bag"):
        process_bag(src, dst, topics=[TOPIC], method="identity")
    assert dst.read_bytes() == b"keep me"


def test_bag_corrupt_input_raises_and_leaves_no_output(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(6, h=120, w=160)})
    data = src.read_bytes()
    src.write_bytes(data[: len(data) // 2])  # truncated mid-recording
    with pytest.raises(BagError, match="in.bag"):
        process_bag(src, dst, topics=[TOPIC], method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def test_bag_garbage_input_raises_bag_error(tmp_path):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    src.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 4)
    with pytest.raises(BagError, match="in.bag"):
        process_bag(src, dst, topics=[TOPIC], method="identity")
    assert not dst.exists()


def test_bag_missing_topic_lists_the_image_topics(tmp_path, camera_bag):
    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(1)})
    with pytest.raises(BagError, match=r"/cam/image_raw"):
        process_bag(src, tmp_path / "out.bag", topics=["/nope/image_raw"], method="identity")
    with pytest.raises(BagError, match="std_msgs/msg/String"):
        process_bag(src, tmp_path / "out.bag", topics=["/note"], method="identity")
    assert not (tmp_path / "out.bag").exists()


def test_bag_unknown_method_parameter_fails_before_writing(tmp_path, camera_bag):
    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(1)})
    with pytest.raises(ValueError, match="no parameter 'bogus'"):
        process_bag(src, tmp_path / "out.bag", topics=[TOPIC], method="identity", params={"bogus": 1.0})
    assert not (tmp_path / "out.bag").exists()


def test_bag_ros1_output_is_read_by_debian_rosbag(tmp_path, camera_bag):
    probe = subprocess.run(["/usr/bin/python3", "-c", "import rosbag"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip("Debian's python3-rosbag is not installed")
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(3)})
    process_bag(src, dst, topics=[TOPIC], method="identity")
    script = (
        "import sys, rosbag\n"
        "b = rosbag.Bag(sys.argv[1])\n"
        "n = {}\n"
        "for topic, msg, t in b.read_messages():\n"
        "    n[topic] = n.get(topic, 0) + 1\n"
        "    if topic == '/cam/image_enhanced':\n"
        "        assert msg._type == 'sensor_msgs/Image' and msg.width == 48, msg._type\n"
        "print(sorted(n.items()))\n"
    )
    run = subprocess.run(["/usr/bin/python3", "-c", script, str(dst)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[('/cam/image_enhanced', 3), ('/cam/image_raw', 3), ('/note', 3)]"


CAMERAS = ("/rov/left/image_raw", "/rov/right/image_raw/compressed", "/rov/down/image_mono")


def _decoded(msg) -> np.ndarray:
    if hasattr(msg, "format"):
        return cv2.imdecode(np.asarray(msg.data), cv2.IMREAD_COLOR)[:, :, ::-1]
    return _image(msg)


def _camera_frames(n: int) -> dict[str, list[np.ndarray]]:
    """Three cameras at different brightness, so a shared smoothing state would show."""
    frames = _frames(n)
    return {
        topic: [np.clip(f.astype(int) * (k + 1) // 3 + 20 * k, 0, 255).astype(np.uint8) for f in frames]
        for k, topic in enumerate(CAMERAS)
    }


@pytest.mark.parametrize("kind", ["ros2-sqlite3", "ros2-mcap"])
def test_ros2_folder_named_dot_bag_is_read_as_ros2(tmp_path, kind, camera_bag):
    src = tmp_path / "run1.bag"  # what `ros2 bag record -o run1.bag` makes
    camera_bag(src, kind, {TOPIC: _frames(3)})
    dst = tmp_path / "run1_enhanced.bag"
    summary = process_bag(src, dst, method="identity")
    assert summary.kind == kind and summary.frames_enhanced == 3
    assert dst.is_dir() and (dst / "metadata.yaml").is_file()
    link = tmp_path / "out_link"
    link.symlink_to(dst, target_is_directory=True)
    got = _read(link, kind)
    assert set(got) == {TOPIC, "/note", "/cam/image_enhanced"} and len(got["/cam/image_enhanced"]) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out_link", "run1.bag", "run1_enhanced.bag"]


@pytest.mark.parametrize("kind", KINDS)
def test_three_cameras_without_topics_each_smoothed_on_its_own(tmp_path, kind, camera_bag):
    streams = _camera_frames(4)
    src, dst = tmp_path / _name(kind), tmp_path / ("out.bag" if kind == "ros1" else "out_bag")
    camera_bag(src, kind, streams)
    method = _stats_method()
    summary = process_bag(src, dst, method=method, time_constant=0.5)
    expected_names = {
        "/rov/left/image_raw": "/rov/left/image_enhanced",
        "/rov/right/image_raw/compressed": "/rov/right/image_enhanced/compressed",
        "/rov/down/image_mono": "/rov/down/image_mono_enhanced",
    }
    assert {t.topic: t.out_topic for t in summary.topics} == expected_names
    assert summary.frames_enhanced == 12 and summary.messages_copied == 16
    got = _read(dst, kind)
    assert set(got) == set(CAMERAS) | set(expected_names.values()) | {"/note"}
    for k, topic in enumerate(CAMERAS):
        stream = StreamEnhancer(method, time_constant=0.5)  # one state per camera
        expected = [stream.process(f, 100 + i * 0.05 + k * 0.001) for i, f in enumerate(streams[topic])]
        outs = [_decoded(m) for _, _, m in got[expected_names[topic]]]
        for g, e in zip(outs, expected, strict=True):
            np.testing.assert_array_equal(g, e)


def test_repeated_topics_enhance_only_those(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", _camera_frames(2))
    summary = process_bag(src, dst, topics=[CAMERAS[2], CAMERAS[0]], method="identity")
    assert [(t.topic, t.out_topic) for t in summary.topics] == [
        (CAMERAS[2], "/rov/down/image_mono_enhanced"),
        (CAMERAS[0], "/rov/left/image_enhanced"),
    ]
    assert set(_read(dst, "ros1")) == set(CAMERAS) | {
        "/note",
        "/rov/down/image_mono_enhanced",
        "/rov/left/image_enhanced",
    }


def test_two_inputs_for_one_output_are_refused_before_writing(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {"/cam/image_raw": _frames(1), "/cam/image": _frames(1)})
    with pytest.raises(BagError, match=r"'/cam/image'.*'/cam/image_raw'.*'/cam/image_enhanced'"):
        process_bag(src, dst, method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def test_an_output_topic_already_in_the_bag_is_refused(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {"/cam/image_raw": _frames(1), "/cam/image_enhanced": _frames(1)})
    with pytest.raises(BagError, match=r"'/cam/image_enhanced' for '/cam/image_raw' is already in bag"):
        process_bag(src, dst, topics=["/cam/image_raw"], method="identity")
    with pytest.raises(BagError, match="already in bag"):  # without topics: the same collision
        process_bag(src, dst, method="identity")
    with pytest.raises(BagError, match="out_topic '/x' names one output topic"):
        process_bag(src, dst, topics=["/cam/image_raw", "/cam/image_enhanced"], out_topic="/x", method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def test_bag_topics_lists_the_mapping_without_writing(tmp_path, camera_bag):
    from clearwater.io.bag import bag_topics

    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", _camera_frames(1))
    assert bag_topics(src) == {
        "/rov/down/image_mono": "/rov/down/image_mono_enhanced",
        "/rov/left/image_raw": "/rov/left/image_enhanced",
        "/rov/right/image_raw/compressed": "/rov/right/image_enhanced/compressed",
    }
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def test_a_missing_output_folder_is_a_bag_error_naming_it(tmp_path, camera_bag):
    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(1)})
    with pytest.raises(BagError, match=r"output folder .*nowhere does not exist"):
        process_bag(src, tmp_path / "nowhere" / "out.bag", method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def _dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def test_stale_partials_of_dead_runs_are_removed_and_live_ones_kept(tmp_path, camera_bag):
    from clearwater.io.bag import remove_stale_partials

    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", {TOPIC: _frames(2)})
    dead = tmp_path / f".out.bag.partial-{_dead_pid()}"
    process_bag(src, tmp_path / "scratch.bag", method="identity")
    dead.mkdir()
    (tmp_path / "scratch.bag").rename(dead / "out.bag")  # what a SIGKILL mid-write leaves
    live = tmp_path / f".out.bag.partial-{os.getppid()}"
    (live / "out.bag").mkdir(parents=True)
    foreign = tmp_path / f".other.partial-{_dead_pid()}"
    (foreign / "not-ours.txt").parent.mkdir()
    (foreign / "not-ours.txt").write_text("x")
    assert remove_stale_partials(dst) == [dead]
    assert not dead.exists() and live.is_dir() and foreign.is_dir()
    assert remove_stale_partials(dst) == []


def test_a_corrupt_ros2_sqlite_bag_is_a_bag_error_naming_it(tmp_path, camera_bag):
    src, dst = tmp_path / "in_bag", tmp_path / "out_bag"
    camera_bag(src, "ros2-sqlite3", {TOPIC: _frames(20, h=120, w=160)})
    db = next(src.glob("*.db3"))
    data = bytearray(db.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4000] = bytes(b ^ 0xFF for b in data[middle : middle + 4000])  # a damaged sector
    db.write_bytes(bytes(data))
    with pytest.raises(BagError, match="in_bag"):
        process_bag(src, dst, method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in_bag"]
