"""Quality benchmark of the default method ``clearwater`` against the whole registry.

Prints, for each paired set, the mean PSNR (RGB, 0..255) and mean SSIM
(scikit-image ``structural_similarity``, ``channel_axis=2``, ``data_range=255``) of
every registered method that imports (missing ones are listed as missing), with the
raw input (``identity``) as a row; for the unpaired sets, mean UCIQE (``matlab``)
and UIQM (``funiegan``) of the raw input, ``clearwater`` and ``fusion2018``; and the
speed of ``clearwater`` at 1920x1080 (estimate + render, wall and CPU time).

Each paired mean PSNR comes with its 95 % bootstrap interval over the set's scenes
(``clearwater.bench.uncertainty``; near-duplicate frames are resampled together), and
``clearwater``'s lead over the next best method with a paired interval: with 18 images,
a mean moves by about a dB from one sample of images to another. ``--json`` keeps the
per-image scores.

``clearwater``'s parameters were chosen on ``lsui_test_sample`` only; the other paired
sets are held out.

Usage::

    .venv/bin/python benchmarks/bench_quality.py                  # everything
    .venv/bin/python benchmarks/bench_quality.py --quick          # every 4th image
    .venv/bin/python benchmarks/bench_quality.py --methods clearwater,identity --sets lsui_test_sample
    .venv/bin/python benchmarks/bench_quality.py --json results.json   # also save the numbers
    .venv/bin/python benchmarks/bench_quality.py --speed-only
    .venv/bin/python benchmarks/bench_quality.py --cv "red=1.0" "saturation=0.8;mix=0.05"

``--cv`` scores ``clearwater`` with its defaults and with each given setting
(``name=value`` pairs separated by ``;``) on every image of ``lsui_test_sample`` only,
then runs a k-fold cross-validation (``--folds``; each scene in one fold, near-duplicate
frames and runs of frame numbers kept together: ``clearwater.bench.folds``;
``--random-folds`` for a fixed random split, which splits scenes): in each fold
the setting with the best mean ``PSNR + 30 SSIM`` on the other folds is picked and
scored on the held fold. It prints the held-fold means of the defaults alone and of
"pick among all settings", which predicts better than the in-sample means whether a
change would generalise. No held-out set is read.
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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import clearwater  # noqa: E402
from clearwater.bench.folds import scene_groups  # noqa: E402
from clearwater.bench.uncertainty import bootstrap_difference, bootstrap_mean  # noqa: E402
from clearwater.methods import get_method, method_names  # noqa: E402

SHARED = Path(os.environ.get("CLEARWATER_SHARED", ROOT.parent / "shared"))
DATASETS = SHARED / "datasets"
TUNING = "lsui_test_sample"
PAIRED = ["lsui_test_sample", "uieb_t90_subset", "euvp_funiegan_test", "euvp_imagenet_shallowuwnet"]
UNPAIRED = ["uieb_challenging60/raw", "u45/raw", "oceandark_lowlight/raw"]
UNPAIRED_METHODS = ["identity", "clearwater", "fusion2018"]
#: The issue's targets for the default on each paired set: mean PSNR (dB) and mean SSIM.
TARGET_PSNR = 22.5
TARGET_SSIM = 0.90
TARGET_SETS = {"uieb_t90_subset", "lsui_test_sample"}
EXTENSIONS = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"}


def _read(path: Path) -> np.ndarray:
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ValueError(f"cannot decode {path}")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def _files(folder: Path, quick: bool) -> list[Path]:
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in EXTENSIONS)
    return files[::4] if quick else files


def _metrics():
    """PSNR/SSIM/UIQM/UCIQE from clearwater.metrics; PSNR/SSIM from skimage as fallback."""
    try:
        from clearwater.metrics import psnr, ssim, uciqe, uiqm

        return psnr, ssim, (lambda im: uiqm(im, "funiegan").value), (lambda im: uciqe(im, "matlab").value)
    except ImportError:
        from skimage.metrics import structural_similarity

        def psnr(a, b):
            mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
            return math.inf if mse == 0 else 10 * math.log10(255.0**2 / mse)

        def ssim(a, b):
            return float(structural_similarity(b, a, channel_axis=2, data_range=255))

        return psnr, ssim, None, None


def _load_methods(names: list[str]) -> tuple[list[str], dict[str, str]]:
    ok, missing = [], {}
    for name in names:
        try:
            get_method(name)
            ok.append(name)
        except (ImportError, AttributeError) as exc:
            missing[name] = f"{type(exc).__name__}: {exc}"
    return ok, missing


def paired(set_name: str, methods: list[str], quick: bool) -> dict[str, dict]:
    psnr, ssim, _, _ = _metrics()
    folder = DATASETS / set_name
    files = _files(folder / "raw", quick)
    pairs = [(_read(p), _read(folder / "reference" / p.name)) for p in files]
    scenes = scene_groups([raw for raw, _ in pairs])  # near-duplicate frames resampled together
    rows = {}
    for name in methods:
        ps, ss, t0, err = [], [], time.perf_counter(), None
        for raw, ref in pairs:
            try:
                out = clearwater.enhance(raw, method=name)
            except Exception as exc:  # a broken method is reported, not hidden
                err = f"{type(exc).__name__}: {exc}"
                break
            ps.append(psnr(out, ref))
            ss.append(ssim(out, ref))
        dt = (time.perf_counter() - t0) / max(len(pairs), 1)
        rows[name] = {
            "psnr": float(np.mean(ps)) if ps and not err else None,
            "ssim": float(np.mean(ss)) if ss and not err else None,
            "s_per_image": dt,
            "n": len(pairs),
            "error": err,
        }
        if not err and np.all(np.isfinite(ps)):
            ci = bootstrap_mean(ps, groups=scenes)
            rows[name].update(
                psnr_ci=[ci.low, ci.high], per_image_psnr=[float(v) for v in ps], per_image_ssim=[float(v) for v in ss]
            )
        band = f" [{rows[name]['psnr_ci'][0]:.2f}, {rows[name]['psnr_ci'][1]:.2f}]" if "psnr_ci" in rows[name] else ""
        print(
            f"  {name:24s} "
            + (
                f"error {err}"
                if err
                else f"{rows[name]['psnr']:7.3f} dB{band}  {rows[name]['ssim']:.4f}  ({dt:.2f} s/image)"
            ),
            flush=True,
        )
    _margin(set_name, rows, scenes)
    return rows


def _margin(set_name: str, rows: dict[str, dict], scenes: list[int]) -> None:
    """How sure the default's means (against the targets) and its lead over the next best
    method are: bootstrap intervals over the set's scenes, the lead's a paired one."""
    own = rows.get("clearwater", {})
    if "per_image_psnr" not in own:
        return
    low, high = own["psnr_ci"]
    sc = bootstrap_mean(own["per_image_ssim"], groups=scenes)
    own["ssim_ci"] = [sc.low, sc.high]

    def against(low: float, high: float, target: float) -> str:
        if set_name not in TARGET_SETS:
            return ""
        side = "lies below" if high < target else "lies above" if low > target else "contains"
        return f" ({side} the target {target})"

    print(
        f"  clearwater 95% intervals over {len(set(scenes))} scenes: PSNR [{low:.2f}, {high:.2f}] dB"
        f"{against(low, high, TARGET_PSNR)}, SSIM [{sc.low:.4f}, {sc.high:.4f}]{against(sc.low, sc.high, TARGET_SSIM)}"
    )
    others = [n for n in rows if n != "clearwater" and "per_image_psnr" in rows[n]]
    if not others:
        return
    best = max(others, key=lambda n: rows[n]["psnr"])
    d = bootstrap_difference(own["per_image_psnr"], rows[best]["per_image_psnr"], groups=scenes)
    own["margin"] = {"over": best, "psnr": d.mean, "ci": [d.low, d.high], "ahead": d.above_zero}
    print(
        f"  clearwater minus the next best by PSNR ({best}): {d.mean:+.3f} dB, 95% interval "
        f"[{d.low:+.3f}, {d.high:+.3f}], ahead in {100 * d.above_zero:.1f} % of resamples"
    )


def unpaired(set_name: str, methods: list[str], quick: bool) -> dict[str, dict]:
    _, _, uiqm, uciqe = _metrics()
    if uiqm is None:
        print("  clearwater.metrics (uiqm, uciqe) not importable: skipped")
        return {}
    files = _files(DATASETS / set_name, quick)
    images = [_read(p) for p in files]
    rows = {}
    for name in methods:
        qs, cs, err = [], [], None
        for img in images:
            try:
                out = clearwater.enhance(img, method=name)
            except Exception as exc:
                err = f"{type(exc).__name__}: {exc}"
                break
            qs.append(uiqm(out))
            cs.append(uciqe(out))
        rows[name] = {
            "uiqm": float(np.nanmean(qs)) if qs and not err else None,
            "uciqe": float(np.nanmean(cs)) if cs and not err else None,
            "n": len(images),
            "error": err,
        }
        print(
            f"  {name:24s} "
            + (f"error {err}" if err else f"UIQM {rows[name]['uiqm']:.4f}  UCIQE {rows[name]['uciqe']:.4f}"),
            flush=True,
        )
    return rows


def speed(repeats: int) -> dict[str, float]:
    """Median wall and CPU ms of estimate + render on a real frame resized to 1920x1080."""
    m = get_method("clearwater")
    params = m.defaults()
    src = _read(sorted((DATASETS / "oceandark_lowlight" / "raw").iterdir())[0])
    frame = np.ascontiguousarray(cv2.resize(src, (1920, 1080), interpolation=cv2.INTER_LINEAR))
    m.render(frame, m.estimate(frame, **params), **params)  # compile / warm up
    walls, cpus, est = [], [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        stats = m.estimate(frame, **params)
        t1 = time.perf_counter()
        m.render(frame, stats, **params)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        est.append(t1 - t0)
    wall, cpu = float(np.median(walls)) * 1e3, float(np.median(cpus)) * 1e3
    out = {
        "wall_ms": wall,
        "cpu_ms": cpu,
        "estimate_wall_ms": float(np.median(est)) * 1e3,
        "fps_wall": 1e3 / wall,
        "fps_cpu": 1e3 / cpu,
        "load": os.getloadavg()[0],
    }
    print(
        f"  clearwater 1920x1080: {wall:.2f} ms wall ({1e3 / wall:.0f} fps), {cpu:.2f} ms CPU ({1e3 / cpu:.0f} fps); "
        f"estimate {out['estimate_wall_ms']:.2f} ms wall; load average {out['load']:.1f} on {os.cpu_count()} cores"
    )
    return out


#: Weight of mean SSIM against mean PSNR (dB) in the selection objective.
SSIM_WEIGHT = 30.0


def _parse_setting(text: str) -> dict[str, float]:
    m = get_method("clearwater")
    kinds = {p.name: p for p in m.params}
    out: dict[str, float] = {}
    for item in (t for t in text.split(";") if t.strip()):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in kinds:
            raise ValueError(f"--cv setting {item!r} must be name=value with name one of {sorted(kinds)}")
        try:
            number = kinds[name].kind(value.strip())
        except ValueError:
            raise ValueError(
                f"--cv setting {item!r}: {name} must be a {kinds[name].kind.__name__}, got {value.strip()!r}"
            ) from None
        out[name] = kinds[name].check(number)
    return out


def _frame_number(path: Path, index: int) -> float:
    """The number in a file's stem (LSUI numbers its frames), else its position."""
    digits = "".join(ch for ch in path.stem if ch.isdigit())
    return float(digits) if digits else float(index)


