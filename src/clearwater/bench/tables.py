"""Tidy results, per-method summaries and the three tables of the thesis (Chapter 7).

``results.csv``  dataset, image, method, metric, value (one measure a row; NaN left empty)
``summary.csv``  dataset, method, metric, mean, std, median, count, left_out
``timing``       ms per image and ms per megapixel, per dataset and method
``quality_originals`` / ``quality_enhanced``  the means of each metric
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from .runner import INPUT

__all__ = [
    "tidy_rows",
    "summarise",
    "write_csv",
    "write_markdown",
    "thesis_tables",
    "QUALITY_METRICS",
    "HIGHER_IS_BETTER",
]

#: Columns of the quality tables, in order; the names are those of ``clearwater metrics``.
QUALITY_METRICS = (
    "uiqm",
    "uicm",
    "uism",
    "uiconm",
    "uciqe",
    "psnr",
    "ssim",
    "ciede2000",
    "orb_matches",
    "sift_matches",
)
HIGHER_IS_BETTER = {
    "uiqm": True,
    "uicm": True,
    "uism": True,
    "uiconm": True,
    "uciqe": True,
    "sigma_c": True,
    "con_l": True,
    "mu_s": True,
    "psnr": True,
    "ssim": True,
    "ciede2000": False,
    "mse": False,
    "ms": False,
    "ms_per_mp": False,
    "orb_matches": True,
    "sift_matches": True,
}
_SKIP = {"uiqm_variant", "uciqe_variant", "image"}


def tidy_rows(records: Iterable[dict]) -> list[dict]:
    rows = []
    for r in records:
        for metric, value in r["metrics"].items():
            if metric in _SKIP or isinstance(value, str):
                continue
            rows.append(
                {"dataset": r["dataset"], "image": r["image"], "method": r["method"], "metric": metric, "value": value}
            )
    rows.sort(key=lambda x: (x["dataset"], x["method"] != INPUT, x["method"], x["image"], x["metric"]))
    return rows


def summarise(rows: Iterable[dict]) -> list[dict]:
    """Mean, sample std, median, count and left-out count per (dataset, method, metric)."""
    groups: dict[tuple, list] = defaultdict(list)
    for row in rows:
        groups[(row["dataset"], row["method"], row["metric"])].append(row["value"])
    out = []
    for (ds, method, metric), values in sorted(
        groups.items(), key=lambda kv: (kv[0][0], kv[0][1] != INPUT, kv[0][1], kv[0][2])
    ):
        good = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=np.float64)
        n = good.size
        out.append(
            {
                "dataset": ds,
                "method": method,
                "metric": metric,
                "mean": float(good.mean()) if n else None,
                "std": float(good.std(ddof=1)) if n > 1 else (0.0 if n == 1 else None),
                "median": float(np.median(good)) if n else None,
                "count": int(n),
                "left_out": len(values) - int(n),
            }
        )
    return out


def _fmt(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: _fmt(row.get(k)) for k in columns})


def write_markdown(path: Path, title: str, rows: list[dict], columns: list[str], *, digits: int = 3) -> None:
    def cell(v):
        if v is None:
            return "-"
        return f"{v:.{digits}f}" if isinstance(v, float) else str(v)

    lines = [f"# {title}", "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r.get(c)) for c in columns) + " |" for r in rows]
    Path(path).write_text("\n".join(lines) + "\n")


def thesis_tables(summary: list[dict]) -> dict[str, tuple[list[dict], list[str]]]:
    """The timing table, the quality of the originals and of the enhanced images."""
    by: dict[tuple, dict] = defaultdict(dict)
    for s in summary:
        by[(s["dataset"], s["method"])][s["metric"]] = s
    timing, originals, enhanced = [], [], []
    present = [m for m in QUALITY_METRICS if any(m in v for v in by.values())]
    for (ds, method), metrics in by.items():
        if method == INPUT:
            row = {"dataset": ds, "images": max(v["count"] + v["left_out"] for v in metrics.values())}
            row.update({m: metrics[m]["mean"] for m in present if m in metrics})
            originals.append(row)
            continue
        if "ms" in metrics:
            timing.append(
                {
                    "dataset": ds,
                    "method": method,
                    "ms_per_image": metrics["ms"]["mean"],
                    "median_ms": metrics["ms"]["median"],
                    "ms_per_megapixel": metrics["ms_per_mp"]["mean"] if "ms_per_mp" in metrics else None,
                    "images": metrics["ms"]["count"],
                }
            )
        row = {"dataset": ds, "method": method}
        row.update({m: metrics[m]["mean"] for m in present if m in metrics})
        enhanced.append(row)
    return {
        "timing": (timing, ["dataset", "method", "ms_per_image", "median_ms", "ms_per_megapixel", "images"]),
        "quality_originals": (originals, ["dataset", "images", *present]),
        "quality_enhanced": (enhanced, ["dataset", "method", *present]),
    }
