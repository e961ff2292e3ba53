"""The image contract for the literature methods of colour constancy, histograms, Retinex and two priors.

Each method: shape and dtype preserved, deterministic, finite and in range on the
synthetic edge cases, statistics that the stream layer can smooth, and the fast path
consistent with ``enhance``.
"""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method
from clearwater.stream.enhancer import StreamEnhancer

LIT_A = (
    "gray-world",
    "white-patch",
    "shades-of-gray",
    "simplest-color-balance",
    "histogram-equalization",
    "clahe-rgb",
    "clahe-lab",
    "clahe-mix",
    "icm",
    "ucm",
    "lab-gray-world",
    "rghs",
    "msrcr",
    "zhang2017",
    "red-channel-prior",
    "ulap",
)


def fixture_32x24() -> np.ndarray:
    """A deterministic synthetic underwater-like image: cyan cast, gradients, a few objects."""
    h, w = 24, 32
    v, u = np.mgrid[0:h, 0:w] / np.array([h - 1, w - 1])[:, None, None]
    r = 0.08 + 0.25 * u * (1 - v)
    g = 0.35 + 0.35 * v + 0.05 * np.sin(7 * u)
    b = 0.45 + 0.3 * (1 - v) * u
    img = np.stack([r, g, b], axis=-1)
    img[4:10, 5:12] = (0.55, 0.3, 0.2)  # a reddish object
    img[14:20, 18:27] = (0.9, 0.92, 0.88)  # a bright, nearly white one
    img[2:5, 24:30] = (0.02, 0.05, 0.06)  # a dark one
    return np.clip(np.rint(img * 255), 0, 255).astype(np.uint8)


def edge_cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    sat = np.zeros((6, 8, 3), np.uint8)
    sat[..., 2] = 255
    sat[:3, :, 0] = 255
    return {
        "black": np.zeros((16, 12, 3), np.uint8),
        "flat": np.full((16, 12, 3), 97, np.uint8),
        "one_pixel": np.array([[[30, 140, 200]]], np.uint8),
        "seven_by_five": rng.integers(0, 256, (7, 5, 3), dtype=np.uint8),
        "saturated": np.full((9, 11, 3), 255, np.uint8),
        "saturated_primaries": sat,
    }


@pytest.mark.parametrize("name", LIT_A)
def test_litA_method_is_registered_with_citation(name):
    m = get_method(name)
    assert m.name == name
    assert name in clearwater.methods()
    assert len(m.citation) > 20 and m.citation != "-"
    for p in m.params:
        assert p.check(p.default) == p.default  # every default lies in its declared range


@pytest.mark.parametrize("name", LIT_A)
@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
def test_litA_shape_and_dtype_preserved(name, dtype):
    img = fixture_32x24()
    x = img if dtype == np.uint8 else (img / 255.0).astype(dtype)
    out = clearwater.enhance(x, name)
    assert out.shape == x.shape
    assert out.dtype == x.dtype
    gray = clearwater.enhance(x[..., 1], name)
    assert gray.shape == x.shape[:2] and gray.dtype == x.dtype


@pytest.mark.parametrize("name", LIT_A)
def test_litA_deterministic(name):
    img = fixture_32x24()
    a = clearwater.enhance(img, name)
    b = clearwater.enhance(img.copy(), name)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", LIT_A)
def test_litA_does_not_modify_its_input(name):
    img = fixture_32x24()
    before = img.copy()
    clearwater.enhance(img, name)
    np.testing.assert_array_equal(img, before)


@pytest.mark.parametrize("case", list(edge_cases()))
@pytest.mark.parametrize("name", LIT_A)
def test_litA_edge_cases_finite_and_in_range(name, case):
    img = edge_cases()[case]
    out = clearwater.enhance(img, name)
    assert out.shape == img.shape and out.dtype == np.uint8
    f = clearwater.enhance((img / 255.0).astype(np.float32), name)
    assert np.all(np.isfinite(f)) and f.min() >= 0.0 and f.max() <= 1.0
    m = get_method(name)
    ref = m.reference
    if ref is not None:
        r = ref(img / 255.0, **m.defaults())
        assert r.shape == img.shape and np.all(np.isfinite(r)) and r.min() >= 0.0 and r.max() <= 1.0
    stats = m.estimate(img, **m.defaults())
    for key, value in stats.items():
        assert np.all(np.isfinite(np.asarray(value, dtype=np.float64))), key