def cross_validate(settings: list[str], folds: int, seed: int = 0, grouped: bool = True) -> dict:
    """Per-image scores of each setting on lsui_test_sample, then k-fold selection
    (scene-grouped folds by default, :func:`clearwater.bench.folds.scene_folds`; random
    folds with ``grouped=False``)."""
    psnr, ssim, _, _ = _metrics()
    folder = DATASETS / TUNING
    files = _files(folder / "raw", False)
    pairs = [(_read(p), _read(folder / "reference" / p.name)) for p in files]
    labels = ["defaults"] + settings
    params = [{}] + [_parse_setting(t) for t in settings]
    print(f"{TUNING} (tuning set only), clearwater settings, mean PSNR dB / SSIM:", flush=True)
    scores = {}
    for label, prm in zip(labels, params, strict=True):
        ps, ss = [], []
        for raw, ref in pairs:
            out = clearwater.enhance(raw, method="clearwater", **prm)
            ps.append(psnr(out, ref))
            ss.append(ssim(out, ref))
        scores[label] = (np.array(ps), np.array(ss))
        print(f"  {label:40s} in-sample {np.mean(ps):7.3f} dB  {np.mean(ss):.4f}", flush=True)
    n = len(pairs)
    if grouped:  # each scene (near-duplicate frames, runs of frame numbers) in one fold
        from clearwater.bench.folds import scene_folds

        fold = scene_folds([raw for raw, _ in pairs], [_frame_number(p, i) for i, p in enumerate(files)], folds)
    else:
        fold = np.empty(n, dtype=int)
        fold[np.random.default_rng(seed).permutation(n)] = np.arange(n) % folds

    def objective(label: str, mask: np.ndarray) -> float:
        ps, ss = scores[label]
        return float(ps[mask].mean() + SSIM_WEIGHT * ss[mask].mean())

    def held(candidates: list[str]) -> tuple[float, float, list[str]]:
        hp, hs, picks = [], [], []
        for f in range(folds):
            best = max(candidates, key=lambda lab: objective(lab, fold != f))
            picks.append(best)
            hp.append(scores[best][0][fold == f].mean())
            hs.append(scores[best][1][fold == f].mean())
        return float(np.mean(hp)), float(np.mean(hs)), picks

    base = held(["defaults"])
    pick = held(labels)
    kind = "scene-grouped" if grouped else "random"
    print(f"  folds ({kind}): sizes {np.bincount(fold, minlength=folds).tolist()}")
    print(f"  {folds}-fold held-out mean, defaults:            {base[0]:7.3f} dB  {base[1]:.4f}")
    print(
        f"  {folds}-fold held-out mean, best of all settings: {pick[0]:7.3f} dB  {pick[1]:.4f}  "
        f"(picked per fold: {pick[2]})"
    )
    return {
        "in_sample": {k: [float(v[0].mean()), float(v[1].mean())] for k, v in scores.items()},
        "held_defaults": base[:2],
        "held_pick": pick[:2],
        "picks": pick[2],
        "folds": folds,
        "n": n,
        "grouped": grouped,
    }


