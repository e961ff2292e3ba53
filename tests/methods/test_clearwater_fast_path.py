"""The ``clearwater`` fast path's speed-ups change nothing: the same bits as the plain way.

The estimate against the plain numpy/OpenCV computation it replaced, the render split
over bands of rows against the frame rendered whole.
"""

from __future__ import annotations

import importlib

import cv2
import numpy as np
import pytest

from clearwater.methods import get_method
from clearwater.methods.registry import checked_stats
from clearwater.ops._global_colour_pass import render_kernel

cw = importlib.import_module("clearwater.methods.clearwater")
METHOD = get_method("clearwater")


def _lamp_frame(h: int = 270, w: int = 480) -> np.ndarray:
    """A lamp-lit frame (bright centre, dark corners) with texture: the lamp gain is in use."""
    yy, xx = np.mgrid[0:h, 0:w]
    spot = np.exp(-(((xx - w / 2) / (w / 4)) ** 2 + ((yy - h / 2) / (h / 4)) ** 2))
    rng = np.random.default_rng(7)
    rgb = np.stack([0.3 * spot, 0.8 * spot + 0.02, 0.7 * spot + 0.03], axis=2) + rng.normal(0, 0.03, (h, w, 3))
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


def _kernel_inputs(frame: np.ndarray):
    params = METHOD.resolve({"lamp": 1.0})
    stats = checked_stats(METHOD.estimate(frame, **params), cw.STAT_KEYS, method="clearwater")
    low, span = cw._span(stats["low"], stats["high"])
    matrix = (1.0 - params["mix"]) * cw.saturation_matrix(saturation=params["saturation"])
    coef = np.concatenate(
        [
            stats["compensation"],
            low,
            1.0 / span,
            [params["midtone"], params["contrast"]],
            matrix.ravel(),
            [params["mix"]],
        ]
    ).astype(np.float32)
    gain = np.ascontiguousarray(stats["lamp_gain"])
    assert np.any(gain != 1.0), "the fixture must exercise the lamp gain"
    return gain, coef


@pytest.mark.parametrize("edges", [(0, 135, 270), (0, 1, 100, 269, 270), (0, 90, 180, 270)])
def test_kernel_on_bands_of_rows_equals_the_kernel_on_the_whole_frame(edges):
    frame = _lamp_frame()
    h, w = frame.shape[:2]
    gain, coef = _kernel_inputs(frame)
    whole = np.empty_like(frame)
    render_kernel(frame.reshape(h, w * 3), whole.reshape(h, w * 3), gain, True, coef, 0, h)
    banded = np.zeros_like(frame)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        render_kernel(frame[a:b].reshape(b - a, w * 3), banded[a:b].reshape(b - a, w * 3), gain, True, coef, a, h)
    np.testing.assert_array_equal(banded, whole)


@pytest.mark.parametrize("threads", [2, 3, 5])
def test_render_is_the_same_for_any_number_of_threads(monkeypatch, threads):
    frame = _lamp_frame()
    params = METHOD.resolve({"lamp": 1.0})
    stats = METHOD.estimate(frame, **params)
    monkeypatch.setattr(cw, "BAND_PIXELS", 1)  # split even this small frame
    monkeypatch.setattr(cw.numba, "get_num_threads", lambda: 1)
    single = METHOD.render(frame, stats, **params)
    monkeypatch.setattr(cw.numba, "get_num_threads", lambda: threads)
    np.testing.assert_array_equal(METHOD.render(frame, stats, **params), single)
    assert not np.array_equal(single, frame)  # the render did change the frame


def _small_plain(x: np.ndarray, stats_size: int) -> np.ndarray:
    """The small copy as OpenCV halvings, converting to float32 after the first (the oracle)."""
    while max(x.shape[0], x.shape[1]) > stats_size and min(x.shape[0], x.shape[1]) >= 2:
        h, w = x.shape[0] // 2, x.shape[1] // 2
        x = cv2.resize(x[: 2 * h, : 2 * w], (w, h), interpolation=cv2.INTER_LINEAR)
        if x.dtype == np.uint8:
            x = x.astype(np.float32)
    return x


@pytest.mark.parametrize(
    "params", [{}, {"lamp": 1.0}, {"stats_size": 64}, {"stats_size": 600}, {"red": 2.5, "blue": 1.0}]
)
def test_estimate_equals_the_plain_numpy_and_opencv_computation_bitwise(params):
    frame = _lamp_frame(541, 963)
    p = METHOD.resolve(params)
    fast = METHOD.estimate(frame, **p)
    small = _small_plain(frame, p["stats_size"]).astype(np.float64) * (1.0 / 255.0)
    plain = cw._stats_from_small(
        small,
        red=p["red"],
        blue=p["blue"],
        low_percent=p["low_percent"],
        high_percent=p["high_percent"],
        lamp=p["lamp"],
        plain=True,
    )
    assert fast.keys() == plain.keys()
    for key in plain:
        np.testing.assert_array_equal(fast[key], plain[key], err_msg=key)


def test_render_in_a_forked_child_after_the_parent_used_its_threads(monkeypatch):
    """The band threads belong to the process that made them: a child forked after a
    split render makes its own instead of waiting on threads it does not have."""
    import multiprocessing
    import warnings

    frame = _lamp_frame()
    params = METHOD.resolve({"lamp": 1.0})
    stats = METHOD.estimate(frame, **params)
    monkeypatch.setattr(cw, "BAND_PIXELS", 1)
    monkeypatch.setattr(cw.numba, "get_num_threads", lambda: 2)
    expected = METHOD.render(frame, stats, **params)  # the parent's pool now exists
    ctx = multiprocessing.get_context("fork")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # Python >= 3.12 warns about fork with threads
        with ctx.Pool(1) as pool:
            out = pool.apply_async(METHOD.render, (frame, stats), params).get(timeout=60)
    np.testing.assert_array_equal(out, expected)
