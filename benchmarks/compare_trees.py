"""Time two source trees of clearwater side by side, alternated in one run.

For a change that must lose no speed (a refactor, a move of kernels): each round runs
every command once per tree, each in a fresh subprocess with that tree's ``src``
first on ``PYTHONPATH``, and the trees' order swaps from round to round, so that a
change in a shared machine's load during the run weighs on both trees alike. The
commands are ``clearwater speed --format json`` for each method and, unless
``--no-pipeline``, ``benchmarks/bench_pipeline.py --json`` (this checkout's script,
importing each tree's library). One untimed round first compiles each tree's numba
kernels into its own cache.

Prints per figure the median over the rounds for each tree, the ratio of the medians
new / old (below 1: the new tree is faster) and the range of the per-round ratios
(each round's new figure over its old one, measured a few seconds apart): a range
that straddles 1 is a difference within the machine's noise.

Usage:  .venv/bin/python benchmarks/compare_trees.py --old OLD/src --new src
        [--rounds 5] [--threads 2] [--methods rajesh2019,dcp,clearwater] [--size 1920x1080]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: The figures of bench_pipeline.py's JSON that the comparison reports (all in ms).
PIPELINE_KEYS = (
    "ms_600x400",
    "ms_1080p",
    "stream_ms_1080p",
    "ms_4k",
    "in_flight_ms_per_frame_1080p",
    "alternated_ms_1080p",
)


def run_json(src: Path, argv: list[str]) -> dict:
    """Run ``python argv`` with ``src`` first on the path; the last line of its stdout as JSON."""
    env = dict(os.environ, PYTHONPATH=str(src) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    probe = [sys.executable, "-c", "import clearwater, sys; print(clearwater.__file__)"]
    where = subprocess.run(probe, env=env, capture_output=True, text=True, check=True).stdout.strip()
    if not Path(where).resolve().is_relative_to(src.resolve()):
        raise SystemExit(f"--old/--new: {src} is not the tree imported (clearwater came from {where})")
    res = subprocess.run([sys.executable, *argv], env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed with {src}:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def commands(args: argparse.Namespace) -> dict[str, list[str]]:
    """Figure name -> argv (after the interpreter)."""
    out = {}
    for m in args.methods.split(","):
        out[f"speed {m} {args.size}"] = [
            "-m",
            "clearwater",
            "speed",
            "--method",
            m,
            "--size",
            args.size,
            "--frames",
            str(args.frames),
            "--threads",
            str(args.threads),
            "--format",
            "json",
        ]
    if not args.no_pipeline:
        out["bench_pipeline"] = [
            str(HERE / "bench_pipeline.py"),
            "--threads",
            str(args.threads),
            "--frames",
            str(args.pipeline_frames),
            "--json",
        ]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True, help="the baseline tree's src directory")
    ap.add_argument("--new", type=Path, required=True, help="the changed tree's src directory")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--methods", default="rajesh2019,dcp,clearwater")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--frames", type=int, default=20, help="timed frames of each `clearwater speed`")
    ap.add_argument("--pipeline-frames", type=int, default=15, help="--frames of bench_pipeline.py")
    ap.add_argument("--no-pipeline", action="store_true", help="leave bench_pipeline.py out")
    args = ap.parse_args()
    if args.rounds < 1:
        raise SystemExit(f"--rounds must be a positive integer, got {args.rounds}")
    for name in ("old", "new"):
        if not (getattr(args, name) / "clearwater" / "__init__.py").is_file():
            raise SystemExit(f"--{name}: {getattr(args, name)} holds no clearwater package")
    trees = {"old": args.old, "new": args.new}
    cmds = commands(args)
    for tree in trees.values():  # compile each tree's kernels (numba's cache), untimed
        for argv in cmds.values():
            if argv[0] == "-m":
                run_json(tree, argv)
    figures: dict[str, dict[str, list[float]]] = {}
    for r in range(args.rounds):
        order = ("old", "new") if r % 2 == 0 else ("new", "old")
        for name, argv in cmds.items():
            for tree in order:
                data = run_json(trees[tree], argv)
                found = (
                    {name: data["ms_per_frame"]}
                    if "ms_per_frame" in data
                    else {f"pipeline {k}": data[k] for k in PIPELINE_KEYS if data.get(k) is not None}
                )
                for key, value in found.items():
                    figures.setdefault(key, {"old": [], "new": []})[tree].append(float(value))
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr, flush=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{args.rounds} rounds alternated, {args.threads} thread(s), load average {load:.1f}; medians in ms")
    print(f"{'figure':<44} {'old':>9} {'new':>9} {'new/old':>8}  per-round new/old")
    for key, v in figures.items():
        old, new = statistics.median(v["old"]), statistics.median(v["new"])
        rounds = sorted(n / o for o, n in zip(v["old"], v["new"], strict=False))
        print(f"{key:<44} {old:>9.2f} {new:>9.2f} {new / old:>8.3f}  {rounds[0]:.3f}-{rounds[-1]:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
