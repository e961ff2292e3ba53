"""Small, dependency-free SVG plots for the report: RGB histograms and a scatter plot."""

from __future__ import annotations

import math
from html import escape

__all__ = ["histogram_svg", "scatter_svg"]

_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")


def histogram_svg(hist: list[list[float]], *, width: int = 180, height: int = 70, title: str = "") -> str:
    """Three polylines (R, G, B) of a normalised histogram; the y axis is shared by the channels."""
    peak = max((max(ch) for ch in hist), default=0.0) or 1.0
    bins = len(hist[0]) if hist else 1
    parts = [
        f'<svg class="hist" viewBox="0 0 {width} {height}" width="{width}" height="{height}" role="img" '
        f'aria-label="{escape(title)} RGB histogram">'
    ]
    parts.append(f'<rect x="0" y="0" width="{width}" height="{height}" fill="#fafafa" stroke="#ddd"/>')
    top = 16 if title else 4  # a band for the title, so a tall first bin never hides it
    for colour, ch in zip(_COLOURS, hist, strict=True):
        pts = " ".join(
            f"{(i + 0.5) * width / bins:.1f},{height - 2 - (v / peak) * (height - 2 - top):.1f}"
            for i, v in enumerate(ch)
        )
        parts.append(
            f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.5" stroke-opacity="0.85"/>'
        )
    if title:
        parts.append(f'<text x="4" y="11" font-size="10" fill="#444">{escape(title)}</text>')
    parts.append("</svg>")
    return "".join(parts)


def _log_ticks(lo: float, hi: float) -> list[float]:
    """log10 positions of the ticks between ``lo`` and ``hi`` (log10 units).

    One a decade when three or more decades fall inside; otherwise the 1-2-5 steps of
    each decade, so a range narrower than a factor of 100 still gets labels to read by.
    """
    decades = [float(e) for e in range(math.floor(lo), math.ceil(hi) + 1) if lo <= e <= hi]
    if len(decades) >= 3:
        return decades
    steps = [e + math.log10(m) for e in range(math.floor(lo), math.ceil(hi) + 1) for m in (1, 2, 5)]
    return [t for t in steps if lo <= t <= hi]


#: Upper bound of a glyph's advance at the labels' 9.5 px sans-serif, for collision boxes.
_LABEL_CHAR_PX = 5.6
#: Where a label may go around its point: (dx, dy of the baseline, text-anchor), in order.
_LABEL_SPOTS = (
    (6, -5, "start"),
    (-6, -5, "end"),
    (6, 12, "start"),
    (-6, 12, "end"),
    (6, -15, "start"),
    (-6, -15, "end"),
    (6, 22, "start"),
    (-6, 22, "end"),
)


def _label_spot(name: str, px: float, py: float, placed: list, bounds: tuple) -> tuple[float, float, str] | None:
    """The first spot around (px, py) whose label box is inside ``bounds`` and clear of ``placed``.

    The chosen box is appended to ``placed``; None when every spot collides.
    """
    w = _LABEL_CHAR_PX * len(name)
    for dx, dy, anchor in _LABEL_SPOTS:
        tx, ty = px + dx, py + dy
        left = tx - w if anchor == "end" else tx
        box = (left, ty - 9.0, left + w, ty + 2.0)
        if box[0] < bounds[0] or box[1] < bounds[1] or box[2] > bounds[2] or box[3] > bounds[3]:
            continue
        if any(min(box[2], b[2]) > max(box[0], b[0]) and min(box[3], b[3]) > max(box[1], b[1]) for b in placed):
            continue
        placed.append(box)
        return tx, ty, anchor
    return None


def scatter_svg(
    points: list[tuple[str, float, float]],
    *,
    x_label: str,
    y_label: str,
    width: int = 640,
    height: int = 380,
    log_x: bool = True,
) -> str:
    """Labelled points (name, x, y); x on a log scale (speed spans decades)."""
    pts = [(n, x, y) for n, x, y in points if x is not None and y is not None and x > 0 and math.isfinite(y)]
    if not pts:
        return '<p class="muted">No points to plot.</p>'
    ml, mr, mt, mb = 56, 16, 14, 42
    fx = (lambda v: math.log10(v)) if log_x else (lambda v: v)
    xs, ys = [fx(x) for _, x, _ in pts], [y for *_, y in pts]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    if x1 - x0 < 1e-9:
        x0, x1 = x0 - 0.5, x1 + 0.5
    if y1 - y0 < 1e-9:
        y0, y1 = y0 - 0.5, y1 + 0.5
    padx, pady = 0.06 * (x1 - x0), 0.08 * (y1 - y0)
    x0, x1, y0, y1 = x0 - padx, x1 + padx, y0 - pady, y1 + pady

    def sx(v: float) -> float:
        return ml + (fx(v) - x0) / (x1 - x0) * (width - ml - mr)

    def sy(v: float) -> float:
        return height - mb - (v - y0) / (y1 - y0) * (height - mt - mb)

    out = [
        f'<svg class="scatter" viewBox="0 0 {width} {height}" width="{width}" height="{height}" role="img" '
        f'aria-label="{escape(y_label)} against {escape(x_label)}">'
    ]
    out.append(
        f'<rect x="{ml}" y="{mt}" width="{width - ml - mr}" height="{height - mt - mb}" fill="#fcfcfc" stroke="#ccc"/>'
    )
    if log_x:
        for t in _log_ticks(x0, x1):
            if x0 <= t <= x1:
                px = ml + (t - x0) / (x1 - x0) * (width - ml - mr)
                out.append(f'<line x1="{px:.1f}" y1="{mt}" x2="{px:.1f}" y2="{height - mb}" stroke="#eee"/>')
                out.append(
                    f'<text x="{px:.1f}" y="{height - mb + 14}" font-size="10" text-anchor="middle" '
                    f'fill="#555">{10**t:.4g}</text>'
                )
    for k in range(5):
        v = y0 + (y1 - y0) * k / 4
        py = sy(v)
        out.append(f'<line x1="{ml}" y1="{py:.1f}" x2="{width - mr}" y2="{py:.1f}" stroke="#eee"/>')
        out.append(f'<text x="{ml - 6}" y="{py + 3:.1f}" font-size="10" text-anchor="end" fill="#555">{v:.3g}</text>')
    out.append(
        f'<text x="{(ml + width - mr) / 2}" y="{height - 8}" font-size="11" text-anchor="middle" '
        f'fill="#333">{escape(x_label)}</text>'
    )
    out.append(
        f'<text x="14" y="{(mt + height - mb) / 2}" font-size="11" text-anchor="middle" fill="#333" '
        f'transform="rotate(-90 14 {(mt + height - mb) / 2})">{escape(y_label)}</text>'
    )
    placed: list[tuple[float, float, float, float]] = []
    for name, x, y in pts:
        px, py = sx(x), sy(y)
        out.append(
            f'<g class="pt"><circle cx="{px:.1f}" cy="{py:.1f}" r="4" fill="#1565c0" '
            f'fill-opacity="0.8"><title>{escape(name)}: {y:.4g} at {x:.3g}</title></circle>'
        )
        spot = _label_spot(name, px, py, placed, (0.0, 0.0, float(width), float(height - mb)))
        if spot is not None:  # a crowded point keeps its tooltip rather than a label over another
            tx, ty, anchor = spot
            out.append(
                f'<text x="{tx:.1f}" y="{ty:.1f}" font-size="9.5" text-anchor="{anchor}" '
                f'fill="#222">{escape(name)}</text>'
            )
        out.append("</g>")
    out.append("</svg>")
    return "".join(out)
