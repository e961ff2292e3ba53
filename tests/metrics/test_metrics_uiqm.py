"""UIQM against plain transcriptions of the variant definitions, dtype handling and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.ndimage as ndi

from clearwater.metrics import UIQM_VARIANTS, uiqm
from clearwater.metrics.uiqm import UIQM_C1, UIQM_C2, UIQM_C3


def _random(h, w, seed=0):
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, (h, w, 3)).astype(np.float64)
    # smooth a little so that blocks have structure, keep integers
    return (
        np.clip(ndi.uniform_filter(base, size=(3, 3, 1)) + rng.normal(0, 8, (h, w, 3)), 0, 255).round().astype(np.uint8)
    )


def _plain_funiegan(rgb: np.ndarray) -> tuple[float, float, float]:
    """The funiegan definition written plainly: Python float32 sums, scipy Sobel, block loops."""
    x = rgb.astype(np.float32)
    r, g, b = x[..., 0].ravel(), x[..., 1].ravel(), x[..., 2].ravel()
    stats = []
    for d in (r - g, (r + g) / 2 - b):
        s = np.sort(d)
        k = s.size
        t_l, t_r = math.ceil(0.1 * k), math.floor(0.1 * k)
        acc = np.float32(0.0)
        for v in s[t_l + 1 : k - t_r]:
            acc = np.float32(acc + v)
        mu = np.float32(np.float32(1.0 / (k - t_l - t_r)) * acc)
        var = sum(float(np.float32(p - mu)) ** 2 for p in d) / k
        stats.append((float(mu), var))
    uicm = -0.0268 * math.sqrt(stats[0][0] ** 2 + stats[1][0] ** 2) + 0.1586 * math.sqrt(stats[0][1] + stats[1][1])
    h, w = rgb.shape[:2]
    k1, k2 = w // 10, h // 10
    uism = 0.0
    for c, lam in enumerate((0.299, 0.587, 0.144)):
        ch = x[..., c]
        mag = np.hypot(ndi.sobel(ch, 0), ndi.sobel(ch, 1))
        mag *= np.float32(255.0) / np.max(mag)
        edge = mag * ch
        val = 0.0
        for bx in range(k1):
            for by in range(k2):
                blk = edge[by * 10 : by * 10 + 10, bx * 10 : bx * 10 + 10]
                mx, mn = blk.max(), blk.min()
                if mn != 0 and mx != 0:
                    val += math.log(mx / mn)
        uism += lam * 2.0 / (k1 * k2) * val
    val = 0.0
    for bx in range(k1):
        for by in range(k2):
            blk = x[by * 10 : by * 10 + 10, bx * 10 : bx * 10 + 10, :]
            mx, mn = blk.max(), blk.min()
            top, bot = mx - mn, mx + mn
            if top != 0 and bot != 0:
                val += float(top / bot) * math.log(top / bot)  # math.pow(.., 1) made it a Python float
    uiconm = -1.0 / (k1 * k2) * val
    return uicm, uism, uiconm


def _plain_matlab(rgb: np.ndarray, u45: bool) -> tuple[float, float, float]:
    """The matlab definition written plainly, for sizes that are multiples of 5 (no resize)."""
    x = rgb.astype(np.float64)
    h, w = rgb.shape[:2]
    assert h % 5 == 0 and w % 5 == 0, "this oracle covers the no-resize case"
    r, g, b = x[..., 0].ravel(), x[..., 1].ravel(), x[..., 2].ravel()
    parts = []
    for d in (r - g, (r + g) / 2 - b):
        s = np.sort(d)
        k = s.size
        lo, hi = math.floor(0.1 * k + 1 + 0.5), math.floor(0.9 * k + 0.5)
        kept = s[lo - 1 : hi]
        n = 0.8 * k
        mean = kept.sum() / n
        parts += [mean, math.sqrt(((kept - mean) ** 2).sum() / n)]
    if u45:
        uicm = parts[0]
    else:
        uicm = -0.0268 * math.sqrt(parts[0] ** 2 + parts[2] ** 2) + 0.1586 * math.sqrt(parts[1] ** 2 + parts[3] ** 2)
    hx = np.array([[1, 2, 1], [0, 0, 0], [-1, -2, -1]], float)
    hy = np.array([[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]], float)
    uism = 0.0
    uiconm = 0.0
    for c, lam in enumerate((0.299, 0.587, 0.114)):
        ch = x[..., c]
        edge = np.abs(ndi.convolve(ch, hx, mode="nearest") + ndi.convolve(ch, hy, mode="nearest"))
        s_eme = 0j
        s_amee = 0j
        for i in range(0, h, 5):
            for j in range(0, w, 5):
                blk = edge[i : i + 5, j : j + 5]
                if blk.max() != 0 and blk.min() != 0:
                    s_eme += np.log(complex(blk.max() / blk.min()))
                blk = ch[i : i + 5, j : j + 5]
                mx, mn = blk.max(), blk.min()
                if (mx != 0 or mn != 0) and mx != mn:
                    q = (mx - mn) / (mx + mn)
                    s_amee += q * np.log(complex(q))
        k1, k2 = h / 5, w / 5
        uism += lam * 2 / (k1 * k2) * abs(s_eme)
        uiconm += abs(s_amee) / (k1 * k2)
    return uicm, uism, uiconm


@pytest.mark.parametrize("shape", [(40, 60), (37, 53), (10, 10), (23, 101)], ids=lambda s: f"{s[1]}x{s[0]}")
def test_funiegan_matches_plain_definition(shape):
    rgb = _random(*shape, seed=shape[0])
    uicm, uism, uiconm = _plain_funiegan(rgb)
    r = uiqm(rgb, "funiegan")
    np.testing.assert_allclose([r.uicm, r.uism, r.uiconm], [uicm, uism, uiconm], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.value, UIQM_C1 * uicm + UIQM_C2 * uism + UIQM_C3 * uiconm, rtol=1e-9)


@pytest.mark.parametrize("variant", ["matlab", "matlab-u45"])
@pytest.mark.parametrize("shape", [(40, 60), (25, 35)], ids=lambda s: f"{s[1]}x{s[0]}")
def test_matlab_matches_plain_definition_without_resize(shape, variant):
    rgb = _random(*shape, seed=3)
    want = _plain_matlab(rgb, u45=variant == "matlab-u45")
    r = uiqm(rgb, variant)
    np.testing.assert_allclose([r.uicm, r.uism, r.uiconm], want, rtol=1e-10, atol=1e-12)


def test_funiegan_trimmed_sum_is_sequential_float32():
    # the float32 sum depends on its order: a pairwise/float64 sum would differ at 1e-4 on this image
    rgb = _random(720, 1280, seed=7)
    rgb[..., 0] = np.maximum(rgb[..., 0], 200)  # a red cast: R - G sums far past 2^24
    rgb[..., 1] = np.minimum(rgb[..., 1], 60)
    d = (rgb[..., 0].astype(np.float32) - rgb[..., 1].astype(np.float32)).ravel()
    s = np.sort(d)
    k = s.size
    kept = s[math.ceil(0.1 * k) + 1 : k - math.floor(0.1 * k)]
    sequential = np.cumsum(kept, dtype=np.float32)[-1]
    acc = np.float32(0.0)
    for v in kept[:20000]:  # a Python float32 loop over a prefix, the reference's own way
        acc = np.float32(acc + v)
    assert acc == np.cumsum(kept[:20000], dtype=np.float32)[-1]
    assert float(sequential) != float(kept.astype(np.float64).sum()), "this image should expose the float32 order"


@pytest.mark.parametrize("variant", list(UIQM_VARIANTS))
def test_float_input_is_quantised_like_uint8(variant):
    rgb = _random(30, 40, seed=1)
    f = rgb.astype(np.float32) / 255.0
    f64 = rgb.astype(np.float64) / 255.0 + 1e-4  # still rounds to the same codes
    a, b, c = uiqm(rgb, variant), uiqm(f, variant), uiqm(f64, variant)
    assert a == b == c


def test_unknown_variant_lists_valid_ones():
    with pytest.raises(ValueError, match="funiegan, matlab, matlab-u45"):
        uiqm(np.zeros((20, 20, 3), np.uint8), "python")


def test_bad_image_raises_with_name():
    with pytest.raises(ValueError, match="image"):
        uiqm(np.zeros((20, 20), np.uint8))
    with pytest.raises(ValueError, match="0..1"):
        uiqm(np.full((20, 20, 3), 2.0, np.float32))


def test_resize_before_scoring_equals_scoring_the_resized_image():
    from PIL import Image

    rgb = _random(50, 70, seed=2)
    small = np.asarray(Image.fromarray(rgb).resize((30, 20), Image.Resampling.BICUBIC))
    assert uiqm(rgb, "matlab", resize=(30, 20)) == uiqm(small, "matlab")
    with pytest.raises(ValueError, match="resample must be one of"):
        uiqm(rgb, resize=(30, 20), resample="cubic")


def test_result_is_frozen():
    r = uiqm(_random(20, 20))
    with pytest.raises(AttributeError):
        r.value = 1.0


def test_funiegan_uicm_uses_the_float32_order_on_a_large_image():
    rgb = _random(720, 1280, seed=7)
    rgb[..., 0] = np.maximum(rgb[..., 0], 200)
    rgb[..., 1] = np.minimum(rgb[..., 1], 60)
    x = rgb.astype(np.float32).reshape(-1, 3)

    def uicm(sum_kept):
        stats = []
        for d in (x[:, 0] - x[:, 1], (x[:, 0] + x[:, 1]) / 2 - x[:, 2]):
            s, k = np.sort(d), d.size
            t_l, t_r = math.ceil(0.1 * k), math.floor(0.1 * k)
            mu = np.float32(np.float32(1.0 / (k - t_l - t_r)) * sum_kept(s[t_l + 1 : k - t_r]))
            stats.append((float(mu), float(np.sum((d - mu).astype(np.float64) ** 2)) / k))
        return -0.0268 * math.hypot(stats[0][0], stats[1][0]) + 0.1586 * math.sqrt(stats[0][1] + stats[1][1])

    sequential = uicm(lambda v: np.cumsum(v, dtype=np.float32)[-1])
    exact = uicm(lambda v: np.float32(v.astype(np.float64).sum()))
    got = uiqm(rgb, "funiegan").uicm
    np.testing.assert_allclose(got, sequential, rtol=1e-9)
    assert abs(got - exact) > 1e-6 * abs(exact), "the sequential float32 order must be what is computed"


@pytest.mark.parametrize("start, stop", [(0, 10), (3, 5000), (1, 2), (7, 7), (4990, 5000)])
def test_sequential_float32_sum_equals_cumsum_of_the_repeated_sequence(start, stop):
    from clearwater.metrics._kernels import sequential_sum_f32

    rng = np.random.default_rng(start)
    values = (np.arange(-255, 256) / 2.0).astype(np.float32) + np.float32(1e-3)
    counts = rng.multinomial(5000, np.ones(values.size) / values.size)
    seq = np.repeat(values, counts)[start:stop]
    want = np.cumsum(seq, dtype=np.float32)[-1] if seq.size else np.float32(0.0)
    got = sequential_sum_f32(values, counts, start, stop)
    assert np.float32(got) == got == want  # a float32 value (numba hands it back as a Python float)
