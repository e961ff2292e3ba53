"""The first enhanced image with numba's kernel cache empty, as after a fresh install.

Each figure is the wall time of one fresh ``clearwater`` process (``python -m
clearwater``), started with ``NUMBA_CACHE_DIR`` set to a new, empty folder:

1. ``enhance one.jpg -o OUT --method M`` for the default method, the learned method
   and the thesis pipeline: cold (empty cache), then warm (a second process, the cache
   the first one left). Targets, cold: <= 10 s for the default, <= 20 s for rajesh2019.
2. ``warmup --method M``: the same compile done ahead (what a robot's image build or
   a ROS launch runs), then ``enhance`` after it.
3. The demo: ``warmup`` of the demo's methods (what ``make demo`` runs when it installs
   clearwater), then ``demo`` itself. Target: ``demo`` <= 30 s after the install.

The image is a 1280x720 JPEG of a synthetic underwater scene (or ``--image``). On a
shared machine the figures move with its load: run it on a quiet one.

Usage::

    .venv/bin/python benchmarks/bench_cold_start.py
    .venv/bin/python benchmarks/bench_cold_start.py --methods clearwater --skip-demo
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from clearwater.api import DEFAULT_METHOD
from clearwater.io.image import write_image
from clearwater.synth.demo import DEMO_METHODS


def _clearwater(args: list[str], cache: Path) -> tuple[float, bool]:
    """Run ``clearwater ARGS`` with ``cache`` as numba's cache: (wall seconds, whether it
    said that it compiled kernels). Exits with the command's output when it fails."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "clearwater", *args], env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"clearwater {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return seconds, "compiling" in proc.stderr


def _scene_image(path: Path) -> None:
    from clearwater._jit import _scene

    write_image(path, _scene(1280, 720))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--methods",
        default=f"{DEFAULT_METHOD},clearwater-net,rajesh2019",
        help="comma-separated methods for sections 1 and 2",
    )
    parser.add_argument("--image", type=Path, help="the image to enhance (default: a synthetic 1280x720 JPEG)")
    parser.add_argument("--skip-demo", action="store_true", help="leave out section 3")
    args = parser.parse_args()
    methods = [m for m in args.methods.split(",") if m]
    targets = {DEFAULT_METHOD: 10.0, "rajesh2019": 20.0}
    with tempfile.TemporaryDirectory(prefix="clearwater-cold-") as tmp:
        tmp = Path(tmp)
        image = args.image or tmp / "one.jpg"
        if args.image is None:
            _scene_image(image)
        print(f"image: {image}  (cpus: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f})")
        print(f"{'method':<16} {'cold s':>7} {'warm s':>7} {'warmup s':>9} {'then s':>7}  target (cold)")
        for m in methods:
            enhance = ["enhance", str(image), "-o", str(tmp / "out"), "--method", m, "--overwrite"]
            cache = tmp / f"cache-{m}"
            cold, said = _clearwater(enhance, cache)
            warm, _ = _clearwater(enhance, cache)
            cache2 = tmp / f"cache-{m}-warmup"
            ahead, _ = _clearwater(["warmup", "--method", m], cache2)
            after, said_after = _clearwater(enhance, cache2)
            target = targets.get(m)
            verdict = "" if target is None else f"<= {target:.0f} s: {'met' if cold <= target else 'NOT met'}"
            notes = ("" if said else "  (no 'compiling' line)") + ("  (compiled after warmup!)" if said_after else "")
            print(f"{m:<16} {cold:7.1f} {warm:7.1f} {ahead:9.1f} {after:7.1f}  {verdict}{notes}")
        if not args.skip_demo:
            cache = tmp / "cache-demo"
            install = ["warmup", *[a for m in DEMO_METHODS for a in ("--method", m)]]
            ahead, _ = _clearwater(install, cache)
            demo, said = _clearwater(["demo", "-o", str(tmp / "demo")], cache)
            cold_demo, _ = _clearwater(["demo", "-o", str(tmp / "demo-cold")], tmp / "cache-demo-cold")
            print(
                f"demo ({', '.join(DEMO_METHODS)}): warmup at install {ahead:.1f} s, then demo {demo:.1f} s "
                f"(<= 30 s: {'met' if demo <= 30 else 'NOT met'}{', compiled!' if said else ''}); "
                f"demo with an empty cache {cold_demo:.1f} s"
            )


if __name__ == "__main__":
    main()
