"""Cluster benchmark: clearwater on Dask against the single-machine run.

Run: .venv/bin/python benchmarks/bench_cluster.py [--images 200] [--size 1920x1080]
     [--overhead-tasks 400] [--video-seconds 300] [--skip-video]

Prints, each with its target:
1. Equality: every image written by a LocalCluster of 2 workers has the same bytes as
   the local `clearwater enhance` output (`rajesh2019`).
2. SIGKILL: `dask scheduler` and two `dask worker` processes on 127.0.0.1; one is
   killed mid-run; the run must end with exit 0 and every output equal to the local one.
3. Scaling: the images (default 200 of 1920x1080, from the sample video's frames) with
   `rajesh2019` on 2 worker processes against 1 (target >= 1.7x); the clusters are
   started and warmed up (JIT, caches) before the clock starts.
4. Scheduling overhead: `identity` on tiny images, one worker, against the same
   per-file function called in a loop (target <= 5 ms a task).
5. Video: a 1080p video of `--video-seconds` made from the sample (looped, scaled),
   `clearwater video` in one process against 2 workers (target >= 1.7x), with the
   frames' PSNR between the two outputs (target >= 40 dB) and the peak memory of a worker.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT.parent / "shared" / "datasets" / "video" / "degraded_video.mp4"
DASK = Path(sys.executable).with_name("dask")
CLI = [sys.executable, "-m", "clearwater"]


def _peak_rss_mib() -> float:
    """This process's peak resident memory since it started (VmHWM; ``ru_maxrss`` would
    carry the parent's peak over a fork and exec)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def _sample_frames(n: int, size: tuple[int, int]) -> list[np.ndarray]:
    import cv2

    from clearwater.io.video import VideoFrame, VideoReader

    frames = []
    with VideoReader(SAMPLE, audio=False) as reader:
        for item in reader:
            if isinstance(item, VideoFrame):
                frames.append(cv2.resize(item.rgb, size, interpolation=cv2.INTER_CUBIC))
                if len(frames) == n:
                    break
    return frames


def _make_images(folder: Path, n: int, size: tuple[int, int]) -> None:
    from clearwater.io.image import write_image

    frames = _sample_frames(min(n, 200), size)
    for i in range(n):
        write_image(folder / f"frame{i:04d}.jpg", frames[i % len(frames)])


def _tree(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def _cluster(n: int):
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.CRITICAL
    )
    return cluster, Client(cluster)


def _warm(client, method: str) -> None:
    from clearwater.cluster.tasks import _task

    def one(_):
        import clearwater

        clearwater.enhance(np.full((64, 64, 3), 90, np.uint8), method=method)

    client.gather([client.submit(_task, one, i, (), {}, 1, pure=False) for i in range(8)])


def bench_equality_and_scaling(tmp: Path, n: int, size: tuple[int, int]) -> None:
    from clearwater.cluster import enhance_files

    src = tmp / "images"
    _make_images(src, n, size)
    t0 = time.perf_counter()
    subprocess.run(
        CLI + ["enhance", str(src), "-o", str(tmp / "local"), "--method", "rajesh2019"], check=True, capture_output=True
    )
    print(
        f"local `clearwater enhance` (2 threads): {n} images {size[0]}x{size[1]} in {time.perf_counter() - t0:.1f} s "
        "(process start and JIT included)"
    )
    local = _tree(tmp / "local")
    walls = {}
    for workers in (1, 2):
        cluster, client = _cluster(workers)
        try:
            _warm(client, "rajesh2019")
            t0 = time.perf_counter()
            summary = enhance_files(client, [src], tmp / f"cluster{workers}", method="rajesh2019")
            walls[workers] = time.perf_counter() - t0
            rss = client.run(_peak_rss_mib)
        finally:
            client.close()
            cluster.close()
        same = sum(local.get(k) == v for k, v in _tree(tmp / f"cluster{workers}").items())
        print(
            f"{workers} worker(s): {len(summary.written)} written, {len(summary.failures)} failed, "
            f"{walls[workers]:.1f} s ({walls[workers] / n * 1000:.0f} ms an image); same bytes as local: {same} of {n}"
            f" (target {n}); peak RSS a worker {max(rss.values()):.0f} MiB"
        )
    print(f"scaling, 2 workers over 1: {walls[1] / walls[2]:.2f}x (target >= 1.7x)")


