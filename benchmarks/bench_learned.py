"""The learned method's targets, on held-out data only, beside the method it may replace.

Prints, for ``--method`` (default ``clearwater-net``) against ``--baseline`` (the
previous default) and the raw input:

1. Paired held-out sets (UIEB T90 subset, LSUI test sample, the two EUVP sets): mean
   PSNR (RGB, full resolution) with a 95 % bootstrap interval over scenes, and SSIM.
   Targets: UIEB >= 24.5 dB and SSIM >= 0.92; LSUI >= 26 dB; EUVP above the baseline.
   (``benchmarks/bench_quality.py --methods all`` ranks every registry method.)
2. Synthetic water the training never used: references of the held-out paired sets
   rendered through :data:`clearwater.train.data.HELD_OUT_WATERS` with the named
   light set-ups (``lamp``, ``two-lamps``: lamp-lit; ``none``: evenly lit) at the
   geometry of the built-in scenes. Target: +3 dB over the raw input, for both.
3. Unpaired sets: mean UIQM (``funiegan``) and UCIQE (``matlab``); target above raw.
   OceanDark: RANSAC homography inliers between each frame and a fixed synthetic
   second view (:func:`clearwater.bench.features.feature_matches`); target above raw.
4. Speed at 1920x1080 (estimate + render, as ``clearwater speed``; target >= 150 fps),
   the fast path against the float64 reference (target >= 40 dB), and determinism: the
   output's SHA-256 with 1 and 2 threads, in fresh processes.
Flicker on video: ``benchmarks/bench_video.py --methods clearwater-net --skip-speed --skip-live``.

Usage::

    .venv/bin/python benchmarks/bench_learned.py            # everything (about 10 minutes)
    .venv/bin/python benchmarks/bench_learned.py --quick    # every 4th image
    .venv/bin/python benchmarks/bench_learned.py --sections synth,speed
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import clearwater  # noqa: E402
from clearwater.bench.features import feature_matches  # noqa: E402
from clearwater.bench.folds import scene_groups  # noqa: E402
from clearwater.bench.uncertainty import bootstrap_mean  # noqa: E402
from clearwater.io.image import read_image  # noqa: E402
from clearwater.metrics import psnr, ssim, uciqe, uiqm  # noqa: E402

DATASETS = Path(os.environ.get("CLEARWATER_SHARED", ROOT.parent / "shared")) / "datasets"
PAIRED = ["uieb_t90_subset", "lsui_test_sample", "euvp_funiegan_test", "euvp_imagenet_shallowuwnet"]
UNPAIRED = ["uieb_challenging60/raw", "u45/raw", "oceandark_lowlight/raw"]
SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp"}
#: Longest side of the rendered synthetic scenes (px).
SYNTH_SIDE = 480


def _files(folder: Path, every: int) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in SUFFIXES)[::every]


def _mean_ci(values: list[float], groups=None) -> str:
    ci = bootstrap_mean(values, groups=groups)
    return f"{np.mean(values):7.3f} [{ci.low:.2f}, {ci.high:.2f}]"


def section_paired(methods: list[str], every: int, out: dict) -> None:
    print("\n== paired held-out sets: PSNR dB [95 % interval] / SSIM")
    for name in PAIRED:
        folder = DATASETS / name
        if not folder.is_dir():
            print(f"{name}: missing, skipped")
            continue
        pairs = [(read_image(p), read_image(folder / "reference" / p.name)) for p in _files(folder / "raw", every)]
        groups = scene_groups([r for r, _ in pairs])
        print(f"{name} ({len(pairs)} images)")
        for m in ["identity", *methods]:
            outs = [clearwater.enhance(raw, method=m) for raw, _ in pairs]
            ps = [psnr(o, ref) for o, (_, ref) in zip(outs, pairs, strict=True)]
            ss = [ssim(o, ref) for o, (_, ref) in zip(outs, pairs, strict=True)]
            out.setdefault("paired", {}).setdefault(name, {})[m] = {
                "psnr": float(np.mean(ps)),
                "ssim": float(np.mean(ss)),
            }
            print(
                f"  {'raw input' if m == 'identity' else m:24s} {_mean_ci(ps, groups)}  {np.mean(ss):.4f}", flush=True
            )


def _synthetic(every: int):
    """(label, raw, clean) for every held-out reference, water and light set-up."""
    import cv2

    from clearwater.synth import render_underwater, scene_distance_map
    from clearwater.train.data import HELD_OUT_WATERS

    scenes = ["mine-wall", "tunnel", "colour-chart"]
    refs = []
    for name in ("uieb_t90_subset", "lsui_test_sample"):
        folder = DATASETS / name / "reference"
        if folder.is_dir():
            refs += _files(folder, every * (1 if name.startswith("uieb") else 6))
    for k, path in enumerate(refs):
        clean = read_image(path)
        scale = SYNTH_SIDE / max(clean.shape[:2])
        if scale < 1:
            clean = cv2.resize(
                clean, (round(clean.shape[1] * scale), round(clean.shape[0] * scale)), interpolation=cv2.INTER_AREA
            )
        depth = scene_distance_map(scenes[k % len(scenes)], (clean.shape[1], clean.shape[0]))
        water = HELD_OUT_WATERS[k % len(HELD_OUT_WATERS)]
        for light in ("lamp", "two-lamps", "none"):
            raw = render_underwater(clean, depth, water=water, light=light, particles=0.4, seed=k)
            yield ("lamp-lit" if light != "none" else "evenly lit"), clearwater._image.to_uint8(raw), clean


def section_synth(methods: list[str], every: int, out: dict) -> None:
    print("\n== synthetic water never trained on (held-out references, waters and light set-ups): PSNR dB")
    scores: dict[str, dict[str, list[float]]] = {}
    for label, raw, clean in _synthetic(every):
        row = scores.setdefault(label, {})
        row.setdefault("raw input", []).append(psnr(raw, clean))
        for m in methods:
            row.setdefault(m, []).append(psnr(clearwater.enhance(raw, method=m), clean))
    for label, row in scores.items():
        base = np.mean(row["raw input"])
        print(f"{label} ({len(row['raw input'])} renders)")
        for m, values in row.items():
            gain = "" if m == "raw input" else f"  ({np.mean(values) - base:+.2f} over raw)"
            print(f"  {m:24s} {np.mean(values):7.3f}{gain}")
        out.setdefault("synth", {})[label] = {m: float(np.mean(v)) for m, v in row.items()}


def section_unpaired(methods: list[str], every: int, out: dict) -> None:
    print("\n== unpaired sets: UIQM (funiegan) / UCIQE (matlab); OceanDark: RANSAC inliers (orb)")
    for name in UNPAIRED:
        folder = DATASETS / name
        if not folder.is_dir():
            print(f"{name}: missing, skipped")
            continue
        images = [read_image(p) for p in _files(folder, every)]
        print(f"{name} ({len(images)} images)")
        for m in ["identity", *methods]:
            outs = [clearwater.enhance(im, method=m) for im in images]
            q = np.mean([uiqm(o, "funiegan").value for o in outs])
            c = np.mean([uciqe(o, "matlab").value for o in outs])
            out.setdefault("unpaired", {}).setdefault(name, {})[m] = {"uiqm": float(q), "uciqe": float(c)}
            print(f"  {'raw input' if m == 'identity' else m:24s} {q:.3f} / {c:.3f}", flush=True)
        if name.startswith("oceandark"):
            for m in methods:
                pairs = [
                    feature_matches(im, lambda x, m=m: clearwater.enhance(x, method=m), detectors=["orb"])["orb"]
                    for im in images
                ]
                raw_in, enh_in = (int(sum(p[i] for p in pairs)) for i in (0, 1))
                out.setdefault("matches", {})[m] = {"raw": raw_in, "enhanced": enh_in}
                print(f"  RANSAC inliers, {m}: raw {raw_in}, enhanced {enh_in} (sum over {len(pairs)} frames)")


_HASH_SNIPPET = """
import hashlib, sys, numpy as np
import clearwater
from clearwater._timing import synthetic_frame
frame = synthetic_frame(1920, 1080)
print(hashlib.sha256(clearwater.enhance(frame, method=sys.argv[1]).tobytes()).hexdigest())
"""


def section_speed(methods: list[str], out: dict) -> None:
    from clearwater._timing import synthetic_frame, time_method

    print("\n== speed at 1920x1080 (estimate + render), fast path against the float64 reference, determinism")
    frame = synthetic_frame(1920, 1080)
    for m in methods:
        timing = time_method(m, frame, frames=60, warmup=3)
        print(f"  {m:24s} {timing['ms_per_frame']:.2f} ms/frame, {timing['fps']:.0f} fps")
        out.setdefault("speed", {})[m] = timing
    real = [read_image(p) for p in _files(DATASETS / "oceandark_lowlight" / "raw", 40)]
    real += [read_image(p) for p in _files(DATASETS / "uieb_t90_subset" / "raw", 6)]
    for m in methods:
        db = [psnr(clearwater.enhance(im, method=m), clearwater.enhance(im, method=m, reference=True)) for im in real]
        print(f"  {m:24s} fast against reference: min {min(db):.1f} dB over {len(real)} real images")
        hashes = set()
        for threads in ("1", "2"):
            env = {
                **os.environ,
                "NUMBA_NUM_THREADS": threads,
                "OPENBLAS_NUM_THREADS": threads,
                "OMP_NUM_THREADS": threads,
                "PYTHONPATH": str(ROOT / "src"),
            }
            for _ in range(2):
                res = subprocess.run(
                    [sys.executable, "-c", _HASH_SNIPPET, m], env=env, capture_output=True, text=True, check=True
                )
                hashes.add(res.stdout.strip())
        print(
            f"  {m:24s} output bytes across 4 fresh processes (1 and 2 threads): "
            f"{'identical' if len(hashes) == 1 else f'{len(hashes)} different'}"
        )
        out.setdefault("deterministic", {})[m] = len(hashes) == 1


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--method", default="clearwater-net")
    ap.add_argument("--baseline", default="clearwater", help="the method to compare with ('' for none)")
    ap.add_argument("--quick", action="store_true", help="every 4th image")
    ap.add_argument("--sections", default="paired,synth,unpaired,speed")
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    args = ap.parse_args(argv)
    methods = [m for m in (args.method, args.baseline) if m]
    every = 4 if args.quick else 1
    out: dict = {"methods": methods}
    start = time.perf_counter()
    sections = set(args.sections.split(","))
    if "paired" in sections:
        section_paired(methods, every, out)
    if "synth" in sections:
        section_synth(methods, every, out)
    if "unpaired" in sections:
        section_unpaired(methods, every, out)
    if "speed" in sections:
        section_speed(methods, out)
    print(f"\n({time.perf_counter() - start:.0f} s)")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
