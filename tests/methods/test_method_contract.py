"""The image contract every registered method keeps, parametrised over ``clearwater.methods()``.

A method added to the registry is covered here with no new test code. Each method:
registered with a citation and defaults inside their declared ranges, shape and dtype
preserved (uint8, float32, float64 and gray), deterministic, its input never written
(read-only and ``frombuffer`` frames included), finite and in range on synthetic edge
cases (fast path, reference path and statistics), statistics that the stream layer can
smooth, the fast path consistent with ``enhance``, an unknown parameter named, flat
frames kept flat, and a visible change on a real green-cast image.

Checks that hold only for some methods are kept as explicit exceptions below, each
with its reason: the flat frames returned exactly (``KEEP_FLAT``), white patch's own
behaviour, the regression means recorded per method, and the fast path's PSNR floor
against the float64 reference.

Flat frames: a flat frame holds no contrast to stretch and no colour cast to estimate
beyond its own level, so a method has nothing to act on: the result must stay flat and
near the level it came in at. "Near" is ``FLAT_TOLERANCE`` 8-bit levels, one sixteenth
of the range: at mid-grey 16 levels are about 6 CIELAB L* units (sRGB 128 -> L* 53.6,
144 -> L* 59.8), the size of a deliberate global tone curve (a gamma near 1.1 moves
mid-grey by ~10 levels), while the failures this guards against moved black to 110 and
mid-grey to 226. "Flat" is every channel spanning at most ``FLAT_SPREAD`` levels across
the frame: one level for the final rounding, one for a filter's border handling.
"""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method
from clearwater.stream import StreamEnhancer

METHODS = clearwater.methods()

#: Largest change of a flat frame's level, in 8-bit levels (see the module docstring).
FLAT_TOLERANCE = 16
#: Largest spread of one channel across a flat frame's output, in 8-bit levels.
FLAT_SPREAD = 2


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


def fixture_48x40() -> np.ndarray:
    """Deterministic synthetic underwater-like frame: weak red, cyan gradient, four objects."""
    h, w = 40, 48
    v, u = np.mgrid[0:h, 0:w] / np.array([h - 1, w - 1])[:, None, None]
    r = 0.05 + 0.15 * u * v
    g = 0.40 + 0.30 * (1 - v) + 0.04 * np.sin(9 * u)
    b = 0.50 + 0.25 * (1 - v) * (1 - u)
    img = np.stack([r, g, b], axis=-1)
    img[6:16, 6:18] = (0.45, 0.35, 0.25)  # a brown object
    img[22:34, 26:42] = (0.80, 0.88, 0.85)  # a bright, nearly white one
    img[28:36, 4:12] = (0.03, 0.10, 0.12)  # a dark one
    img[3:8, 34:44] = (0.25, 0.55, 0.30)  # a green one
    return np.clip(np.rint(img * 255), 0, 255).astype(np.uint8)


def _textured(h: int = 40, w: int = 56) -> np.ndarray:
    """A smooth, bluish, low-contrast frame: something every method changes."""
    yy, xx = np.mgrid[0:h, 0:w]
    base = np.stack([40 + 30 * xx / w, 90 + 40 * yy / h, 120 + 50 * (xx + yy) / (w + h)], axis=-1)
    noise = np.random.default_rng(7).normal(0, 4, (h, w, 3))
    return np.clip(np.rint(base + noise), 0, 255).astype(np.uint8)


FIXTURES = {"32x24": fixture_32x24, "48x40": fixture_48x40}


def edge_cases() -> dict[str, np.ndarray]:
    rng7, rng11 = np.random.default_rng(7), np.random.default_rng(11)
    sat = np.zeros((6, 8, 3), np.uint8)
    sat[..., 2] = 255
    sat[:3, :, 0] = 255
    noise_a = rng7.integers(0, 256, (7, 5, 3), dtype=np.uint8)
    noise_b = rng11.integers(0, 256, (7, 5, 3), dtype=np.uint8)
    no_red = np.dstack([np.zeros((10, 14), np.uint8), rng11.integers(60, 200, (10, 14, 2), dtype=np.uint8)])
    return {
        "black": np.zeros((16, 12, 3), np.uint8),
        "flat": np.full((16, 12, 3), 97, np.uint8),
        "one_pixel": np.array([[[30, 140, 200]]], np.uint8),
        "seven_by_five": noise_a,
        "seven_by_five_b": noise_b,
        "saturated": np.full((9, 11, 3), 255, np.uint8),
        "saturated_primaries": sat,
        "no_red": no_red,
    }