def bench_overhead(tmp: Path, n: int) -> None:
    from clearwater.cli.enhance import Job, Settings, _process_task
    from clearwater.cluster import enhance_files
    from clearwater.io.image import write_image

    src = tmp / "tiny"
    for i in range(n):
        write_image(src / f"t{i:04d}.png", np.full((8, 8, 3), i % 256, np.uint8))
    t0, c0 = time.perf_counter(), time.process_time()
    cfg = Settings("identity", {}, 100_000_000, False, 2**40, "")
    for p in sorted(src.iterdir()):
        _process_task(Job(p, tmp / "tiny_local" / p.name), cfg)
    serial, serial_cpu = time.perf_counter() - t0, time.process_time() - c0
    cluster, client = _cluster(1)  # the scheduler runs in this process, the worker in its own

    def worker_cpu() -> float:
        return sum(client.run(lambda: time.process_time()).values())

    try:
        _warm(client, "identity")
        t0, c0, w0 = time.perf_counter(), time.process_time(), worker_cpu()
        enhance_files(client, [src], tmp / "tiny_cluster", method="identity")
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0 + worker_cpu() - w0
    finally:
        client.close()
        cluster.close()
    print(
        f"scheduling overhead, identity, {n} tasks on 1 worker: {wall:.2f} s against {serial:.2f} s in a loop: "
        f"{(wall - serial) / n * 1000:.2f} ms a task of wall time (target <= 5 ms); CPU time (client, scheduler and "
        f"worker) {(cpu - serial_cpu) / n * 1000:.2f} ms a task beyond the loop's; load average "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )


