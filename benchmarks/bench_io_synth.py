"""Speed of image I/O (with the truncation checks) and of the synthetic-water renderer.

Prints figures; no targets are asserted. Run: ``.venv/bin/python benchmarks/bench_io_synth.py``.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from clearwater.io.image import read_image, write_image
from clearwater.synth import builtin_scenes, render_underwater, scene_distance_map


def _median_ms(fn, repeat: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def main() -> None:
    rng = np.random.default_rng(0)
    y, x = np.mgrid[0:1080, 0:1920]
    img = np.dstack([(x * 255 // 1919), (y * 255 // 1079), rng.integers(0, 40, (1080, 1920))]).astype(np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        print("image I/O, 1920x1080 RGB, median of 5 (ms): clearwater vs bare OpenCV imdecode/imencode")
        for suffix in (".jpg", ".png"):
            path = Path(tmp) / f"a{suffix}"
            write_image(path, img)
            data = np.fromfile(path, np.uint8)
            ours_r = _median_ms(lambda path=path: read_image(path), 5)
            cv_r = _median_ms(lambda data=data: cv2.imdecode(data, cv2.IMREAD_COLOR), 5)
            ours_w = _median_ms(lambda path=path: write_image(path, img), 5)
            cv_w = _median_ms(lambda suffix=suffix: cv2.imencode(suffix, img), 5)
            print(
                f"  {suffix:5s} read {ours_r:7.1f} (opencv {cv_r:7.1f})   write {ours_w:7.1f} (opencv encode "
                f"{cv_w:7.1f})"
            )
    print("synthetic water, render_underwater, median of 3 (ms)")
    for size in ((640, 480), (1280, 720)):
        clean = builtin_scenes(size)["mine-wall"]
        depth = scene_distance_map("mine-wall", size)
        for light in ("none", "lamp", "two-lamps"):
            ms = _median_ms(
                lambda clean=clean, depth=depth, light=light: render_underwater(
                    clean, depth, water="mine-brown", light=light, particles=1.0
                ),
                3,
            )
            print(f"  {size[0]}x{size[1]} {light:9s} {ms:8.1f}")


if __name__ == "__main__":
    main()
