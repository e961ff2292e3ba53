"""``clearwater-net``: the image contract, the fast path against its float64 reference, streams, threads."""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method
from clearwater.metrics import psnr
from clearwater.stream.enhancer import StreamEnhancer

NAME = "clearwater-net"
DATASETS = Path(__file__).resolve().parents[3] / "shared" / "datasets"


def underwater(h: int = 90, w: int = 120, seed: int = 0) -> np.ndarray:
    """A synthetic cyan-cast scene lit by a lamp: texture, a hot spot and dark corners."""
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:h, 0:w] / np.array([h, w])[:, None, None]
    texture = 0.5 + 0.3 * np.sin(17 * u + 5 * v) * np.cos(11 * v) + rng.normal(0, 0.03, (h, w))
    light = np.exp(-((u - 0.55) ** 2 + (v - 0.4) ** 2) / 0.08)
    img = texture[..., None] * light[..., None] * np.array([0.35, 0.8, 0.9]) + np.array([0.02, 0.08, 0.1])
    return np.clip(np.rint(img * 255), 0, 255).astype(np.uint8)


EDGE_CASES = {
    "black": np.zeros((16, 12, 3), np.uint8),
    "flat": np.full((16, 12, 3), 97, np.uint8),
    "white": np.full((9, 11, 3), 255, np.uint8),
    "one_pixel": np.array([[[30, 140, 200]]], np.uint8),
    "seven_by_five": np.random.default_rng(7).integers(0, 256, (7, 5, 3), dtype=np.uint8),
    "saturated_primaries": np.dstack([np.full((6, 8), 255), np.zeros((6, 8)), np.full((6, 8), 255)]).astype(np.uint8),
}


def test_registered_with_citation_and_valid_defaults():
    m = get_method(NAME)
    assert NAME in clearwater.methods() and "Gharbi" in m.citation
    for p in m.params:
        assert p.check(p.default) == p.default


@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
def test_shape_and_dtype_preserved(dtype):
    img = underwater()
    x = img if dtype == np.uint8 else (img / 255.0).astype(dtype)
    out = clearwater.enhance(x, NAME)
    assert out.shape == x.shape and out.dtype == x.dtype
    gray = clearwater.enhance(x[..., 1], NAME)
    assert gray.shape == x.shape[:2] and gray.dtype == x.dtype


@pytest.mark.parametrize("case", list(EDGE_CASES))
def test_edge_cases_are_finite_and_in_range(case):
    img = EDGE_CASES[case]
    m = get_method(NAME)
    out = clearwater.enhance(img, NAME)
    assert out.shape == img.shape and out.dtype == np.uint8
    ref = m.reference(img / 255.0, **m.defaults())
    assert np.all(np.isfinite(ref)) and ref.min() >= 0.0 and ref.max() <= 1.0
    for key, value in m.estimate(img, **m.defaults()).items():
        assert np.all(np.isfinite(value)), key


def test_does_not_write_to_its_input_and_takes_read_only_buffers():
    img = underwater()
    buffer = img.tobytes()
    frame = np.frombuffer(buffer, np.uint8).reshape(img.shape)
    assert not frame.flags.writeable
    out = clearwater.enhance(frame, NAME)
    np.testing.assert_array_equal(out, clearwater.enhance(img.copy(), NAME))
    assert frame.tobytes() == buffer


def test_enhancing_changes_a_cast_scene():
    img = underwater()
    out = clearwater.enhance(img, NAME)
    assert np.abs(out.astype(int) - img).mean() > 3  # it does something


def test_fast_path_within_40_db_of_the_float64_reference_on_a_synthetic_scene():
    img = underwater(360, 480)
    fast = clearwater.enhance(img, NAME)
    ref = clearwater.enhance(img, NAME, reference=True)
    assert psnr(fast, ref) >= 40.0


@pytest.mark.parametrize("rel", ["oceandark_lowlight/raw", "uieb_challenging60/raw", "lsui_test_sample/raw"])
def test_fast_path_within_40_db_of_the_reference_on_real_images(rel):
    folder = DATASETS / rel
    if not folder.is_dir():
        pytest.skip(f"{folder} is not here")
    for path in sorted(folder.iterdir())[:3]:
        img = clearwater.read_image(path)
        assert psnr(clearwater.enhance(img, NAME), clearwater.enhance(img, NAME, reference=True)) >= 40.0, path


def test_same_bytes_with_one_or_two_threads():
    img = underwater(720, 1280)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = clearwater.enhance(img, NAME)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = clearwater.enhance(img, NAME)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one, two)


def test_stream_smooths_the_transform_and_a_still_scene_matches_one_image():
    img = underwater()
    still = StreamEnhancer(NAME, time_constant=0.5)
    for _ in range(3):
        out = still.process(img)
    np.testing.assert_array_equal(out, clearwater.enhance(img, NAME))
    moving = StreamEnhancer(NAME, time_constant=1.0, scene_cut=1.0)
    moving.process(img)
    first = {k: v.copy() for k, v in moving.state.items()}
    moving.process(np.ascontiguousarray(img[:, ::-1] // 2))
    single = get_method(NAME).estimate(np.ascontiguousarray(img[:, ::-1] // 2))
    for key in first:  # the smoothed transform lies between the previous one and the new frame's own
        low = np.minimum(first[key], single[key]) - 1e-9
        high = np.maximum(first[key], single[key]) + 1e-9
        assert np.all((moving.state[key] >= low) & (moving.state[key] <= high)), key