def bench_sigkill(tmp: Path) -> None:
    src = tmp / "images"
    info = tmp / "scheduler.json"
    procs = [
        subprocess.Popen(
            [
                str(DASK),
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(info),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        while not info.exists():
            time.sleep(0.1)
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        str(DASK),
                        "worker",
                        "--scheduler-file",
                        str(info),
                        "--nthreads",
                        "1",
                        "--no-nanny",
                        "--host",
                        "127.0.0.1",
                        "--no-dashboard",
                    ],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        address = json.loads(info.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=120)
        out = tmp / "killed"
        run = subprocess.Popen(
            CLI + ["enhance", str(src), "-o", str(out), "--method", "rajesh2019", "--scheduler", address],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        n = len(list(src.iterdir()))
        while len(list(out.glob("frame*"))) < max(2, n // 5) and run.poll() is None:
            time.sleep(0.02)
        at_kill = len(list(out.glob("frame*")))
        procs[1].send_signal(signal.SIGKILL)
        text, _ = run.communicate()
    finally:
        for p in procs:
            p.kill()
            p.wait()
    local = _tree(tmp / "local")
    same = sum(local.get(k) == v for k, v in _tree(out).items())
    print(
        f"SIGKILL of a worker after {at_kill} of {n} outputs: exit {run.returncode} (target 0), "
        f"{same} of {n} outputs equal to the local run (target {n}); summary: {text.strip().splitlines()[-1]}"
    )


def _make_video(path: Path, seconds: float) -> None:
    import av
    import cv2

    from clearwater.io.video import VideoFrame, VideoReader

    src = av.open(str(SAMPLE))
    rate = src.streams.video[0].average_rate
    src.close()
    frames = [
        cv2.resize(f.rgb, (1920, 1080), interpolation=cv2.INTER_LINEAR)
        for f in VideoReader(SAMPLE, audio=False)
        if isinstance(f, VideoFrame)
    ]
    total = int(round(seconds * float(rate)))
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=rate)
        vs.width, vs.height, vs.pix_fmt = 1920, 1080, "yuv420p"
        vs.codec_context.options = {"preset": "ultrafast", "crf": "18"}
        vs.codec_context.gop_size = 2 * int(round(float(rate)))  # a keyframe every 2 s, as the sample and most cameras
        for i in range(total):
            k = i % (2 * len(frames) - 2)  # forth and back, so the loop has no jump
            frame = av.VideoFrame.from_ndarray(
                frames[k if k < len(frames) else 2 * len(frames) - 2 - k], format="rgb24"
            )
            frame.pts, frame.time_base = i, Fraction(1) / rate
            out.mux(vs.encode(frame))
        out.mux(vs.encode(None))


def bench_video(tmp: Path, seconds: float) -> None:
    from clearwater.cluster.video import enhance_video_on_cluster
    from clearwater.io.video import VideoReader
    from clearwater.metrics import psnr as metrics_psnr

    video = tmp / "long.mp4"
    _make_video(video, seconds)
    t0 = time.perf_counter()
    subprocess.run(CLI + ["video", str(video), "-o", str(tmp / "local.mp4")], check=True, capture_output=True)
    local = time.perf_counter() - t0
    cluster, client = _cluster(2)
    try:
        _warm(client, "clearwater")
        t0 = time.perf_counter()
        result = enhance_video_on_cluster(client, video, tmp / "cluster.mp4")
        wall = time.perf_counter() - t0
        rss = client.run(_peak_rss_mib)
    finally:
        client.close()
        cluster.close()
    # the codec noise itself: both outputs against the local run encoded losslessly (crf 0)
    subprocess.run(
        CLI + ["video", str(video), "-o", str(tmp / "lossless.mp4"), "--crf", "0"], check=True, capture_output=True
    )
    psnr = {"cluster": [], "local": [], "noise_cluster": []}
    with (
        VideoReader(tmp / "local.mp4", audio=False) as a,
        VideoReader(tmp / "cluster.mp4", audio=False) as b,
        VideoReader(tmp / "lossless.mp4", audio=False) as c,
    ):
        for x, y, z in zip(a, b, c, strict=True):
            psnr["cluster"].append(metrics_psnr(x.rgb, y.rgb))
            psnr["local"].append(metrics_psnr(x.rgb, z.rgb))
            psnr["noise_cluster"].append(metrics_psnr(y.rgb, z.rgb))
    q = {k: (min(v), float(np.median(v))) for k, v in psnr.items()}
    print(
        f"video 1080p, {seconds:.0f} s ({result.frames} frames, {len(psnr['local'])} compared): `clearwater video` "
        f"{local:.1f} s (process start included), 2 workers {wall:.1f} s: {local / wall:.2f}x (target >= 1.7x); "
        f"peak RSS a worker {max(rss.values()):.0f} MiB"
    )
    print(
        f"  cluster output against the local output: worst frame {q['cluster'][0]:.1f} dB, median {q['cluster'][1]:.1f}"
        f" (target >= 40); codec noise, against the same frames encoded losslessly: local output worst "
        f"{q['local'][0]:.1f} / median {q['local'][1]:.1f} dB, cluster output worst "
        f"{q['noise_cluster'][0]:.1f} / median "
        f"{q['noise_cluster'][1]:.1f} dB"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=200)
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--overhead-tasks", type=int, default=400)
    ap.add_argument("--video-seconds", type=float, default=300.0)
    ap.add_argument("--skip-video", action="store_true")
    ap.add_argument("--only-video", action="store_true")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.lower().split("x"))
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        if not args.only_video:
            bench_equality_and_scaling(tmp, args.images, (w, h))
            bench_sigkill(tmp)
            bench_overhead(tmp, args.overhead_tasks)
        if not args.skip_video:
            bench_video(tmp, args.video_seconds)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