def _table(title: str, rows: dict[str, dict], keys: tuple[str, str], missing: dict[str, str]) -> str:
    a, b = keys
    band = any("psnr_ci" in r for r in rows.values())
    lines = [
        f"\n### {title}",
        "",
        f"| method | {a} |" + (" 95% interval |" if band else "") + f" {b} |",
        "|---|---|" + ("---|" if band else "") + "---|",
    ]
    order = sorted(rows, key=lambda n: -(rows[n][a] if rows[n][a] is not None else -math.inf))
    for name in order:
        r = rows[name]
        label = "raw input (identity)" if name == "identity" else name
        gap = " |" if band else ""
        if r["error"]:
            lines.append(f"| {label} | error |{gap} {r['error'][:60]} |")
        else:
            ci = f" {r['psnr_ci'][0]:.2f}-{r['psnr_ci'][1]:.2f} |" if "psnr_ci" in r else gap
            lines.append(f"| {label} | {r[a]:.3f} |{ci} {r[b]:.4f} |")
    for name in missing:
        lines.append(f"| {name} | missing |{' |' if band else ''} missing |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="every 4th image of each set")
    ap.add_argument("--methods", default="", help="comma-separated method names (default: the whole registry)")
    ap.add_argument("--sets", default="", help="comma-separated set names (default: all paired and unpaired sets)")
    ap.add_argument("--no-speed", action="store_true", help="skip the 1080p timing")
    ap.add_argument("--speed-only", action="store_true", help="only the 1080p timing")
    ap.add_argument("--repeats", type=int, default=30, help="timing repeats")
    ap.add_argument("--json", default="", help="also write the numbers to this JSON file")
    ap.add_argument(
        "--cv",
        nargs="*",
        default=None,
        metavar="SETTING",
        help="cross-validate clearwater's defaults against these settings on lsui_test_sample only",
    )
    ap.add_argument("--folds", type=int, default=4, help="folds of --cv")
    ap.add_argument(
        "--random-folds",
        action="store_true",
        help="--cv with random folds instead of scene-grouped ones (random folds split scenes: optimistic)",
    )
    args = ap.parse_args(argv)
    if not DATASETS.is_dir():
        print(f"datasets not found at {DATASETS}", file=sys.stderr)
        return 2
    if args.cv is not None:
        if args.folds < 2:
            print(f"--folds must be at least 2, got {args.folds}", file=sys.stderr)
            return 2
        try:
            result = cross_validate(args.cv, args.folds, grouped=not args.random_folds)
        except ValueError as exc:
            print(str(exc), file=sys.stderr)
            return 2
        if args.json:
            Path(args.json).write_text(json.dumps(result, indent=1))
        return 0
    names = [n for n in args.methods.split(",") if n] or method_names()
    unknown = [n for n in names if n not in method_names()]
    if unknown:
        print(f"unknown methods {unknown}; valid: {', '.join(method_names())}", file=sys.stderr)
        return 2
    if "identity" not in names:
        names = ["identity"] + names
    methods, missing = _load_methods(names)
    sets = [] if args.speed_only else [s for s in args.sets.split(",") if s] or PAIRED + UNPAIRED
    results: dict = {"missing": missing, "paired": {}, "unpaired": {}, "quick": args.quick}
    tables = []
    for s in sets:
        if s in PAIRED:
            role = "tuning set" if s == TUNING else "held out"
            print(f"{s} ({role}), mean PSNR dB / SSIM:", flush=True)
            rows = paired(s, methods, args.quick)
            results["paired"][s] = rows
            tables.append(
                _table(f"{s} ({role}; {next(iter(rows.values()))['n']} pairs)", rows, ("psnr", "ssim"), missing)
            )
        elif s in UNPAIRED:
            use = [m for m in methods if m in UNPAIRED_METHODS or args.methods]
            print(f"{s}, mean UIQM (funiegan) / UCIQE (matlab):", flush=True)
            rows = unpaired(s, use, args.quick)
            results["unpaired"][s] = rows
            if rows:
                tables.append(
                    _table(
                        f"{s} ({next(iter(rows.values()))['n']} images)",
                        rows,
                        ("uiqm", "uciqe"),
                        {k: v for k, v in missing.items() if k in UNPAIRED_METHODS},
                    )
                )
        else:
            print(f"unknown set {s!r}; valid: {', '.join(PAIRED + UNPAIRED)}", file=sys.stderr)
            return 2
    if not args.no_speed:
        print("speed:")
        results["speed"] = speed(args.repeats)
    if missing:
        print("\nmissing methods (not importable yet): " + ", ".join(missing))
    print("\n".join(tables))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
