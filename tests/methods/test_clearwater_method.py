"""The default method ``clearwater``: contract, edge cases, regression, fast vs reference."""

from __future__ import annotations

import importlib

import cv2
import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method
from clearwater.metrics import psnr
from clearwater.stream import StreamEnhancer

cw = importlib.import_module("clearwater.methods.clearwater")
METHOD = get_method("clearwater")


def _cast_fixture() -> np.ndarray:
    """A deterministic 48x64 'underwater' image: a green-blue cast, weak red, texture."""
    rng = np.random.default_rng(20261213)
    yy, xx = np.mgrid[0:48, 0:64]
    base = 0.5 + 0.3 * np.sin(xx / 7.0) * np.cos(yy / 5.0)
    rgb = np.stack([0.15 * base, 0.7 * base + 0.1, 0.55 * base + 0.2], axis=2)
    rgb += rng.normal(0, 0.02, rgb.shape)
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


def _lamp_fixture() -> np.ndarray:
    """A 90x160 frame lit by a lamp: a bright centre falling off to dark corners."""
    yy, xx = np.mgrid[0:90, 0:160]
    spot = np.exp(-(((xx - 80) / 40.0) ** 2 + ((yy - 45) / 25.0) ** 2))
    texture = 0.6 + 0.2 * np.sin(xx / 3.0) * np.sin(yy / 4.0)
    rgb = np.stack([0.3 * spot * texture, 0.8 * spot * texture + 0.02, 0.7 * spot * texture + 0.03], axis=2)
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


EDGE_CASES = {
    "black": np.zeros((16, 16, 3), np.uint8),
    "flat": np.full((16, 16, 3), 117, np.uint8),
    "one_pixel": np.array([[[10, 200, 90]]], np.uint8),
    "seven_by_five": np.random.default_rng(1).integers(0, 256, (7, 5, 3), dtype=np.uint8),
    "saturated": np.full((9, 11, 3), 255, np.uint8),
    "one_row": np.random.default_rng(2).integers(0, 256, (1, 300, 3), dtype=np.uint8),
}


def test_clearwater_is_the_default_method():
    assert clearwater.DEFAULT_METHOD == "clearwater"
    assert METHOD.name == "clearwater"
    assert METHOD.reference is not None


def test_params_have_literal_defaults_within_their_ranges():
    for p in METHOD.params:
        assert p.check(p.default) == p.default, p.name
        assert p.low is not None and p.high is not None, p.name


@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
def test_shape_and_dtype_preserved(dtype):
    img = _cast_fixture()
    if dtype is not np.uint8:
        img = (img / 255.0).astype(dtype)
    for reference in (False, True):
        out = clearwater.enhance(img, reference=reference)
        assert out.shape == img.shape and out.dtype == img.dtype


def test_grayscale_input_returns_grayscale():
    gray = _cast_fixture()[:, :, 1]
    out = clearwater.enhance(gray)
    assert out.shape == gray.shape and out.dtype == np.uint8


def test_deterministic():
    img = _cast_fixture()
    np.testing.assert_array_equal(clearwater.enhance(img), clearwater.enhance(img))
    np.testing.assert_array_equal(clearwater.enhance(img, reference=True), clearwater.enhance(img, reference=True))


@pytest.mark.parametrize("name", list(EDGE_CASES))
def test_edge_cases_stay_finite_and_in_range(name):
    img = EDGE_CASES[name]
    out = clearwater.enhance(img)
    assert out.shape == img.shape and out.dtype == np.uint8
    ref = clearwater.enhance(img.astype(np.float64) / 255.0, reference=True)
    assert np.all(np.isfinite(ref)) and ref.min() >= 0.0 and ref.max() <= 1.0
    stats = METHOD.estimate(img, **METHOD.defaults())
    for key, value in stats.items():
        assert np.all(np.isfinite(value)), key


def test_flat_image_keeps_a_grey_level_instead_of_black_or_white():
    out = clearwater.enhance(EDGE_CASES["flat"])
    # a flat channel is stretched about its middle (MIN_SPAN), so it stays mid-grey
    assert np.unique(out).size == 1
    assert 60 <= int(out[0, 0, 0]) <= 190


def test_regression_values_on_the_cast_fixture():
    out = clearwater.enhance(_cast_fixture())
    np.testing.assert_allclose(out.reshape(-1, 3).mean(axis=0), [112.3994, 118.9229, 119.2692], atol=0.02)
    np.testing.assert_array_equal(out[10, 20], [96, 99, 91])
    stats = METHOD.estimate(_cast_fixture(), **METHOD.defaults())
    np.testing.assert_allclose(stats["compensation"], [0.4507, 0.0], atol=2e-4)