#: The baseline methods: no literature behind them (citation "-") and, for ``identity``,
#: no change to the image by design; held to the reverse of those two checks instead.
BASELINES = ("identity",)


@pytest.mark.parametrize("name", METHODS)
def test_method_is_registered_with_citation_and_valid_defaults(name):
    m = get_method(name)
    assert m.name == name
    if name in BASELINES:
        assert m.citation == "-"
    else:
        assert len(m.citation) > 20 and m.citation != "-"
    if name in FAST_VS_REFERENCE_DB:
        assert m.reference is not None  # its fast path is held to this float64 reference
    for p in m.params:
        assert p.check(p.default) == p.default  # every default lies in its declared range


@pytest.mark.parametrize("fixture", FIXTURES)
@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
@pytest.mark.parametrize("name", METHODS)
def test_shape_and_dtype_preserved(name, dtype, fixture):
    img = FIXTURES[fixture]()
    x = img if dtype == np.uint8 else (img / 255.0).astype(dtype)
    out = clearwater.enhance(x, name)
    assert out.shape == x.shape and out.dtype == x.dtype
    gray = clearwater.enhance(x[..., 1], name)
    assert gray.shape == x.shape[:2] and gray.dtype == x.dtype
    if get_method(name).reference is not None:
        ref = clearwater.enhance(x, name, reference=True)
        assert ref.shape == x.shape and ref.dtype == x.dtype


@pytest.mark.parametrize("fixture", FIXTURES)
@pytest.mark.parametrize("name", METHODS)
def test_deterministic_and_input_untouched(name, fixture):
    img = FIXTURES[fixture]()
    before = img.copy()
    a = clearwater.enhance(img, name)
    b = clearwater.enhance(img.copy(), name)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(img, before)
    if get_method(name).reference is not None:
        x = img / 255.0
        np.testing.assert_array_equal(
            clearwater.enhance(x, name, reference=True), clearwater.enhance(x, name, reference=True)
        )
        np.testing.assert_array_equal(x, before / 255.0)


@pytest.mark.parametrize("reference", [False, True], ids=["fast", "reference"])
@pytest.mark.parametrize("method", METHODS)
def test_read_only_and_frombuffer_frames_work_and_are_not_written(method, reference):
    frame = _textured()
    keep = frame.copy()
    frame.setflags(write=False)
    out = clearwater.enhance(frame, method=method, reference=reference)
    assert out.shape == frame.shape and out.dtype == np.uint8
    np.testing.assert_array_equal(frame, keep)
    # what ROS messages and bag readers hand over: a view of immutable bytes
    buffered = np.frombuffer(keep.tobytes(), np.uint8).reshape(keep.shape)
    np.testing.assert_array_equal(clearwater.enhance(buffered, method=method, reference=reference), out)
    if not reference:  # the stream layer (video, ROS, bags) hands the method the frame itself
        np.testing.assert_array_equal(StreamEnhancer(method, smoothing=False).process(buffered), out)
        np.testing.assert_array_equal(frame, keep)


@pytest.mark.parametrize("method", METHODS)
def test_writable_input_is_left_unchanged(method):
    frame = _textured()
    keep = frame.copy()
    clearwater.enhance(frame, method=method)
    np.testing.assert_array_equal(frame, keep)
    for dtype, reference in ((np.float32, False), (np.float64, True)):
        as_float = keep.astype(dtype) / 255.0
        keep_float = as_float.copy()
        clearwater.enhance(as_float, method=method, reference=reference)
        np.testing.assert_array_equal(as_float, keep_float)


