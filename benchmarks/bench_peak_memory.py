"""Peak memory of every method, in bytes per pixel: the figures behind ``--max-memory``.

Each method runs in a fresh process: it is warmed up on a 64x64 frame (kernels compiled,
pools made), its resident set is read, then a ``SIDE x SIDE`` frame is made and enhanced
and the peak resident set (``ru_maxrss``) is read. The growth divided by the pixels is
the method's bytes per pixel, the input frame included (an over-estimate by at most a
passing spike of the warm-up, a few bytes a pixel at this size). Linux only. The fast path is measured on a uint8
frame, the reference path (what 16-bit files take) on a float32 one.

Prints a table and the dict literal kept in ``clearwater.methods.peak_memory``; asserts
nothing. Run: ``.venv/bin/python benchmarks/bench_peak_memory.py [METHOD ...]``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import clearwater

#: Side of the measured frame: 9 megapixels (fast) and 4 (reference, float64 and slower).
SIDE_FAST, SIDE_REFERENCE = 3000, 2000

CHILD = r"""
import json, resource, sys
import numpy as np
import clearwater

method, side, reference = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
dtype = np.float32 if reference else np.uint8

def frame(h, w):  # built in place from small ramps: no temporaries of the frame's size
    rgb = np.empty((h, w, 3), np.uint8)
    rgb[:, :, 0] = np.rint(40 + 60 * np.arange(w) / w).astype(np.uint8)[None, :]
    rgb[:, :, 1] = np.rint(90 + 80 * np.arange(h) / h).astype(np.uint8)[:, None]
    rgb[:, :, 2] = (rgb[:, :, 0] // 2 + rgb[:, :, 1] // 2)
    if not reference:
        return rgb
    out = rgb.astype(np.float32)
    out *= np.float32(1 / 255)
    return out

clearwater.enhance(frame(64, 64), method=method, reference=reference)
with open("/proc/self/statm") as fh:  # resident now (the peak so far may be a passing import spike)
    before = int(fh.read().split()[1]) * resource.getpagesize()
clearwater.enhance(frame(side, side), method=method, reference=reference)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"bpp": (after - before) / (side * side)}))
"""


def measure(method: str, reference: bool) -> float:
    side = SIDE_REFERENCE if reference else SIDE_FAST
    out = subprocess.run(
        [sys.executable, "-c", CHILD, method, str(side), "1" if reference else "0"],
        capture_output=True,
        text=True,
        check=True,
        timeout=900,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])["bpp"]


def main() -> None:
    names = sys.argv[1:] or clearwater.methods()
    table: dict[str, tuple[int, int]] = {}
    print(f"{'method':<24} {'fast B/px':>10} {'reference B/px':>15}")
    for name in names:
        fast, ref = measure(name, False), measure(name, True)
        table[name] = (int(round(fast)), int(round(ref)))
        print(f"{name:<24} {fast:>10.1f} {ref:>15.1f}", flush=True)
    print("\n{")
    for name, (fast, ref) in table.items():
        print(f'    "{name}": ({fast}, {ref}),')
    print("}")


if __name__ == "__main__":
    main()
