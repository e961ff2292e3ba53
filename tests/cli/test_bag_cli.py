"""`clearwater bag`: runs once on a small bag; options and errors."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore
from typer.testing import CliRunner

from clearwater.cli import app

TS = get_typestore(Stores.ROS1_NOETIC)


def _bag(path, n: int = 3) -> None:
    T = TS.types
    with Writer(path) as w:
        conn = w.add_connection("/rov/cam/image_raw", "sensor_msgs/msg/Image", typestore=TS)
        for i in range(n):
            img = np.full((8, 10, 3), 40 + 30 * i, np.uint8)
            hdr = T["std_msgs/msg/Header"](
                seq=i, stamp=T["builtin_interfaces/msg/Time"](sec=i, nanosec=0), frame_id="c"
            )
            msg = T["sensor_msgs/msg/Image"](
                header=hdr, height=8, width=10, encoding="rgb8", is_bigendian=0, step=30, data=img.reshape(-1)
            )
            w.write(conn, (i + 1) * 10**9, TS.serialize_ros1(msg, "sensor_msgs/msg/Image"))


def _topics(path) -> dict[str, int]:
    with AnyReader([path], default_typestore=TS) as r:
        return {c.topic: c.msgcount for c in r.connections}


def test_bag_cli_adds_the_enhanced_topic(tmp_path):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    _bag(src)
    res = CliRunner().invoke(app, ["bag", str(src), str(dst), "--topic", "/rov/cam/image_raw", "--method", "identity"])
    assert res.exit_code == 0, res.output
    assert _topics(dst) == {"/rov/cam/image_raw": 3, "/rov/cam/image_enhanced": 3}
    assert "3 frames on /rov/cam/image_enhanced" in res.output


def test_bag_cli_out_topic_and_set_are_passed_on(tmp_path):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    _bag(src)
    res = CliRunner().invoke(
        app,
        [
            "bag",
            str(src),
            str(dst),
            "--topic",
            "/rov/cam/image_raw",
            "--out-topic",
            "/x/enh",
            "--method",
            "identity",
            "--set",
            "bogus=1",
        ],
    )
    assert res.exit_code == 2
    assert "bogus" in res.output and not dst.exists()
    res = CliRunner().invoke(
        app,
        ["bag", str(src), str(dst), "--topic", "/rov/cam/image_raw", "--out-topic", "/x/enh", "--method", "identity"],
    )
    assert res.exit_code == 0, res.output
    assert _topics(dst)["/x/enh"] == 3


def test_bag_cli_refuses_existing_output_and_names_bad_input(tmp_path):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    _bag(src)
    dst.write_bytes(b"x")
    res = CliRunner().invoke(app, ["bag", str(src), str(dst), "--topic", "/rov/cam/image_raw", "--method", "identity"])
    assert res.exit_code == 2 and "exists" in res.output
    res = CliRunner().invoke(
        app, ["bag", str(tmp_path / "missing.bag"), str(tmp_path / "o2.bag"), "--topic", "/a", "--method", "identity"]
    )
    assert res.exit_code == 2 and "missing.bag" in res.output
    res = CliRunner().invoke(app, ["bag", str(src), str(tmp_path / "o3.bag"), "--topic", "/a", "--method", "nope"])
    assert res.exit_code == 2 and "unknown method 'nope'" in res.output


CAMS = ("/rov/left/image_raw", "/rov/right/image_raw", "/rov/down/image_raw")


def _streams(topics=CAMS, n: int = 2, size=(8, 10)) -> dict[str, list[np.ndarray]]:
    """Flat frames of a different level per camera and per frame."""
    h, w = size
    return {
        t: [np.full((h, w, 3), (30 + 40 * k + 10 * i) % 256, np.uint8) for i in range(n)] for k, t in enumerate(topics)
    }


def test_bag_cli_without_topic_enhances_every_camera_and_prints_the_mapping(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", _streams())
    res = CliRunner().invoke(app, ["bag", str(src), str(dst), "--method", "identity"])
    assert res.exit_code == 0, res.output
    for cam in CAMS:
        enhanced = cam.replace("image_raw", "image_enhanced")
        assert f"{cam} -> {enhanced}" in res.output
        assert f"2 frames on {enhanced}" in res.output
    assert _topics(dst) == {
        "/note": 2,
        **{c: 2 for c in CAMS},
        **{c.replace("image_raw", "image_enhanced"): 2 for c in CAMS},
    }


def test_bag_cli_topic_is_repeatable(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", _streams())
    res = CliRunner().invoke(
        app, ["bag", str(src), str(dst), "--topic", CAMS[0], "--topic", CAMS[2], "--method", "identity"]
    )
    assert res.exit_code == 0, res.output
    assert set(_topics(dst)) == set(CAMS) | {"/note", "/rov/left/image_enhanced", "/rov/down/image_enhanced"}


def test_bag_cli_refuses_two_inputs_for_one_output_in_one_line(tmp_path, camera_bag):
    src, dst = tmp_path / "in.bag", tmp_path / "out.bag"
    camera_bag(src, "ros1", _streams(("/cam/image_raw", "/cam/image")))
    res = CliRunner().invoke(app, ["bag", str(src), str(dst), "--method", "identity"])
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == [
        f"error: topics '/cam/image' and '/cam/image_raw' of {src} would both be written to '/cam/image_enhanced'; "
        "choose the topics with --topic and name the output with --out-topic"
    ]
    assert not dst.exists()


def test_bag_cli_error_draws_no_progress_bar(tmp_path):
    res = CliRunner().invoke(
        app, ["bag", str(tmp_path / "missing.bag"), str(tmp_path / "o.bag"), "--method", "identity"]
    )
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == [f"error: input bag {tmp_path / 'missing.bag'} does not exist"]


def test_bag_cli_missing_output_folder_is_one_line(tmp_path):
    src = tmp_path / "in.bag"
    _bag(src)
    out = tmp_path / "no" / "such" / "out.bag"
    res = CliRunner().invoke(app, ["bag", str(src), str(out), "--method", "identity"])
    assert res.exit_code == 2 and isinstance(res.exception, SystemExit)
    lines = res.output.strip().splitlines()
    assert lines[-1] == f"error: output folder {out.parent} does not exist (for {out})"
    assert "Traceback" not in res.output and len(lines) == 2  # the mapping line, then the error


def _cli(*args, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "clearwater", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw
    )


@pytest.fixture
def small_disk(tmp_path):
    """A 3 MiB tmpfs (needs root and mount); skips where it cannot be mounted."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command")
    run = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(mnt)], capture_output=True, text=True)
    if run.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {run.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], check=True)


