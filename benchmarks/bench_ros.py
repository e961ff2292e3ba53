"""Speed of the ROS 1 node and of `clearwater bag`. Prints figures; asserts nothing.

1. Round trip at 1920x1080 bgr8 over loopback: this process publishes a frame on
   ``/bench/image_raw`` and waits for it on ``/bench/image_enhanced``, one frame at a
   time. First through a node that only copies the message (the floor: rospy
   transport twice), then through ``clearwater-ros1`` with each method. The node's
   added time is the difference of the medians (target <= 15 ms for a cheap method).
   Beside it, each node process's CPU time per frame (``/proc``, Linux), which a
   shared machine disturbs less than the wall-clock figures.
2. ``process_bag`` (the work of ``clearwater bag``) on a ROS 1 bag of 1280x720 bgr8
   Image messages: frames per second end to end (read, decode, enhance, encode, write;
   target >= 25).

Needs Debian's rospy for part 1 (skipped otherwise). Usage::

    .venv/bin/python benchmarks/bench_ros.py [--frames 40] [--methods identity,gray-world,clearwater]
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VIDEO = Path(os.environ.get("CLEARWATER_SHARED", ROOT.parent / "shared")) / "datasets" / "video" / "degraded_video.mp4"


def test_frame(w: int, h: int) -> np.ndarray:
    """A real underwater frame (the shared video) resized to WxH, RGB; noise if absent."""
    import cv2

    cap = cv2.VideoCapture(str(VIDEO))
    ok, bgr = cap.read() if VIDEO.is_file() else (False, None)
    cap.release()
    if not ok:
        rng = np.random.default_rng(0)
        return rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    return np.ascontiguousarray(cv2.resize(bgr, (w, h), interpolation=cv2.INTER_AREA)[:, :, ::-1])


def available(methods: list[str]) -> list[str]:
    from clearwater.methods import get_method

    out = []
    for m in methods:
        try:
            get_method(m)
            out.append(m)
        except (ImportError, ValueError, AttributeError) as exc:
            print(f"  (method {m!r} not available: {type(exc).__name__}: {exc})")
    return out


# --- part 1: the node ------------------------------------------------------------------
COPY_NODE = """
import sys
sys.path.append('/usr/lib/python3/dist-packages')
from clearwater.ros._malloc import keep_large_buffers
keep_large_buffers()  # the same allocator settings as clearwater-ros1: a fair floor
import rospy
from sensor_msgs.msg import Image
rospy.init_node('copy', argv=sys.argv)
class Keep(Image):
    _has_header = False
pub = rospy.Publisher('image_enhanced', Keep, queue_size=1)
def cb(m):
    out = Keep(header=m.header, height=m.height, width=m.width, encoding=m.encoding,
               is_bigendian=m.is_bigendian, step=m.step, data=m.data)
    pub.publish(out)
rospy.Subscriber('image_raw', Image, cb, queue_size=1, buff_size=2**24)
rospy.spin()
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a process so far (Linux ``/proc``; None elsewhere)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGINT)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(5)


