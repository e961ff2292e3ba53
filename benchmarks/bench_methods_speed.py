"""Speed of every registered method at 1280x720 (target: the literature methods well under a second each).

Usage: ``.venv/bin/python benchmarks/bench_methods_speed.py [--methods a,b,...] [--size 1280x720] [--repeat 3] [IMAGE]``

Prints the best wall time and the CPU time of ``clearwater.enhance`` per method (warm,
frame in memory). Figures are noisy on a shared machine; compare within one run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import cv2
import numpy as np

import clearwater
from clearwater.io.image import read_image

DEFAULT_IMAGE = (
    Path(__file__).resolve().parents[1].parent / "shared" / "datasets" / "uieb_t90_subset" / "raw" / "807.png"
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("image", nargs="?", default=str(DEFAULT_IMAGE))
    ap.add_argument("--methods", default="all", help="comma-separated names, or all")
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    names = clearwater.methods() if args.methods == "all" else [m.strip() for m in args.methods.split(",") if m.strip()]
    w, h = (int(v) for v in args.size.lower().split("x"))
    path = Path(args.image)
    if path.is_file():
        img = cv2.resize(read_image(path), (w, h), interpolation=cv2.INTER_AREA)
        src = path.name
    else:
        img = (np.random.default_rng(0).random((h, w, 3)) * 255).astype(np.uint8)
        src = "random noise (image not found)"
    print(f"{w}x{h}, {src}, best of {args.repeat}, OpenCV threads {cv2.getNumThreads()}")
    print(f"{'method':<24}{'wall ms':>10}{'cpu ms':>10}")
    for name in names:
        clearwater.enhance(img, name)  # warm up (imports, JIT, OpenCV tables)
        walls, cpus = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            clearwater.enhance(img, name)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        print(f"{name:<24}{1000 * min(walls):>10.1f}{1000 * min(cpus):>10.1f}")


if __name__ == "__main__":
    main()