@pytest.mark.parametrize(
    "kind, reason",
    [
        ("ros1", "No space left on device"),
        ("ros2-sqlite3", "database or disk is full"),
        ("ros2-mcap", "No space left on device"),
    ],
)
def test_bag_cli_full_disk_is_one_line_and_leaves_nothing(tmp_path, small_disk, kind, reason, camera_bag):
    src = tmp_path / "in.bag"  # a ROS 2 folder named *.bag, too
    camera_bag(src, kind, _streams(("/cam/image_raw",), n=40, size=(120, 160)))  # 2.3 MB in, 4.6 MB out
    proc = _cli("bag", str(src), str(small_disk / "out.bag"), "--method", "identity")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == f"error: cannot write the output bag {small_disk / 'out.bag'}: {reason}"
    assert list(small_disk.iterdir()) == []


def _wait_for_partial(folder: Path, proc: subprocess.Popen, timeout: float = 60.0) -> Path:
    """The staging folder of ``proc`` once its bag holds data (the enhancing loop has begun)."""
    deadline = time.monotonic() + timeout
    partial = folder / f".out.bag.partial-{proc.pid}"
    while time.monotonic() < deadline and proc.poll() is None:
        bag = partial / "out.bag"
        try:
            if bag.stat().st_size > 1_000_000:
                return partial
        except FileNotFoundError:
            pass
        time.sleep(0.005)
    raise AssertionError(
        f"no partial output appeared (exit {proc.poll()}): {proc.stderr.read() if proc.poll() is not None else ''}"
    )


def test_bag_cli_sigterm_removes_the_partial_output(tmp_path, camera_bag):
    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", _streams(("/cam/image_raw",), n=150, size=(240, 320)))
    proc = _cli("bag", str(src), str(tmp_path / "out.bag"), "--method", "gray-world", cwd=tmp_path)
    partial = _wait_for_partial(tmp_path, proc)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == f"error: interrupted; nothing was written to {tmp_path / 'out.bag'}"
    assert "Traceback" not in err
    assert not partial.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["in.bag"]


def test_bag_cli_next_run_removes_the_partial_a_kill_left(tmp_path, camera_bag):
    src = tmp_path / "in.bag"
    camera_bag(src, "ros1", _streams(("/cam/image_raw",), n=150, size=(240, 320)))
    proc = _cli("bag", str(src), str(tmp_path / "out.bag"), "--method", "gray-world", cwd=tmp_path)
    partial = _wait_for_partial(tmp_path, proc)
    proc.kill()  # SIGKILL: nothing can clean up
    proc.communicate(timeout=60)
    assert partial.is_dir()
    res = CliRunner().invoke(app, ["bag", str(src), str(tmp_path / "out.bag"), "--method", "identity"])
    assert res.exit_code == 0, res.output
    assert f"removed {partial}, left by a run that was killed" in res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.bag", "out.bag"]