def test_red_compensation_raises_the_red_mean_of_a_cast_image():
    img = _cast_fixture()
    out_on = clearwater.enhance(img, red=1.2).astype(np.float64)
    out_off = clearwater.enhance(img, red=0.0).astype(np.float64)
    # with compensation the stretched red channel is brought from green, not noise alone
    assert (
        np.corrcoef(out_on[..., 0].ravel(), img[..., 1].ravel())[0, 1]
        > np.corrcoef(out_off[..., 0].ravel(), img[..., 1].ravel())[0, 1]
    )


def test_lamp_compensation_engages_on_a_lamp_lit_frame_only():
    lamp = METHOD.estimate(_lamp_fixture(), **METHOD.defaults())["lamp_gain"]
    even = METHOD.estimate(_cast_fixture(), **METHOD.defaults())["lamp_gain"]
    np.testing.assert_array_equal(even, np.ones_like(even))
    assert lamp.max() > 1.5 and lamp.min() < 1.0  # corners lifted, hot spot lowered
    off = METHOD.estimate(_lamp_fixture(), **{**METHOD.defaults(), "lamp": 0.0})["lamp_gain"]
    np.testing.assert_array_equal(off, np.ones_like(off))


def test_estimate_returns_the_declared_statistics():
    stats = METHOD.estimate(_cast_fixture(), **METHOD.defaults())
    assert {k: v.shape for k, v in stats.items()} == cw.STAT_KEYS
    assert np.all(stats["low"] <= stats["high"])


def test_render_rejects_missing_statistics_with_a_clear_message():
    stats = METHOD.estimate(_cast_fixture(), **METHOD.defaults())
    del stats["low"]
    with pytest.raises(ValueError, match="'low'"):
        METHOD.render(_cast_fixture(), stats, **METHOD.defaults())


def test_unknown_parameter_is_rejected():
    with pytest.raises(ValueError, match="no parameter 'gama'"):
        clearwater.enhance(_cast_fixture(), gama=1.0)


def test_small_copy_equals_an_area_average_in_float():
    x = np.random.default_rng(3).random((96, 160, 3))
    small = cw._small(x, 40)
    np.testing.assert_allclose(small, cv2.resize(x, (40, 24), interpolation=cv2.INTER_AREA), atol=1e-12)


@pytest.mark.parametrize("fixture", [_cast_fixture, _lamp_fixture])
def test_fast_path_matches_reference_on_synthetic_frames(fixture):
    img = fixture()
    fast = clearwater.enhance(img)
    ref = clearwater.enhance(img, reference=True)
    assert psnr(fast, ref) >= 40.0


def test_stream_enhancer_runs_with_smoothed_statistics():
    frames = [_cast_fixture(), np.clip(_cast_fixture().astype(int) + 6, 0, 255).astype(np.uint8)]
    stream = StreamEnhancer("clearwater", time_constant=0.5, fps=10.0)
    outs = [stream.process(f) for f in frames]
    assert all(o.shape == frames[0].shape and o.dtype == np.uint8 for o in outs)
    single = METHOD.estimate(frames[1], **METHOD.defaults())
    # the smoothed low limits lie between the first frame's and the second frame's own
    first = METHOD.estimate(frames[0], **METHOD.defaults())
    lo = np.minimum(first["low"], single["low"]) - 1e-12
    hi = np.maximum(first["low"], single["low"]) + 1e-12
    assert np.all((stream.state["low"] >= lo) & (stream.state["low"] <= hi))


REAL_IMAGES = [
    "lsui_test_sample/raw/100.jpg",
    "lsui_test_sample/raw/25.jpg",
    "uieb_t90_subset/raw/807.png",
    "oceandark_lowlight/raw/10.jpg",
    "uieb_challenging60/raw",
]


@pytest.mark.parametrize("rel", REAL_IMAGES)
def test_fast_path_reaches_40db_against_reference_on_real_images(datasets, rel):
    path = datasets / rel
    if path.is_dir():
        path = sorted(path.iterdir())[0]
    if not path.is_file():
        pytest.skip(f"{path} not found")
    img = np.ascontiguousarray(cv2.imread(str(path))[:, :, ::-1])
    fast = clearwater.enhance(img)
    ref = clearwater.enhance(img, reference=True)
    assert psnr(fast, ref) >= 40.0


def test_parameter_defaults_live_only_in_the_declared_params():
    # a second default beside the Param could drift from it; the paths take every
    # parameter from the resolved values
    import inspect

    declared = METHOD.defaults()
    for fn in (cw._estimate, cw._render, cw._reference):
        names = [name for name in inspect.signature(fn).parameters if name in declared]
        assert names, fn.__name__
        for name in names:
            default = inspect.signature(fn).parameters[name].default
            assert default is inspect.Parameter.empty, f"{fn.__name__}({name}={default!r}) repeats the Param default"
