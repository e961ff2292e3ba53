"""Speed of the metrics on one 1920x1080 frame: prints ms, median of several runs.

Targets on the project machine (2 shared vCPU): UIQM ``funiegan`` + UCIQE ``matlab``
<= 150 ms; the ``matlab`` variants (with MATLAB bicubic resize where the size asks for
it) <= 300 ms. 1920x1080 is a multiple of 5, so the MATLAB code does not resize there;
1918x1078 is measured too, where it resizes the edge maps and the channels.

Usage::

    .venv/bin/python benchmarks/bench_metrics.py [--repeat 7] [--image PATH]

Both wall-clock and process CPU time are printed: on a shared machine the CPU figure
is the steadier one.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

from clearwater.io import read_image
from clearwater.metrics import score, uciqe, uiqm

DEFAULT_IMAGE = (
    Path(__file__).resolve().parents[1].parent / "shared" / "datasets" / "uieb_t90_subset" / "raw" / "810.png"
)


def _frame(path: Path | None) -> tuple[np.ndarray, str]:
    if path is not None and path.is_file():
        img = read_image(path)
        src = str(path)
    else:
        rng = np.random.default_rng(0)
        img = cv2.GaussianBlur(rng.integers(0, 256, (270, 480, 3), dtype=np.uint8), (5, 5), 0)
        src = "synthetic (blurred noise)"
    if img.dtype != np.uint8:
        img = np.clip(np.rint(img * 255), 0, 255).astype(np.uint8)
    return cv2.resize(img, (1920, 1080), interpolation=cv2.INTER_CUBIC), src


def _time(fn, repeat: int) -> tuple[float, float]:
    fn()  # warm: numba loads its cache, allocators settle
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall) * 1e3, statistics.median(cpu) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--image", type=Path, default=DEFAULT_IMAGE)
    args = ap.parse_args()
    frame, src = _frame(args.image)
    odd = frame[:1078, :1918]
    cases = [
        ("uiqm funiegan + uciqe matlab, 1920x1080", lambda: (uiqm(frame, "funiegan"), uciqe(frame, "matlab")), 150),
        ("uiqm matlab + uciqe matlab, 1920x1080", lambda: (uiqm(frame, "matlab"), uciqe(frame, "matlab")), 300),
        ("uiqm matlab-u45 + uciqe matlab, 1920x1080", lambda: (uiqm(frame, "matlab-u45"), uciqe(frame, "matlab")), 300),
        ("uiqm matlab + uciqe matlab, 1918x1078 (bicubic)", lambda: (uiqm(odd, "matlab"), uciqe(odd, "matlab")), 300),
        ("uiqm funiegan alone, 1920x1080", lambda: uiqm(frame, "funiegan"), None),
        ("uciqe matlab alone, 1920x1080", lambda: uciqe(frame, "matlab"), None),
        ("uciqe jou-uip alone, 1920x1080", lambda: uciqe(frame, "jou-uip"), None),
        ("score() with a reference (psnr/ssim/ciede2000 too)", lambda: score(frame, frame[::-1]), None),
    ]
    print(f"frame: {src} resized to 1920x1080; median of {args.repeat} runs")
    print(f"{'case':55s} {'wall ms':>9s} {'cpu ms':>9s}  target")
    for name, fn, target in cases:
        wall, cpu = _time(fn, args.repeat)
        verdict = "" if target is None else f"<= {target} ms: {'ok' if wall <= target else 'OVER'} (wall)"
        print(f"{name:55s} {wall:9.1f} {cpu:9.1f}  {verdict}")


if __name__ == "__main__":
    main()
