"""Faithfulness benchmark: our re-implementations against their authors' own outputs.

``../shared/datasets/u45/method_outputs/{FE_fusion,RB_retinex,UDCP}`` hold the outputs
of the authors' code for Fusion (Ancuti et al., CVPR 2012), Retinex-based (Fu et al.,
ICIP 2014) and UDCP (Drews et al., 2016) on the 45 U45 raw images (256x256). This
script runs every registered method that imports on the raw images (default
parameters, the fast path ``clearwater.enhance`` that users get) and prints, for each
folder, the mean PSNR (RGB, 0..255) and mean SSIM (scikit-image
``structural_similarity``, ``channel_axis=2``, ``data_range=255``) of every method
against it, ranked.

Targets: ``fusion2012``, ``retinex-fu2014`` and ``udcp`` reach at least
25 dB against their own folder, and each is closer to its folder than any other
registered method. The script exits 1 when a target is missed.

Usage::

    .venv/bin/python benchmarks/bench_faithfulness.py                 # all 45 images
    .venv/bin/python benchmarks/bench_faithfulness.py --quick         # every 5th image
    .venv/bin/python benchmarks/bench_faithfulness.py --methods fusion2012,udcp,identity
    .venv/bin/python benchmarks/bench_faithfulness.py --reference     # also the float64 paths
    .venv/bin/python benchmarks/bench_faithfulness.py --json out.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np
from skimage.metrics import peak_signal_noise_ratio, structural_similarity

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import clearwater  # noqa: E402
from clearwater.methods import get_method, method_names  # noqa: E402

SHARED = Path(os.environ.get("CLEARWATER_SHARED", ROOT.parent / "shared"))
U45 = SHARED / "datasets" / "u45"

#: Authors' output folder -> our method that re-implements it.
FOLDERS = {"FE_fusion": "fusion2012", "RB_retinex": "retinex-fu2014", "UDCP": "udcp"}
#: The PSNR that each re-implementation must reach (dB).
TARGET_DB = 25.0


def _read(path: Path) -> np.ndarray:
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(f"cannot read image {path}")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def image_names(quick: bool) -> list[str]:
    names = sorted((p.name for p in (U45 / "raw").glob("*.png")), key=lambda n: int(Path(n).stem))
    return names[::5] if quick else names


def score_method(name: str, raws: dict[str, np.ndarray], outputs: dict[str, dict[str, np.ndarray]], reference: bool):
    """Mean PSNR and SSIM of one method against every folder, and seconds per image."""
    sums = {f: [0.0, 0.0] for f in outputs}
    t0 = time.perf_counter()
    for n, raw in raws.items():
        out = clearwater.enhance(raw, name, reference=reference)
        for folder, imgs in outputs.items():
            ref = imgs[n]
            p = peak_signal_noise_ratio(ref, out, data_range=255)
            sums[folder][0] += min(p, 100.0)
            sums[folder][1] += structural_similarity(ref, out, channel_axis=2, data_range=255)
    seconds = (time.perf_counter() - t0) / len(raws)
    k = len(raws)
    return {f: {"psnr": s[0] / k, "ssim": s[1] / k} for f, s in sums.items()}, seconds


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="every 5th image only")
    ap.add_argument("--methods", default="", help="comma-separated method names (default: every registered one)")
    ap.add_argument("--reference", action="store_true", help="also score the float64 reference paths of our three")
    ap.add_argument("--json", default="", help="also write the numbers to this file")
    args = ap.parse_args(argv)

    if not (U45 / "raw").is_dir():
        print(f"U45 not found under {U45} (set CLEARWATER_SHARED)", file=sys.stderr)
        return 2
    names = image_names(args.quick)
    raws = {n: _read(U45 / "raw" / n) for n in names}
    outputs = {f: {n: _read(U45 / "method_outputs" / f / n) for n in names} for f in FOLDERS}

    wanted = [m.strip() for m in args.methods.split(",") if m.strip()] or method_names()
    results: dict[str, dict] = {}
    missing: dict[str, str] = {}
    for name in wanted:
        try:
            get_method(name)
        except Exception as exc:  # a method that fails: list it, go on
            missing[name] = f"{type(exc).__name__}: {exc}"
            continue
        scores, sec = score_method(name, raws, outputs, reference=False)
        results[name] = {"scores": scores, "seconds_per_image": sec}
        print(f"  scored {name:24s} {sec * 1000:7.1f} ms/image", file=sys.stderr)
    if args.reference:
        for name in FOLDERS.values():
            if name in results:
                scores, sec = score_method(name, raws, outputs, reference=True)
                results[f"{name} (reference)"] = {"scores": scores, "seconds_per_image": sec}

    print(f"\nFaithfulness on U45 ({len(names)} images, 256x256): mean PSNR (dB, RGB 0..255) / mean SSIM")
    failures = []
    for folder, ours in FOLDERS.items():
        ranked = sorted(results, key=lambda m: -results[m]["scores"][folder]["psnr"])
        print(f"\n== {folder}  (authors' outputs; ours: {ours})")
        print(f"{'rank':>4}  {'method':28s} {'PSNR':>7} {'SSIM':>7}")
        for i, m in enumerate(ranked, 1):
            s = results[m]["scores"][folder]
            mark = "  <- ours" if m == ours else ""
            print(f"{i:>4}  {m:28s} {s['psnr']:7.2f} {s['ssim']:7.3f}{mark}")
        if ours not in results:
            if ours in wanted:
                failures.append(f"{ours} did not run")
            else:
                print(f"  target not checked: {ours} was not among --methods")
            continue
        mine = results[ours]["scores"][folder]["psnr"]
        others = [m for m in ranked if m != ours and not m.startswith(ours + " ")]
        best_other = others[0] if others else None
        ok_db = mine >= TARGET_DB
        ok_rank = best_other is None or mine > results[best_other]["scores"][folder]["psnr"]
        margin = mine - results[best_other]["scores"][folder]["psnr"] if best_other else math.inf
        print(
            f"  target >= {TARGET_DB:.0f} dB: {'PASS' if ok_db else 'FAIL'} ({mine:.2f});"
            f" closest of the registry: {'PASS' if ok_rank else 'FAIL'}"
            + (f" (next: {best_other}, {margin:+.2f} dB)" if best_other else "")
        )
        if not ok_db:
            failures.append(f"{ours}: {mine:.2f} dB < {TARGET_DB} dB against {folder}")
        if not ok_rank:
            failures.append(f"{ours}: {best_other} is closer to {folder}")
    if missing:
        print("\nnot scored (did not import):")
        for m, why in missing.items():
            print(f"  {m}: {why}")
    if args.json:
        Path(args.json).write_text(json.dumps({"images": names, "results": results, "missing": missing}, indent=1))
    if failures:
        print("\nFAILED: " + "; ".join(failures))
        return 1
    print("\nall faithfulness targets met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