@pytest.mark.parametrize("case", list(edge_cases()))
@pytest.mark.parametrize("name", METHODS)
def test_edge_cases_finite_and_in_range(name, case):
    img = edge_cases()[case]
    out = clearwater.enhance(img, name)
    assert out.shape == img.shape and out.dtype == np.uint8
    f = clearwater.enhance((img / 255.0).astype(np.float32), name)
    assert np.all(np.isfinite(f)) and f.min() >= 0.0 and f.max() <= 1.0
    m = get_method(name)
    if m.reference is not None:
        r = m.reference(img / 255.0, **m.defaults())
        assert r.shape == img.shape and np.all(np.isfinite(r)) and r.min() >= 0.0 and r.max() <= 1.0
    for key, value in m.estimate(img, **m.defaults()).items():
        assert np.all(np.isfinite(np.asarray(value, dtype=np.float64))), key


@pytest.mark.parametrize(
    ("level", "shape"),
    [(0, (24, 32)), (255, (24, 32)), (128, (24, 32)), (0, (1, 1)), (255, (1, 1)), (128, (1, 1))],
    ids=["black", "white", "mid-grey", "1x1-black", "1x1-white", "1x1-mid-grey"],
)
@pytest.mark.parametrize("method", METHODS)
def test_flat_frame_stays_flat_and_near_its_level(method, level, shape):
    frame = np.full((*shape, 3), level, np.uint8)
    frame.setflags(write=False)
    out = clearwater.enhance(frame, method=method).astype(int)
    spread = out.max(axis=(0, 1)) - out.min(axis=(0, 1))
    assert spread.max() <= FLAT_SPREAD, f"{method}: flat {level} came out with channel spreads {spread.tolist()}"
    worst = int(np.abs(out - level).max())
    assert worst <= FLAT_TOLERANCE, (
        f"{method}: flat {level} came out at {out.reshape(-1, 3).mean(axis=0).round(1).tolist()} "
        f"(off by {worst} > {FLAT_TOLERANCE} levels)"
    )


#: Methods for which black, flat gray and white images have nothing to correct and must
#: come back unchanged to within one level. Excluded by design: CLAHE redistributes a
#: flat histogram, white patch takes the brightest value as white (tested on its own
#: below); the methods outside this list are held to the looser flat-frame bound above.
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
def test_flat_images_unchanged(name, level):
    img = np.full((10, 14, 3), level, np.uint8)
    out = clearwater.enhance(img, name)
    np.testing.assert_allclose(out.astype(int), level, atol=1)


def test_white_patch_maps_the_brightest_value_to_white():
    img = np.full((4, 5, 3), (97, 60, 200), np.uint8)
    img[0, 0] = (40, 20, 100)  # one darker pixel: the rest is the brightest patch
    out = clearwater.enhance(img, "white-patch")
    np.testing.assert_array_equal(out[1:], 255)


def test_white_patch_keeps_a_flat_frame_it_has_no_patch_in():
    # every pixel as bright as the rest: no patch stands out as the white
    img = np.full((4, 5, 3), (97, 60, 200), np.uint8)
    np.testing.assert_array_equal(clearwater.enhance(img, "white-patch"), img)


@pytest.mark.parametrize("name", METHODS)
def test_render_with_own_stats_equals_enhance(name):
    m = get_method(name)
    img = fixture_32x24()
    params = m.defaults()
    out = m.render(img, m.estimate(img, **params), **params)
    np.testing.assert_array_equal(out, clearwater.enhance(img, name))


@pytest.mark.parametrize("name", METHODS)
def test_stream_smooths_statistics_between_alternating_frames(name):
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


@pytest.mark.parametrize("name", METHODS)
def test_stream_first_frame_is_enhance_and_then_smooths(name):
    img = fixture_48x40()
    first = clearwater.enhance(img, name)
    s = StreamEnhancer(name, time_constant=1.0, fps=30.0)
    np.testing.assert_array_equal(s.process(img), first)  # the first frame uses its own statistics
    brighter = np.clip(img.astype(np.int16) + 40, 0, 255).astype(np.uint8)
    smoothed = s.process(brighter)
    assert smoothed.shape == img.shape and smoothed.dtype == np.uint8
    m = get_method(name)
    own = m.estimate(brighter, **m.defaults())
    old = m.estimate(img, **m.defaults())
    # the smoothed statistics lie between the two frames' own statistics
    for key, value in (s.state or {}).items():
        lo = np.minimum(old[key], own[key]) - 1e-9
        hi = np.maximum(old[key], own[key]) + 1e-9
        assert np.all((np.asarray(value) >= lo) & (np.asarray(value) <= hi)), key


