"""The report's SVG plots: axis ticks a reader can use."""

from __future__ import annotations

import re

from clearwater.bench.svg import scatter_svg


def _x_tick_labels(svg: str) -> list[float]:
    # x tick labels are the middle-anchored texts on the baseline under the plot area
    return [float(t) for t in re.findall(r'text-anchor="middle" fill="#555">([^<]+)</text>', svg)]


def test_log_axis_within_one_decade_still_has_several_labelled_ticks():
    # speeds of 25..700 ms/MP (a real bench run) spanned one power of ten: one label, "100"
    svg = scatter_svg(
        [("a", 25.0, 14.6), ("b", 220.0, 14.4), ("c", 500.0, 14.9), ("d", 700.0, 15.0)],
        x_label="ms per megapixel (log scale)",
        y_label="mean PSNR",
    )
    ticks = _x_tick_labels(svg)
    assert len(ticks) >= 4, ticks
    assert ticks == sorted(ticks)
    assert set(ticks) <= {m * 10.0**e for m in (1, 2, 5) for e in range(-3, 6)}  # 1-2-5 steps
    assert 20 <= min(ticks) and max(ticks) <= 800  # all inside the padded data range


def test_log_axis_over_many_decades_keeps_one_label_a_decade():
    svg = scatter_svg([("a", 0.5, 1.0), ("b", 5000.0, 2.0)], x_label="x", y_label="y")
    assert _x_tick_labels(svg) == [1.0, 10.0, 100.0, 1000.0]


def test_histogram_curves_stay_below_the_title_band():
    # a dark image peaks in the first bins, right where the title is written (top left):
    # the curves must leave the title's band free so the name stays readable
    from clearwater.bench.svg import histogram_svg

    hist = [[1.0] + [0.0] * 31, [0.8] + [0.1] * 31, [0.5] * 32]
    svg = histogram_svg(hist, width=180, height=70, title="rajesh2019")
    title_baseline = float(re.search(r'<text x="4" y="([\d.]+)"', svg).group(1))
    ys = [float(p.split(",")[1]) for line in re.findall(r'points="([^"]+)"', svg) for p in line.split()]
    assert min(ys) > title_baseline + 2, (min(ys), title_baseline)
    untitled = histogram_svg(hist, width=180, height=70)
    ys_untitled = [float(p.split(",")[1]) for line in re.findall(r'points="([^"]+)"', untitled) for p in line.split()]
    assert min(ys_untitled) < title_baseline  # without a title the curves use the full height


def _label_boxes(svg: str) -> list[tuple[float, float, float, float]]:
    """Boxes of the point labels (font-size 9.5), from their anchor and an upper-bound glyph width."""
    boxes = []
    for x, y, anchor, text in re.findall(
        r'<text x="([\d.-]+)" y="([\d.-]+)" font-size="9.5" text-anchor="(\w+)"[^>]*>([^<]+)</text>', svg
    ):
        x, y, w = float(x), float(y), 5.6 * len(text)  # 9.5 px sans-serif: under 5.6 px a glyph
        left = x - w if anchor == "end" else x
        boxes.append((left, y - 9.0, left + w, y + 2.0))
    return boxes


def test_point_labels_of_a_crowded_plot_do_not_overlap():
    # --methods all put 27 labels on one plot; seven methods near (100 ms/MP, 14.5 dB)
    # were written over each other
    pts = [(f"method-{k}", 100.0 * (1 + 0.04 * k), 14.5 + 0.02 * k) for k in range(7)]
    pts += [("identity", 0.35, 14.4), ("zhang2017", 210.0, 9.8), ("rajesh2019-clahe", 630.0, 16.1)]
    svg = scatter_svg(pts, x_label="ms per megapixel (log scale)", y_label="mean PSNR")
    boxes = _label_boxes(svg)
    assert len(boxes) >= 8  # labels that cannot be placed are left to the tooltip, but few
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            overlap = min(a[2], b[2]) - max(a[0], b[0]) > 0 and min(a[3], b[3]) - max(a[1], b[1]) > 0
            assert not overlap, (a, b)
    assert svg.count("<title>") == len(pts)  # every point keeps its tooltip


def test_point_labels_stay_inside_the_plot():
    svg = scatter_svg(
        [("a-long-method-name", 1.0, 1.0), ("b-long-method-name", 1000.0, 2.0)], x_label="x", y_label="y", width=640
    )
    for left, top, right, _bottom in _label_boxes(svg):
        assert left >= 0 and right <= 640 and top >= 0, (left, right, top)