def bench_node(frames: int, methods: list[str], rounds: int = 2) -> None:
    import warnings

    from clearwater.ros._rospy import import_rospy

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rospy = import_rospy()
            from sensor_msgs.msg import Image
    except ImportError as exc:
        print(f"node round trip: skipped ({str(exc).splitlines()[0]})")
        return
    port = _free_port()
    home = tempfile.mkdtemp(prefix="bench_ros_")
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=home)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    master = subprocess.Popen(
        ["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    procs = [master]
    try:
        time.sleep(1.0)
        rospy.init_node("bench_driver", anonymous=True, disable_signals=True)
        rgb = test_frame(1920, 1080)
        bgr = np.ascontiguousarray(rgb[:, :, ::-1]).tobytes()
        got = threading.Event()
        arrived: list[float] = []

        def on_out(msg):
            arrived.append(time.perf_counter())
            got.set()

        def run(label: str, cmd: list[str]) -> tuple[float, float | None] | None:
            proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            procs.append(proc)
            pub = rospy.Publisher("/bench/image_raw", Image, queue_size=1)
            sub = rospy.Subscriber("/bench/image_enhanced", Image, on_out, queue_size=1, buff_size=2**24)
            deadline = time.monotonic() + 30
            while (pub.get_num_connections() == 0 or sub.get_num_connections() == 0) and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)  # let the node subscribe (it does only once someone listens)
            rtts = []
            cpu0 = None
            for i in range(frames + 3):
                if i == 3:  # after the warm-up: the node's CPU time from here on, per frame
                    cpu0 = _cpu_seconds(proc.pid)
                msg = Image(height=1080, width=1920, encoding="bgr8", is_bigendian=0, step=1920 * 3, data=bgr)
                msg.header.stamp = rospy.Time(1000 + i)
                got.clear()
                t0 = time.perf_counter()
                pub.publish(msg)
                if not got.wait(5.0):
                    continue
                if i >= 3:  # warm-up
                    rtts.append(arrived[-1] - t0)
            cpu1 = _cpu_seconds(proc.pid)
            sub.unregister()
            pub.unregister()
            _stop(proc)
            if len(rtts) < frames // 2:
                print(f"  {label:44s} too few frames came back ({len(rtts)}/{frames})")
                return None
            med = statistics.median(rtts) * 1000
            cpu = (cpu1 - cpu0) * 1000 / frames if cpu0 is not None and cpu1 is not None else None
            cpu_text = f"  node CPU {cpu:5.1f} ms/frame" if cpu is not None else ""
            print(
                f"  {label:44s} median {med:6.1f} ms  p90 {np.percentile(rtts, 90) * 1000:6.1f} ms{cpu_text}"
                f"  ({len(rtts)} frames)"
            )
            return med, cpu

        print(
            f"node round trip, 1920x1080 bgr8 over loopback, {frames} frames one at a time, "
            f"{rounds} rounds (best median kept: the machine is shared):"
        )
        configs = [("copy-only node (floor)", [sys.executable, "-c", COPY_NODE, "__ns:=/bench", "__name:=copy"])]
        configs += [
            (
                f"clearwater-ros1 _method:={m}",
                [
                    sys.executable,
                    "-m",
                    "clearwater.ros.ros1_node",
                    "__ns:=/bench",
                    "__name:=clearwater",
                    f"_method:={m}",
                ],
            )
            for m in methods
        ]
        best: dict[str, float] = {}
        best_cpu: dict[str, float] = {}
        for _ in range(rounds):
            for label, cmd in configs:  # interleaved, so load changes hit every configuration
                result = run(label, cmd)
                if result is not None:
                    med, cpu = result
                    best[label] = min(best.get(label, med), med)
                    if cpu is not None:
                        best_cpu[label] = min(best_cpu.get(label, cpu), cpu)
        base = best.get(configs[0][0])
        base_cpu = best_cpu.get(configs[0][0])
        print("the methods alone on the same frame (StreamEnhancer.process, in this process):")
        from clearwater.stream import StreamEnhancer

        for m in methods:
            enh = StreamEnhancer(m)
            times = []
            for i in range(12):
                t0 = time.perf_counter()
                enh.process(rgb, i / 30)
                times.append(time.perf_counter() - t0)
            print(f"  {m:44s} median {statistics.median(times[2:]) * 1000:6.1f} ms")
        print("summary (best median per configuration; node CPU: the least per frame of the rounds):")
        for label, _ in configs:
            if label in best:
                first = label == configs[0][0]
                added = f"  added by the node: {best[label] - base:6.1f} ms" if base is not None and not first else ""
                cpu = ""
                if label in best_cpu:
                    cpu = f"  node CPU {best_cpu[label]:5.1f} ms/frame"
                    if base_cpu is not None and not first:
                        cpu += f" ({best_cpu[label] - base_cpu:+5.1f})"
                print(f"  {label:44s} {best[label]:6.1f} ms{added}{cpu}")
    finally:
        for p in reversed(procs):
            _stop(p)


# --- part 2: bags ------------------------------------------------------------------------
def bench_bag(frames: int, methods: list[str]) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    from clearwater.io.bag import process_bag
    from clearwater.ros._malloc import keep_large_buffers

    keep_large_buffers()  # as `clearwater bag` does

    ts = get_typestore(Stores.ROS1_NOETIC)
    T = ts.types
    rgb = test_frame(1280, 720)
    data = np.ascontiguousarray(rgb[:, :, ::-1]).reshape(-1)
    with tempfile.TemporaryDirectory(prefix="bench_bag_") as tmp:
        src = Path(tmp) / "in.bag"
        with Writer(src) as w:
            conn = w.add_connection("/cam/image_raw", "sensor_msgs/msg/Image", typestore=ts)
            for i in range(frames):
                stamp = T["builtin_interfaces/msg/Time"](sec=i // 30, nanosec=(i % 30) * 33_333_333)
                hdr = T["std_msgs/msg/Header"](seq=i, stamp=stamp, frame_id="cam")
                msg = T["sensor_msgs/msg/Image"](
                    header=hdr, height=720, width=1280, encoding="bgr8", is_bigendian=0, step=3840, data=data
                )
                w.write(conn, (i + 1) * 33_333_333, ts.serialize_ros1(msg, "sensor_msgs/msg/Image"))
        print(f"clearwater bag (process_bag), ROS 1 bag of {frames} 1280x720 bgr8 Image messages:")
        for m in methods:
            dst = Path(tmp) / f"out_{m}.bag"
            t0 = time.perf_counter()
            summary = process_bag(src, dst, topics=["/cam/image_raw"], method=m)
            dt = time.perf_counter() - t0
            print(f"  --method {m:24s} {summary.frames_enhanced / dt:6.1f} frames/s  ({dt:.2f} s)")
            dst.unlink()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--methods", default="identity,gray-world,clearwater")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--skip-node", action="store_true")
    args = ap.parse_args()
    methods = available(args.methods.split(","))
    if not args.skip_node:
        bench_node(args.frames, methods, args.rounds)
    bench_bag(max(args.frames, 30), methods)


if __name__ == "__main__":
    main()