@pytest.mark.parametrize("name", METHODS)
def test_unknown_parameter_is_named(name):
    with pytest.raises(ValueError, match="no parameter 'bogus'"):
        clearwater.enhance(fixture_32x24(), name, bogus=1.0)


@pytest.mark.parametrize("name", METHODS)
def test_runs_on_a_real_image(name, datasets):
    from clearwater.io.image import read_image

    img = read_image(datasets / "u45" / "raw" / "1.png")
    out = clearwater.enhance(img, name)
    assert out.shape == img.shape and out.dtype == np.uint8
    if name in BASELINES:
        np.testing.assert_array_equal(out, img)  # the raw input, for comparison
    else:
        assert np.abs(out.astype(int) - img).mean() > 2.0  # it did something to a green-cast image


#: Per-channel means (0..255) of each method's fast path on ``fixture_32x24``, recorded
#: after the outputs were inspected by eye on real images. Recorded per method: a new
#: method adds its row once its output has been checked.
REGRESSION_MEANS_32X24 = {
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


@pytest.mark.parametrize("name", REGRESSION_MEANS_32X24)
def test_regression_means_on_fixture_32x24(name):
    out = clearwater.enhance(fixture_32x24(), name)
    means = out.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(means, REGRESSION_MEANS_32X24[name], atol=0.1)


#: Per-channel means (0..255) of the fast path on fixture_48x40, recorded at commit time
#: after checking the outputs by eye (fusion2012: mild stretch, cyan kept; fusion2018:
#: gray world, the white patch turns pink from the red compensation; retinex-fu2014:
#: nearly equal channel means near 104, dark patch dark red; udcp: darker water, white patch
#: white; ibla: mild restoration, brown patch redder).
REGRESSION_MEANS_48X40 = {
    "fusion2012": [51.4885, 150.0818, 149.2938],
    "fusion2018": [86.8219, 92.4068, 97.9484],
    "retinex-fu2014": [102.3573, 104.6302, 104.9641],
    "udcp": [62.2016, 129.1641, 130.3833],
    "ibla": [69.2964, 140.9432, 140.3042],
}


@pytest.mark.parametrize("name", REGRESSION_MEANS_48X40)
def test_regression_means_on_fixture_48x40(name):
    out = clearwater.enhance(fixture_48x40(), name)
    np.testing.assert_allclose(out.reshape(-1, 3).mean(axis=0), REGRESSION_MEANS_48X40[name], atol=0.05)


#: Fast path against the float64 reference on fixture_48x40: PSNR floor (dB). Measured
#: when recorded: fusion2012 37.94 (its fast path filters and converts to L*a*b* in
#: 8 bits), fusion2018 63.78, retinex-fu2014 52.87, udcp 49.69 (float32), ibla
#: identical (inf); each floor sits about 1 dB below (3 dB for fusion2018; ibla's
#: 47 dB leaves room for float32 rounding on other platforms). Recorded per method,
#: since each fast path departs from its reference by its own design.
FAST_VS_REFERENCE_DB = {"fusion2012": 37.0, "fusion2018": 60.0, "retinex-fu2014": 51.5, "udcp": 48.5, "ibla": 47.0}


@pytest.mark.parametrize("name", FAST_VS_REFERENCE_DB)
def test_fast_path_close_to_reference(name):
    img = fixture_48x40()
    fast = clearwater.enhance(img, name).astype(np.float64)
    ref = clearwater.enhance(img, name, reference=True).astype(np.float64)
    mse = float(np.mean((fast - ref) ** 2))
    psnr = np.inf if mse == 0.0 else 10.0 * np.log10(255.0**2 / mse)
    assert psnr >= FAST_VS_REFERENCE_DB[name]
