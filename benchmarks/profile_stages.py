"""Time each stage of the rajesh2019 fast path separately (where the milliseconds go).

Usage: .venv/bin/python benchmarks/profile_stages.py [--size 1920x1080] [--threads 1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numpy as np

from clearwater._threads import set_threads
from clearwater._timing import synthetic_frame
from clearwater.methods import get_method
from clearwater.methods.rajesh2019 import fast as R
from clearwater.methods.rajesh2019 import kernels
from clearwater.ops import _grid_pooling, _grid_recover
from clearwater.ops import grid_dehaze as G
from clearwater.ops.unsharp_mask import gaussian_ksize


def _t(fn, reps):
    """(median wall ms, median process CPU ms, min wall ms): on a busy machine the CPU time of a
    one-thread run is the better estimate of its unloaded wall time."""
    fn()
    wall, cpu = [], []
    for _ in range(reps):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return 1000 * statistics.median(wall), 1000 * statistics.median(cpu), 1000 * min(wall)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--reps", type=int, default=15)
    a = ap.parse_args()
    w, h = map(int, a.size.lower().split("x"))
    set_threads(a.threads)
    m = get_method("rajesh2019")
    p = m.defaults()
    img = synthetic_frame(w, h)
    st = m.estimate(img, **p)
    s, gh, gw, s_d, ghd, gwd, kd, f = G.grids(h, w, p)
    src = R._stretch_u8(img, st["low"], st["high"])
    k = gaussian_ksize(p["sigma"])
    blur = cv2.GaussianBlur(src, (k, k), p["sigma"])
    dst = blur.copy()
    out = np.empty_like(img)
    bmin = np.empty(ghd * gwd * 3, np.uint8)
    ghw, gww = G.grid_geometry(h, w, s * R.WHITE_GRID)
    wsum = np.empty(ghw * gww * 3, np.float32)
    graysum = np.empty(gh * gw, np.float32)
    gray = np.full((gh, gw), 0.5, np.float32)
    ry0, ry1, rwy = _grid_recover.grid_axis(h, s, gh)
    cx0, cx1, cwx = _grid_recover.grid_axis(w, s, gw)
    ga = np.ones(gh * gw, np.float32)
    gb = np.zeros(gh * gw, np.float32)
    mat = np.eye(3, dtype=np.float32).reshape(-1)
    atm = st["atmospheric"].astype(np.float32)
    fmin = bmin.reshape(ghd, gwd, 3)
    gain, offset = R._stretch_affine(st["low"], st["high"])
    grow, orow = np.tile(gain.astype(np.float32), w), np.tile(offset.astype(np.float32), w)
    taps = R._gaussian_taps(p["sigma"]).reshape(-1)
    lim = R._estimate_limits(img, p, stretch=True)
    stages = {
        "run (one image: estimate + render overlapped)": lambda: m.run(img, **p),
        "estimate (all)": lambda: m.estimate(img, **p),
        "render (all)": lambda: m.render(img, st, **p),
        "  frame extremes (the limits)": lambda: R._frame_limits(img),
        "  block_min_sums (estimate pass)": lambda: _grid_pooling.block_min_sums(
            img.reshape(-1), h, w, s_d, gwd, s * R.WHITE_GRID // s_d, bmin, wsum
        ),
        "  estimate's grid work": lambda: R._estimate_grids(img, p, lim, want_white=True),
        "  histogram3 (clip_percent>0)": lambda: R._histogram_limits(img, 0.5),
        "  stretch+blur+sharpen+pool (fused)": lambda: kernels.stretch_sharpen_pool(
            img.reshape(-1),
            dst.reshape(-1),
            h,
            w,
            s_d,
            ghd,
            gwd,
            f,
            grow,
            orow,
            taps,
            np.float32(0.8),
            np.float32(5.0),
            graysum,
            bmin,
            graysum.copy(),
            min(gh, 4 * a.threads),
            0,
            min(gh, 4 * a.threads),
            False,
        ),
        "  the same, the fast form (within)": lambda: kernels.stretch_sharpen_pool(
            img.reshape(-1),
            dst.reshape(-1),
            h,
            w,
            s_d,
            ghd,
            gwd,
            f,
            grow,
            orow,
            taps,
            np.float32(0.8),
            np.float32(5.0),
            graysum,
            bmin,
            graysum.copy(),
            min(gh, 4 * a.threads),
            0,
            min(gh, 4 * a.threads),
            True,
        ),
        "  (chain) stretch (affine_u8)": lambda: R._stretch_u8(img, st["low"], st["high"]),
        "  (chain) blur (sepFilter2D)": lambda: cv2.sepFilter2D(
            src, -1, R._gaussian_taps(p["sigma"]), R._gaussian_taps(p["sigma"]), borderType=cv2.BORDER_REFLECT_101
        ),
        "  (chain) sharpen_and_pool": lambda: _grid_pooling.sharpen_and_pool(
            src.reshape(-1),
            blur.reshape(-1),
            dst.reshape(-1),
            h,
            w,
            s_d,
            ghd,
            gwd,
            f,
            np.float32(0.8),
            np.float32(5.0),
            True,
            graysum,
            bmin,
            graysum.copy(),
        ),
        "  grid transmission": lambda: G._grid_transmission(fmin, atm, kd, f, gw, 0.95, 0, gh),
        "  grid guided filter": lambda: G.grid_guided_coefficients(gray, gray, 15, 1e-4),
        "  recover_and_colour": lambda: _grid_recover.recover_and_colour(
            dst.reshape(-1),
            out.reshape(-1),
            h,
            w,
            gw,
            ga,
            gb,
            ry0,
            ry1,
            rwy,
            cx0,
            cx1,
            cwx,
            atm,
            np.float32(0.1),
            mat,
            G._PDEC,
            G._PENC,
        ),
        "  recover_u8 (no colour)": lambda: _grid_recover.recover_u8(
            dst.reshape(-1), out.reshape(-1), h, w, gw, ga, gb, ry0, ry1, rwy, cx0, cx1, cwx, atm, np.float32(0.1)
        ),
        "  copy of the frame": lambda: img.copy(),
    }
    print(f"{w}x{h}, {a.threads} thread(s), grid {s}                          wall ms     CPU ms     min ms")
    for name, fn in stages.items():
        wall, cpu, mn = _t(fn, a.reps)
        print(f"{name:<46} {wall:10.2f} {cpu:10.2f} {mn:10.2f}")


if __name__ == "__main__":
    main()
