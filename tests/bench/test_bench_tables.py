"""Summaries and the thesis tables computed from records."""

from __future__ import annotations

import math

import numpy as np

from clearwater.bench.svg import histogram_svg, scatter_svg
from clearwater.bench.tables import summarise, thesis_tables, tidy_rows


def _rec(ds, image, method, **metrics):
    return {"dataset": ds, "image": image, "method": method, "metrics": metrics}


def test_summary_counts_left_out_values_and_matches_numpy():
    recs = [
        _rec("d", "1.png", "m", uiqm=1.0, ms=10.0, ms_per_mp=5.0),
        _rec("d", "2.png", "m", uiqm=3.0, ms=20.0, ms_per_mp=10.0),
        _rec("d", "3.png", "m", uiqm=None, ms=30.0, ms_per_mp=15.0),
        _rec("d", "1.png", "input", uiqm=0.5),
    ]
    summary = {(s["method"], s["metric"]): s for s in summarise(tidy_rows(recs))}
    u = summary[("m", "uiqm")]
    assert (u["count"], u["left_out"]) == (2, 1)
    assert u["mean"] == 2.0 and math.isclose(u["std"], np.std([1.0, 3.0], ddof=1)) and u["median"] == 2.0
    tables = thesis_tables(list(summary.values()))
    timing = tables["timing"][0]
    assert timing == [
        {"dataset": "d", "method": "m", "ms_per_image": 20.0, "median_ms": 20.0, "ms_per_megapixel": 10.0, "images": 3}
    ]
    originals = tables["quality_originals"][0]
    assert originals[0]["uiqm"] == 0.5 and originals[0]["images"] == 1


def test_tidy_rows_skip_variant_strings():
    rows = tidy_rows([_rec("d", "a", "m", uiqm=1.0, uiqm_variant="funiegan")])
    assert [r["metric"] for r in rows] == ["uiqm"]


def test_svgs_are_well_formed_and_scale_to_the_data():
    import xml.etree.ElementTree as ET

    h = histogram_svg([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]], title="x")
    root = ET.fromstring(h)
    assert len(root.findall("{http://www.w3.org/2000/svg}polyline") or root.findall("polyline")) == 3
    s = scatter_svg([("a", 1.0, 20.0), ("b", 100.0, 22.0)], x_label="ms", y_label="psnr")
    ET.fromstring(s)
    assert "a: 20" in s and "b: 22" in s
    assert "No points" in scatter_svg([("a", None, 1.0)], x_label="x", y_label="y")
