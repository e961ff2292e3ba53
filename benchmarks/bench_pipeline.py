"""Speed and memory of the thesis pipeline against a careful OpenCV + numpy DCP.

Targets (on a 2-core machine, 2 threads):
  rajesh2019 1920x1080 <= 15 ms median; 3840x2160 <= 50 ms; >= 20x faster than the
  baseline DCP below at 1080p, timed in the same run; peak memory added per 4K frame
  <= 150 MiB (measured as the peak-RSS growth of a fresh subprocess).

The baseline is the straightforward careful dehazer: dark channel by ``cv2.erode``,
atmospheric light by ``np.argpartition``, a float32 box-filter guided filter at full
resolution (radius 60, eps 1e-4), recovery in float32.

The speed-up compares the two timed in alternation, six rounds (--frames 30) of: three
baseline frames, then twelve rajesh2019 frames, the first frame of the baseline's and
the first two of rajesh2019's not counted (the medians of the rest), so that a change
in the shared machine's speed during the run weighs on both alike (timed one after the
other, a burst of load during either moved the ratio by a quarter). The frames not
counted start from the caches the other method left (measured: rajesh2019 12.1 and
10.7 ms against 10.2-10.5 for the next ones); a robot that runs one method alone
never pays that, so they are left out as the warm-up frames are.

The rajesh2019 figures time one image as ``clearwater.enhance`` does (``Method.run``: the
estimate's grid work beside the first pass); a row below gives a stream's path at 1080p
(``estimate`` then ``render``, as the video and ROS tools call them).

With 2 or more threads it also reports the throughput with that many frames in flight
(one thread per frame, kernels single-threaded: wall time / frames, and the latency of
one frame meanwhile); the target's figure stays the median latency of one frame.

Usage:  .venv/bin/python benchmarks/bench_pipeline.py [--threads 2] [--frames 30] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import cv2
import numpy as np

from clearwater._threads import set_threads
from clearwater._timing import synthetic_frame, time_method, time_method_in_flight
from clearwater.methods import get_method

TARGET_1080P_MS = 15.0
TARGET_4K_MS = 50.0
TARGET_RATIO = 20.0
TARGET_4K_MIB = 150.0


def baseline_dcp(
    rgb: np.ndarray, *, patch: int = 15, omega: float = 0.95, t0: float = 0.1, radius: int = 60, eps: float = 1e-4
) -> np.ndarray:
    """He et al.'s DCP written carefully with OpenCV and numpy, at full resolution."""
    img = rgb.astype(np.float32) * np.float32(1.0 / 255.0)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (patch, patch))
    dark = cv2.erode(cv2.min(cv2.min(img[..., 0], img[..., 1]), img[..., 2]), kernel)
    flat = dark.reshape(-1)
    n = max(1, flat.size // 1000)
    idx = np.argpartition(flat, flat.size - n)[flat.size - n :]
    atm = img.reshape(-1, 3)[idx].mean(axis=0)
    norm = img / atm
    t = 1.0 - omega * cv2.erode(cv2.min(cv2.min(norm[..., 0], norm[..., 1]), norm[..., 2]), kernel)
    gray = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    k = (2 * radius + 1, 2 * radius + 1)
    mean_i = cv2.boxFilter(gray, -1, k)
    mean_p = cv2.boxFilter(t, -1, k)
    cov = cv2.boxFilter(gray * t, -1, k) - mean_i * mean_p
    var = cv2.boxFilter(gray * gray, -1, k) - mean_i * mean_i
    a = cov / (var + np.float32(eps))
    b = mean_p - a * mean_i
    t = cv2.boxFilter(a, -1, k) * gray + cv2.boxFilter(b, -1, k)
    j = (img - atm) / np.maximum(t, np.float32(t0))[..., None] + atm
    return np.clip(j * 255.0 + 0.5, 0, 255).astype(np.uint8)


def time_interleaved(frame: np.ndarray, rounds: int = 6) -> dict[str, float]:
    """Medians (wall and process CPU ms) of the baseline and of rajesh2019's one-image
    path, timed in alternation: each round three baseline frames, then twelve rajesh2019
    frames, the first baseline frame and the first two rajesh2019 frames not counted
    (they start from the caches the other method left)."""
    m = get_method("rajesh2019")
    p = m.defaults()
    res: dict[str, list[float]] = {"base": [], "base_cpu": [], "fast": [], "fast_cpu": []}

    def timed(key: str, fn, count: bool) -> None:
        t, c = time.perf_counter(), time.process_time()
        fn()
        if count:
            res[key].append(1000.0 * (time.perf_counter() - t))
            res[key + "_cpu"].append(1000.0 * (time.process_time() - c))

    for _ in range(rounds):
        for k in range(3):
            timed("base", lambda: baseline_dcp(frame), k >= 1)
        for k in range(12):
            timed("fast", lambda: m.run(frame, **p), k >= 2)
    return {k: statistics.median(v) for k, v in res.items()}


_MEMORY_CHILD = r"""
import json, sys
from clearwater._threads import set_threads
from clearwater._timing import synthetic_frame, current_rss_mib, peak_rss_mib, reset_peak_rss
from clearwater.methods import get_method
set_threads(int(sys.argv[1]))
m = get_method("rajesh2019"); p = m.defaults()
small = synthetic_frame(320, 240)
m.render(small, m.estimate(small, **p), **p)          # load kernels, warm OpenCV
frame = synthetic_frame(3840, 2160)                    # the input frame is not counted
base = current_rss_mib()
ok = reset_peak_rss()
out = m.render(frame, m.estimate(frame, **p), **p)     # first 4K frame: its working buffers are counted
first = peak_rss_mib()
del out
base2 = current_rss_mib()
reset_peak_rss()
out = m.render(frame, m.estimate(frame, **p), **p)     # steady state: buffers reused, new output
print(json.dumps({"base_mib": base, "peak_mib": first, "reset": ok,
                  "steady_added_mib": peak_rss_mib() - base2}))
"""


def memory_per_4k_frame(threads: int) -> dict:
    res = subprocess.run(
        [sys.executable, "-c", _MEMORY_CHILD, str(threads)], capture_output=True, text=True, check=True
    )
    data = json.loads(res.stdout.strip().splitlines()[-1])
    data["added_mib"] = data["peak_mib"] - data["base_mib"]
    return data


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--frames", type=int, default=30, help="timed frames at 1080p (4K and baseline use fewer)")
    ap.add_argument("--json", action="store_true", help="also print the figures as one JSON object")
    args = ap.parse_args()
    used = set_threads(args.threads)
    rows = []
    f1080 = synthetic_frame(1920, 1080)
    f4k = synthetic_frame(3840, 2160)
    t1080 = time_method("rajesh2019", f1080, frames=args.frames, warmup=3)
    t1080s = time_method("rajesh2019", f1080, frames=args.frames, warmup=3, stream=True)
    t4k = time_method("rajesh2019", f4k, frames=max(5, args.frames // 3), warmup=2)
    t600 = time_method("rajesh2019", synthetic_frame(600, 400), frames=args.frames, warmup=3)
    flight = (
        time_method_in_flight("rajesh2019", f1080, frames=args.frames, warmup=2, workers=used) if used >= 2 else None
    )
    alt = time_interleaved(f1080, rounds=max(3, args.frames // 5))
    base, base_cpu = alt["base"], alt["base_cpu"]
    mem = memory_per_4k_frame(used)
    r1080, r4k, r600 = t1080["ms_per_frame"], t4k["ms_per_frame"], t600["ms_per_frame"]
    ratio = base / alt["fast"]
    ratio_cpu = base_cpu / alt["fast_cpu"]
    rows.append(("rajesh2019 600x400", r600, "ms", None, t600["cpu_ms_per_frame"]))
    rows.append(("rajesh2019 1920x1080", r1080, "ms", TARGET_1080P_MS, t1080["cpu_ms_per_frame"]))
    rows.append(
        ("  1080p, a stream's estimate + render", t1080s["ms_per_frame"], "ms", None, t1080s["cpu_ms_per_frame"])
    )
    rows.append(("rajesh2019 3840x2160", r4k, "ms", TARGET_4K_MS, t4k["cpu_ms_per_frame"]))
    if flight is not None:
        # throughput, not latency: wall time / frames with `used` frames in flight
        rows.append(
            (
                f"  1080p, {used} frames in flight: ms/frame",
                flight["ms_per_frame"],
                "ms",
                None,
                flight["cpu_ms_per_frame"],
            )
        )
        rows.append(("  1080p, in flight: latency of one frame", flight["latency_ms"], "ms", None, None))
    rows.append(("baseline OpenCV+numpy DCP 1920x1080", base, "ms", None, base_cpu))
    rows.append(("  rajesh2019 1080p, alternated with it", alt["fast"], "ms", None, alt["fast_cpu"]))
    rows.append(("speed-up over baseline at 1080p", ratio, "x", TARGET_RATIO, ratio_cpu))
    rows.append(("peak memory added per 4K frame (first)", mem["added_mib"], "MiB", TARGET_4K_MIB, None))
    rows.append(("  later 4K frames (buffers reused)", mem["steady_added_mib"], "MiB", None, None))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"clearwater pipeline benchmark: {used} thread(s), cpu_count={os.cpu_count()}, "
        f"load average {load:.1f}, numpy {np.__version__}, OpenCV {cv2.__version__}"
    )
    print("value: median wall time (the target's measure); cpu: median process CPU time, all threads")
    print(f"{'measure':<40} {'value':>10}  {'unit':<4} {'target':>10}  ok   {'cpu':>10}")
    all_ok = True
    for name, value, unit, target, cpu in rows:
        if target is None:
            ok = ""
        else:
            good = value >= target if unit == "x" else value <= target
            all_ok &= good
            ok = "yes" if good else "NO"
        tgt = "" if target is None else (f">= {target:g}" if unit == "x" else f"<= {target:g}")
        cpu_text = "" if cpu is None else f"{cpu:10.2f}"
        print(f"{name:<40} {value:>10.2f}  {unit:<4} {tgt:>10}  {ok:<3}  {cpu_text}")
    if not mem.get("reset"):
        print("note: peak RSS mark could not be reset; memory figure is an upper bound")
    if args.json:
        print(
            json.dumps(
                {
                    "threads": used,
                    "load_average": load,
                    "ms_600x400": r600,
                    "ms_1080p": r1080,
                    "ms_4k": r4k,
                    "cpu_ms_1080p": t1080["cpu_ms_per_frame"],
                    "stream_ms_1080p": t1080s["ms_per_frame"],
                    "in_flight_ms_per_frame_1080p": None if flight is None else flight["ms_per_frame"],
                    "in_flight_latency_ms_1080p": None if flight is None else flight["latency_ms"],
                    "cpu_ms_4k": t4k["cpu_ms_per_frame"],
                    "baseline_ms_1080p": base,
                    "baseline_cpu_ms_1080p": base_cpu,
                    "alternated_ms_1080p": alt["fast"],
                    "ratio": ratio,
                    "ratio_cpu": ratio_cpu,
                    "mem_added_4k_mib": mem["added_mib"],
                    "all_targets_met": all_ok,
                }
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
