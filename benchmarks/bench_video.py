"""Video benchmark: speed of `clearwater video`, flicker with and without smoothing, live latency.

Run: .venv/bin/python benchmarks/bench_video.py [--video PATH] [--methods clearwater,rajesh2019]
     [--live-seconds 8] [--skip-speed] [--skip-flicker] [--skip-live]

Prints:
1. `clearwater video` (the same code path, decode and encode included) with the
   default method on the 720p sample: frames per second and x real time (target >= 2).
2. The flicker (levels 0..255, see clearwater.stream.flicker) with smoothing on and
   off for each method, and their ratio (target <= 0.5).
3. The live path fed by the sample at its own rate (720p, 29.97 fps): median and
   95th-percentile latency, processing time, and latency beyond processing (target
   <= one frame, 33.4 ms).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT.parent / "shared" / "datasets" / "video" / "degraded_video.mp4"


def bench_speed(video: Path, method: str) -> None:
    import os

    import clearwater
    from clearwater.stream.transcode import enhance_video

    warm = clearwater.enhance(np.zeros((64, 64, 3), np.uint8) + 80, method=method)  # JIT compile outside the timing
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.mp4"
        cpu = time.process_time()
        r = enhance_video(video, out, method=method)
        cpu = time.process_time() - cpu
        size = out.stat().st_size
    cores = len(os.sched_getaffinity(0))
    load = os.getloadavg()[0]
    print(
        f"video  {method:>12}: {r.frames} frames, {r.duration:.2f} s of video in {r.seconds:.2f} s: "
        f"{r.frames / r.seconds:.1f} fps, {r.speed:.2f}x real time (target >= 2), audio {r.audio}, "
        f"{size / 1e6:.1f} MB, flicker {r.flicker:.3f}"
    )
    print(
        f"video  {method:>12}: CPU {cpu / r.frames * 1e3:.1f} ms a frame over all threads; on {cores} idle cores "
        f"that bounds the speed at {cores * r.frames / cpu * r.duration / r.frames:.2f}x real time "
        f"(load average during the run: {load:.1f})"
    )
    del warm


def flicker_of(video: Path, method: str, smoothing: bool, time_constant: float) -> tuple[float, int]:
    from clearwater.io.video import VideoFrame, VideoReader
    from clearwater.stream import StreamEnhancer
    from clearwater.stream.flicker import FlickerMeter
    from clearwater.stream.transcode import DEFAULT_FLICKER_STEP

    enhancer = StreamEnhancer(method, smoothing=smoothing, time_constant=time_constant)
    meter = FlickerMeter(step=DEFAULT_FLICKER_STEP)
    with VideoReader(video, audio=False) as reader:
        enhancer.fps = float(reader.info.fps)
        for item in reader:
            if isinstance(item, VideoFrame):
                meter.update(item.rgb, enhancer.process(item.rgb, item.time))
    return meter.value, enhancer.scene_cuts


def bench_flicker(video: Path, methods: list[str], time_constant: float) -> None:
    for method in methods:
        on, cuts = flicker_of(video, method, True, time_constant)
        off, _ = flicker_of(video, method, False, time_constant)
        verdict = "ok" if on <= 0.5 * off else "NOT halved"
        print(
            f"flicker {method:>12}: smoothing on {on:.3f}, off {off:.3f}, ratio {on / off:.3f} "
            f"(target <= 0.5: {verdict}; tau {time_constant} s, {cuts} scene cuts)"
        )


def bench_live(video: Path, method: str, seconds: float) -> None:
    import clearwater
    from clearwater.stream.live import LiveEnhancer

    clearwater.enhance(np.zeros((64, 64, 3), np.uint8) + 80, method=method)  # JIT compile first
    live = LiveEnhancer(str(video), method=method, loop=True).start()
    deadline = time.monotonic() + 30
    while live.published < 10 and time.monotonic() < deadline:  # warm-up: first frames at full size
        time.sleep(0.1)
    live.clear_timings()
    dropped0, captured0, published0 = live.input.dropped, live.captured, live.published
    time.sleep(seconds)
    lat, proc = live.timings()
    stats = live.stats()
    live.stop()
    waits = sorted(a - b for a, b in zip(lat, proc, strict=True))
    q = lambda xs, p: sorted(xs)[min(len(xs) - 1, int(p * len(xs)))] * 1e3  # noqa: E731
    frame_ms = 1e3 / 29.97
    print(
        f"live   {method:>12}: {stats['size'][0]}x{stats['size'][1]}, input {stats['input_fps']:.1f} fps, "
        f"output {stats['output_fps']:.1f} fps, {live.captured - captured0} in / {live.published - published0} out / "
        f"{live.input.dropped - dropped0} dropped in {seconds:.0f} s"
    )
    print(
        f"live   {method:>12}: latency median {statistics.median(lat) * 1e3:.1f} ms (p95 {q(lat, 0.95):.1f}), "
        f"processing median {statistics.median(proc) * 1e3:.1f} ms, beyond processing median "
        f"{statistics.median(waits) * 1e3:.2f} ms (p95 {q(waits, 0.95):.2f}, max {waits[-1] * 1e3:.2f}; "
        f"target <= one frame = {frame_ms:.1f} ms)"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--video", type=Path, default=SAMPLE)
    ap.add_argument("--methods", default="clearwater,rajesh2019", help="methods for the flicker figures")
    ap.add_argument("--time-constant", type=float, default=1.0)
    ap.add_argument("--live-seconds", type=float, default=8.0)
    ap.add_argument("--skip-speed", action="store_true")
    ap.add_argument("--skip-flicker", action="store_true")
    ap.add_argument("--skip-live", action="store_true")
    args = ap.parse_args(argv)
    if not args.video.is_file():
        print(f"sample video not found at {args.video}; pass --video PATH", file=sys.stderr)
        return 2
    from clearwater.api import DEFAULT_METHOD

    print(f"sample: {args.video} ({args.video.stat().st_size / 1e6:.1f} MB)")
    if not args.skip_speed:
        bench_speed(args.video, DEFAULT_METHOD)
    if not args.skip_flicker:
        bench_flicker(args.video, [m for m in args.methods.split(",") if m], args.time_constant)
    if not args.skip_live:
        bench_live(args.video, DEFAULT_METHOD, args.live_seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
