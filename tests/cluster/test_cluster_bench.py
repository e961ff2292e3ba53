"""``clearwater bench --scheduler``: the same records as a local run, resumed from the cache."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io.image import write_image


def _rows(path: Path) -> list[tuple]:
    with open(path, newline="") as fh:
        return sorted(
            (r["dataset"], r["image"], r["method"], r["metric"], r["value"])
            for r in csv.DictReader(fh)
            if r["metric"] not in ("ms", "ms_per_mp")
        )


def test_bench_on_local_cluster_matches_local_and_resumes(tmp_path):
    data = tmp_path / "tiny"
    rng = np.random.default_rng(5)
    for k in range(3):
        write_image(
            data / f"im{k}.png", (rng.integers(0, 120, (1, 1, 3)) + rng.integers(0, 120, (72, 96, 3))).astype(np.uint8)
        )
    (data / "bad.png").write_text("not a png")
    args = ["bench", str(data), "--methods", "gray-world,clearwater", "--no-features"]
    local = CliRunner().invoke(app, [*args, "-o", str(tmp_path / "local")])
    assert local.exit_code == 1, local.output
    out = tmp_path / "cluster"
    result = CliRunner().invoke(app, [*args, "-o", str(out), "--scheduler", "local:2"])
    assert result.exit_code == 1, result.output
    assert "bad.png" in result.output and "2 worker(s)" in result.output
    assert _rows(out / "results.csv") == _rows(tmp_path / "local" / "results.csv")
    cache = sorted(out.glob("cache/*/tiny/*/*.json"))
    assert len(cache) == 9
    kept = {p: p.stat().st_mtime_ns for p in cache[1:]}
    cache[0].unlink()  # as if the run had been cut short before this record
    again = CliRunner().invoke(app, [*args, "-o", str(out), "--scheduler", "local:2"])
    assert again.exit_code == 1, again.output
    assert cache[0].is_file()
    assert {p: p.stat().st_mtime_ns for p in cache[1:]} == kept  # nothing cached was run again
    assert _rows(out / "results.csv") == _rows(tmp_path / "local" / "results.csv")