#: Methods for which black, flat gray and white images have nothing to correct and must
#: come back unchanged. Excluded by design: CLAHE redistributes a flat histogram, and
#: white patch takes the brightest value as white (tested on its own below).
KEEP_FLAT = (
    "gray-world",
    "shades-of-gray",
    "simplest-color-balance",
    "histogram-equalization",
    "icm",
    "ucm",
    "lab-gray-world",
    "rghs",
    "msrcr",
    "zhang2017",
    "red-channel-prior",
    "ulap",
)


@pytest.mark.parametrize("level", [0, 97, 255])
@pytest.mark.parametrize("name", KEEP_FLAT)
def test_litA_flat_images_unchanged(name, level):
    img = np.full((10, 14, 3), level, np.uint8)
    out = clearwater.enhance(img, name)
    np.testing.assert_allclose(out.astype(int), level, atol=1)


def test_litA_white_patch_maps_the_brightest_value_to_white():
    img = np.full((4, 5, 3), (97, 60, 200), np.uint8)
    img[0, 0] = (40, 20, 100)  # one darker pixel: the rest is the brightest patch
    out = clearwater.enhance(img, "white-patch")
    np.testing.assert_array_equal(out[1:], 255)


def test_litA_white_patch_keeps_a_flat_frame_it_has_no_patch_in():
    # every pixel as bright as the rest: no patch stands out as the white
    img = np.full((4, 5, 3), (97, 60, 200), np.uint8)
    np.testing.assert_array_equal(clearwater.enhance(img, "white-patch"), img)


@pytest.mark.parametrize("name", LIT_A)
def test_litA_render_with_own_stats_equals_enhance(name):
    m = get_method(name)
    img = fixture_32x24()
    params = m.defaults()
    out = m.render(img, m.estimate(img, **params), **params)
    np.testing.assert_array_equal(out, clearwater.enhance(img, name))


@pytest.mark.parametrize("name", LIT_A)
def test_litA_stream_smooths_statistics_between_frames(name):
    """Two alternating frames: with smoothing, the state lies strictly between their stats."""
    m = get_method(name)
    a = fixture_32x24()
    b = np.clip(a.astype(int) + np.array([40, -30, 10]), 0, 255).astype(np.uint8)
    sa, sb = m.estimate(a, **m.defaults()), m.estimate(b, **m.defaults())
    s = StreamEnhancer(name, time_constant=1.0, fps=30.0, scene_cut=1.0)
    out = [s.process(f) for f in (a, b, b)]
    assert all(o.shape == a.shape and o.dtype == np.uint8 for o in out)
    if not sa:
        assert s.state is None  # local method: nothing to smooth
        return
    moved = False
    for key in sa:
        lo = np.minimum(sa[key], sb[key]) - 1e-9
        hi = np.maximum(sa[key], sb[key]) + 1e-9
        assert np.all((s.state[key] >= lo) & (s.state[key] <= hi)), key
        moved |= bool(np.any(np.abs(s.state[key] - sa[key]) > 1e-12))
    assert moved


#: Per-channel means (0..255) of each method on ``fixture_32x24``, recorded after the
#: outputs were inspected by eye on real images.
REGRESSION_MEANS = {
    "gray-world": (92.507, 107.764, 107.694),
    "white-patch": (60.497, 147.797, 150.904),
    "shades-of-gray": (57.734, 129.065, 132.572),
    "simplest-color-balance": (56.171, 141.507, 143.434),
    "histogram-equalization": (128.724, 126.525, 128.609),
    "clahe-rgb": (105.064, 159.215, 145.368),
    "clahe-lab": (88.104, 163.896, 160.514),
    "clahe-mix": (88.141, 153.092, 142.167),
    "icm": (46.137, 146.366, 148.647),
    "ucm": (111.529, 133.259, 141.625),
    "lab-gray-world": (116.040, 123.128, 123.241),
    "rghs": (33.587, 142.473, 144.980),
    "msrcr": (148.310, 153.943, 154.299),
    "zhang2017": (73.165, 194.973, 198.415),
    "red-channel-prior": (63.246, 125.543, 138.383),
    "ulap": (118.874, 200.694, 193.572),
}


@pytest.mark.parametrize("name", LIT_A)
def test_litA_regression_means_on_fixture(name):
    out = clearwater.enhance(fixture_32x24(), name)
    means = out.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(means, REGRESSION_MEANS[name], atol=0.1)


@pytest.mark.parametrize("name", LIT_A)
def test_litA_runs_on_a_real_image(name, datasets):
    from clearwater.io.image import read_image

    img = read_image(datasets / "u45" / "raw" / "1.png")
    out = clearwater.enhance(img, name)
    assert out.shape == img.shape and out.dtype == np.uint8
    assert np.abs(out.astype(int) - img).mean() > 2.0  # it did something to a green-cast image
