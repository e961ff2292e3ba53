"""``report.html``: the thesis' comparison as a page a person would rather look at than read.

Sortable tables (best value per column marked), a grid of thumbnails with a larger
view on click, RGB histograms before and after (thesis Figure 4.2), a
quality-against-speed scatter plot, and the metric variants in the header. It works
offline from disk: no network, its images in ``images/`` and its script and style in
``assets/`` beside it.
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
from collections import defaultdict
from html import escape
from pathlib import Path

from .runner import INPUT
from .svg import histogram_svg, scatter_svg
from .tables import HIGHER_IS_BETTER

__all__ = ["write_report", "GRID_LIMIT"]

#: Images per dataset shown in the thumbnail grid (the tables use every image).
GRID_LIMIT = 12
_TABLE_METRICS = ("uiqm", "uciqe", "psnr", "ssim", "ciede2000", "orb_matches", "sift_matches", "ms", "ms_per_mp")
_LABELS = {
    "ms": "ms / image",
    "ms_per_mp": "ms / MP",
    "orb_matches": "ORB inliers",
    "sift_matches": "SIFT inliers",
    "ciede2000": "CIEDE2000",
}


def _rel(path: str, outdir: Path) -> str:
    return Path(os.path.relpath(path, outdir)).as_posix()


def _cell(value, digits=4) -> str:
    if value is None:
        return '<td data-v="">-</td>'
    return (
        f'<td data-v="{value:.10g}">{value:.{digits}g}</td>'
        if isinstance(value, float)
        else f'<td data-v="{value}">{value}</td>'
    )


def _summary_table(ds: str, by: dict, methods: list[str]) -> str:
    present = [m for m in _TABLE_METRICS if any(m in by.get((ds, meth), {}) for meth in methods)]
    head = "".join(
        f'<th data-better="{"high" if HIGHER_IS_BETTER.get(m, True) else "low"}" '
        f'title="{"higher" if HIGHER_IS_BETTER.get(m, True) else "lower"} is better">{escape(_LABELS.get(m, m))}</th>'
        for m in present
    )
    rows = []
    for meth in methods:
        stats = by.get((ds, meth))
        if not stats:
            continue
        cls = ' class="input"' if meth == INPUT else ""
        label = "input (raw)" if meth == INPUT else meth
        cells = "".join(_cell(stats[m]["mean"] if m in stats else None) for m in present)
        rows.append(f"<tr{cls}><td>{escape(label)}</td>{cells}</tr>")
    return (
        '<div class="tablewrap"><table '
        f'class="sortable"><thead><tr><th>method</th>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table></div>'
    )


def _caption(rec: dict) -> str:
    m = rec["metrics"]
    bits = [f"{rec['method']} - {rec['image']}"]
    for key in ("psnr", "ssim", "uiqm", "uciqe"):
        if m.get(key) is not None:
            bits.append(f"{key.upper()} {m[key]:.3f}")
    if m.get("ms") is not None:
        bits.append(f"{m['ms']:.1f} ms")
    return " | ".join(bits)


def _grid(ds: str, records: dict, images: list[str], methods: list[str], outdir: Path) -> str:
    cols = [m for m in methods]
    has_ref = any("reference_files" in records.get((ds, im, INPUT), {}) for im in images)
    head = "".join(f"<th>{escape('input' if m == INPUT else m)}</th>" for m in cols) + (
        "<th>reference</th>" if has_ref else ""
    )
    rows = []
    for im in images[:GRID_LIMIT]:
        cells = [f'<td class="rowname">{escape(im)}</td>']
        for meth in cols:
            rec = records.get((ds, im, meth))
            if rec is None:
                cells.append('<td class="muted">failed</td>')
                continue
            f = rec["files"]
            cells.append(
                f'<td><img src="{escape(_rel(f["thumb"], outdir))}" data-view="{escape(_rel(f["view"], outdir))}"'
                f' data-caption="{escape(_caption(rec))}" alt="{escape(meth)} {escape(im)}"></td>'
            )
        if has_ref:
            inp = records.get((ds, im, INPUT), {})
            rf = inp.get("reference_files")
            cells.append(
                f'<td><img src="{escape(_rel(rf["thumb"], outdir))}" data-view="{escape(_rel(rf["view"], outdir))}" '
                f'data-caption="reference - {escape(im)}" alt="reference {escape(im)}"></td>'
                if rf
                else "<td>-</td>"
            )
        rows.append("<tr>" + "".join(cells) + "</tr>")
    more = (
        f'<p class="muted">Showing {min(len(images), GRID_LIMIT)} of {len(images)} images; the tables use all of '
        "them.</p>"
        if len(images) > GRID_LIMIT
        else ""
    )
    return (
        "<div "
        f'class="grid"><table><thead><tr><th></th>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table></div>{more}'
    )


def _histograms(ds: str, records: dict, image: str, methods: list[str]) -> str:
    figs = []
    for meth in methods:
        rec = records.get((ds, image, meth))
        if rec is None:
            continue
        figs.append(f"<figure>{histogram_svg(rec['hist'], title='input' if meth == INPUT else meth)}</figure>")
    inp = records.get((ds, image, INPUT), {})
    if "reference_hist" in inp:
        figs.append(f"<figure>{histogram_svg(inp['reference_hist'], title='reference')}</figure>")
    return f'<h3>RGB histograms of {escape(image)}, before and after</h3><div class="hists">{"".join(figs)}</div>'


def write_report(
    outdir: Path, records: list[dict], summary: list[dict], *, datasets: list, settings, failures: list[str]
) -> Path:
    """Write ``report.html`` (and ``assets/``) into ``outdir``; return its path."""
    outdir = Path(outdir)
    assets = outdir / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    here = Path(__file__).parent
    for name in ("report.css", "report.js"):
        shutil.copyfile(here / name, assets / name)
    by: dict[tuple, dict] = defaultdict(dict)
    for s in summary:
        by[(s["dataset"], s["method"])][s["metric"]] = s
    recs = {(r["dataset"], r["image"], r["method"]): r for r in records}
    methods_seen = sorted({r["method"] for r in records if r["method"] != INPUT})
    methods = [INPUT, *methods_seen]
    sections = []
    nav = []
    for ds in datasets:
        anchor = "ds-" + "".join(ch if ch.isalnum() else "-" for ch in ds.name)
        nav.append(f'<a href="#{anchor}">{escape(ds.name)}</a>')
        images = [it.name for it in ds.items]
        ykey = "psnr" if ds.paired else "uiqm"
        points = [
            (m, by[(ds.name, m)].get("ms_per_mp", {}).get("mean"), by[(ds.name, m)].get(ykey, {}).get("mean"))
            for m in methods_seen
            if (ds.name, m) in by
        ]
        kind = (
            "paired: full-reference metrics against its references"
            if ds.paired
            else "unpaired: no-reference metrics only"
        )
        if ds.layout == "video":
            kind = "frames sampled from a video: feature inliers are counted between consecutive frames"
        sections.append(
            f'<section id="{anchor}"><h2>{escape(ds.name)}</h2>'
            f'<p class="muted">{len(images)} images, layout <b>{escape(ds.layout)}</b>, {kind}. Click a column to '
            "sort; the best value of each column is marked green (the raw input row is not ranked).</p>"
            f"{_summary_table(ds.name, by, methods)}"
            "<h3>Quality against "
            f"speed</h3>{scatter_svg(points, x_label='ms per megapixel (log scale)', y_label=f'mean {ykey.upper()}')}"
            f"<h3>Images</h3>{_grid(ds.name, recs, images, methods, outdir)}"
            f"{_histograms(ds.name, recs, images[0], methods) if images else ''}"
            "</section>"
        )
    fail_html = ""
    if failures:
        fail_html = (
            '<section><h2>Failures</h2><ul class="failures">'
            + "".join(f"<li>{escape(f)}</li>" for f in failures)
            + "</ul></section>"
        )
    resize = f"{settings.resize[0]}x{settings.resize[1]}" if settings.resize else "none (full resolution)"
    html = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width,initial-scale=1">
<title>clearwater benchmark report</title><link rel="stylesheet" href="assets/report.css"></head>
<body><header><h1>clearwater benchmark</h1>
<p>{len(datasets)} dataset(s), {len(methods_seen)} method(s), made {_dt.datetime.now().strftime("%Y-%m-%d %H:%M")}.</p>
<p>Metric variants: UIQM <code>{escape(settings.uiqm_variant)}</code>,
UCIQE <code>{escape(settings.uciqe_variant)}</code>; PSNR on RGB 0..255; SSIM scikit-image (RGB, data range 255);
CIEDE2000 mean over pixels (CIE Lab, D65); resize before scoring: {escape(resize)}.
Feature inliers: ORB/SIFT matches surviving a RANSAC homography between each image and a fixed synthetic
second view, each enhanced separately. Time: one warm run per image.</p>
<nav>{"".join(nav)}</nav></header>
<main>
<section><h2>Methods</h2><div class="chips">{"".join(f"<span>{escape(m)}</span>" for m in methods_seen)}</div></section>
{"".join(sections)}{fail_html}
</main>
<div id="lightbox" role="dialog" aria-label="larger view"><img alt="larger view"><p></p></div>
<script src="assets/report.js"></script></body></html>
"""
    path = outdir / "report.html"
    path.write_text(html)
    return path
