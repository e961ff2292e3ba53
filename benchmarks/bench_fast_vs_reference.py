"""PSNR of the fast path against the float64 reference path, on real images.

The fast path must reach 40 dB PSNR against the reference on real images. The tests
hold a fixed selection to it; this script checks wider: the first ``--per-folder``
images of every image folder of the datasets (sorted names; ground-truth and
method-output folders skipped), for each method, and prints the lowest, the mean and
the lowest image. ``--upscale-4k N`` also runs N of them resized (bicubic) to
3840x2160, the 4K grid on real content (no 4K images ship with the datasets).

Usage: .venv/bin/python benchmarks/bench_fast_vs_reference.py [--methods rajesh2019,rajesh2019-clahe,dcp]
       [--per-folder 3] [--upscale-4k 0] [--datasets ../shared/datasets]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

import clearwater
from clearwater.io.image import read_image
from clearwater.metrics import psnr

_SKIP = ("reference", "method_outputs", "gt", "GT")
_EXT = {".jpg", ".jpeg", ".png"}


def sample(datasets: Path, per_folder: int) -> list[Path]:
    """The first ``per_folder`` images (sorted, recursively) of each top-level folder."""
    out: list[Path] = []
    for folder in sorted(p for p in datasets.iterdir() if p.is_dir()):
        files = sorted(
            p for p in folder.rglob("*") if p.suffix.lower() in _EXT and not any(s in p.parts for s in _SKIP)
        )
        out += files[:per_folder]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--methods", default="rajesh2019,rajesh2019-clahe,dcp")
    ap.add_argument("--per-folder", type=int, default=3)
    ap.add_argument("--upscale-4k", type=int, default=0, help="also this many images resized to 3840x2160")
    ap.add_argument("--datasets", type=Path, default=Path(__file__).resolve().parents[1].parent / "shared" / "datasets")
    a = ap.parse_args()
    if not a.datasets.is_dir():
        print(f"datasets folder not found: {a.datasets}", file=sys.stderr)
        return 2
    images = [(p, read_image(p)) for p in sample(a.datasets, a.per_folder)]
    images = [(p, x) for p, x in images if x.ndim == 3 and x.shape[2] == 3]
    cases = [(str(p.relative_to(a.datasets)), x) for p, x in images]
    cases += [
        (f"{p.relative_to(a.datasets)} at 3840x2160", cv2.resize(x, (3840, 2160), interpolation=cv2.INTER_CUBIC))
        for p, x in images[: a.upscale_4k]
    ]
    print(f"fast path against reference, {len(cases)} images ({a.per_folder} per folder of {a.datasets})")
    failed = False
    for method in a.methods.split(","):
        scores = [
            (psnr(clearwater.enhance(x, method=method), clearwater.enhance(x, method=method, reference=True)), name)
            for name, x in cases
        ]
        values = np.array([s for s, _ in scores])
        low, where = min(scores)
        below = sum(v < 40.0 for v in values)
        failed |= below > 0
        print(f"{method:<18} min {low:6.2f} dB  mean {values.mean():6.2f} dB  below 40 dB: {below}  (lowest: {where})")
        for s, name in scores:
            if name.endswith("3840x2160"):
                print(f"{'':<18} {name}: {s:.2f} dB")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
