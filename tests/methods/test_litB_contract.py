"""The image contract for the literature methods of fusion, Retinex and dehazing: fusion2012,
fusion2018, retinex-fu2014, udcp, ibla.

Each method: registered with a citation, shape and dtype preserved, deterministic,
input untouched, finite and in range on synthetic edge cases (fast path, reference
path and statistics), the fast path close to its float64 reference, a regression
value on a small deterministic fixture, and the statistics usable by the stream layer.
"""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method
from clearwater.stream.enhancer import StreamEnhancer

LIT_B = ("fusion2012", "fusion2018", "retinex-fu2014", "udcp", "ibla")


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


def edge_cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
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
        "no_red": np.dstack([np.zeros((10, 14), np.uint8), rng.integers(60, 200, (10, 14, 2), dtype=np.uint8)]),
    }


#: Per-channel means (0..255) of the fast path on fixture_48x40, recorded at commit time
#: after checking the outputs by eye (fusion2012: mild stretch, cyan kept; fusion2018:
#: gray world, the white patch turns pink from the red compensation; retinex-fu2014:
#: nearly equal channel means near 104, dark patch dark red; udcp: darker water, white patch
#: white; ibla: mild restoration, brown patch redder).
REGRESSION_MEANS = {
    "fusion2012": [51.4885, 150.0818, 149.2938],
    "fusion2018": [86.8219, 92.4068, 97.9484],
    "retinex-fu2014": [102.3573, 104.6302, 104.9641],
    "udcp": [62.2016, 129.1641, 130.3833],
    "ibla": [69.2964, 140.9432, 140.3042],
}

#: Fast path against the float64 reference on fixture_48x40: PSNR floor (dB). Measured
#: when recorded: fusion2012 37.94 (its fast path filters and converts to L*a*b* in
#: 8 bits), fusion2018 63.78, retinex-fu2014 52.87, udcp 49.69 (float32), ibla
#: identical (inf); each floor sits about 1 dB below (3 dB for fusion2018; ibla's
#: 47 dB leaves room for float32 rounding on other platforms).
FAST_VS_REFERENCE_DB = {"fusion2012": 37.0, "fusion2018": 60.0, "retinex-fu2014": 51.5, "udcp": 48.5, "ibla": 47.0}


@pytest.mark.parametrize("name", LIT_B)
def test_litB_method_is_registered_with_citation(name):
    m = get_method(name)
    assert m.name == name
    assert name in clearwater.methods()
    assert len(m.citation) > 20 and m.citation != "-"
    assert m.reference is not None
    for p in m.params:
        assert p.check(p.default) == p.default  # every default lies in its declared range


@pytest.mark.parametrize("name", LIT_B)
@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
def test_litB_shape_and_dtype_preserved(name, dtype):
    img = fixture_48x40()
    x = img if dtype == np.uint8 else (img / 255.0).astype(dtype)
    out = clearwater.enhance(x, name)
    assert out.shape == x.shape and out.dtype == x.dtype
    ref = clearwater.enhance(x, name, reference=True)
    assert ref.shape == x.shape and ref.dtype == x.dtype
    gray = clearwater.enhance(x[..., 1], name)
    assert gray.shape == x.shape[:2] and gray.dtype == x.dtype


@pytest.mark.parametrize("name", LIT_B)
def test_litB_deterministic_and_input_untouched(name):
    img = fixture_48x40()
    before = img.copy()
    a = clearwater.enhance(img, name)
    b = clearwater.enhance(img.copy(), name)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(img, before)
    x = img / 255.0
    np.testing.assert_array_equal(
        clearwater.enhance(x, name, reference=True), clearwater.enhance(x, name, reference=True)
    )
    np.testing.assert_array_equal(x, before / 255.0)


@pytest.mark.parametrize("case", list(edge_cases()))
@pytest.mark.parametrize("name", LIT_B)
def test_litB_edge_cases_finite_and_in_range(name, case):
    img = edge_cases()[case]
    out = clearwater.enhance(img, name)
    assert out.shape == img.shape and out.dtype == np.uint8
    f = clearwater.enhance((img / 255.0).astype(np.float32), name)
    assert np.all(np.isfinite(f)) and f.min() >= 0.0 and f.max() <= 1.0
    m = get_method(name)
    r = m.reference(img / 255.0, **m.defaults())
    assert r.shape == img.shape and np.all(np.isfinite(r)) and r.min() >= 0.0 and r.max() <= 1.0
    for key, value in m.estimate(img, **m.defaults()).items():
        assert np.all(np.isfinite(np.asarray(value, dtype=np.float64))), key


@pytest.mark.parametrize("name", LIT_B)
def test_litB_regression_means_on_fixture(name):
    out = clearwater.enhance(fixture_48x40(), name)
    np.testing.assert_allclose(out.reshape(-1, 3).mean(axis=0), REGRESSION_MEANS[name], atol=0.05)


@pytest.mark.parametrize("name", LIT_B)
def test_litB_fast_path_close_to_reference(name):
    img = fixture_48x40()
    fast = clearwater.enhance(img, name).astype(np.float64)
    ref = clearwater.enhance(img, name, reference=True).astype(np.float64)
    mse = float(np.mean((fast - ref) ** 2))
    psnr = np.inf if mse == 0.0 else 10.0 * np.log10(255.0**2 / mse)
    assert psnr >= FAST_VS_REFERENCE_DB[name]


@pytest.mark.parametrize("name", LIT_B)
def test_litB_stream_smooths_the_statistics(name):
    img = fixture_48x40()
    first = clearwater.enhance(img, name)
    s = StreamEnhancer(name, time_constant=1.0, fps=30.0)
    np.testing.assert_array_equal(s.process(img), first)  # the first frame uses its own statistics
    brighter = np.clip(img.astype(np.int16) + 40, 0, 255).astype(np.uint8)
    smoothed = s.process(brighter)
    assert smoothed.shape == img.shape and smoothed.dtype == np.uint8
    m = get_method(name)
    own = m.estimate(brighter, **m.defaults())
    # the smoothed statistics lie between the two frames' own statistics
    old = m.estimate(img, **m.defaults())
    for key, value in s.state.items():
        lo = np.minimum(old[key], own[key]) - 1e-9
        hi = np.maximum(old[key], own[key]) + 1e-9
        assert np.all((np.asarray(value) >= lo) & (np.asarray(value) <= hi)), key


@pytest.mark.parametrize("name", LIT_B)
def test_litB_unknown_parameter_is_named(name):
    with pytest.raises(ValueError, match="no parameter 'bogus'"):
        clearwater.enhance(fixture_48x40(), name, bogus=1.0)
