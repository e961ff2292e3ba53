"""The flicker measure: least-squares affine fits per channel, and their jumps over time."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.stream.flicker import FlickerMeter, affine_fit, flicker


def _frame(seed: int, shape=(24, 32, 3), high: int = 200) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, high, shape, dtype=np.uint8)


@pytest.mark.parametrize("step", [1, 3])
def test_affine_fit_matches_numpy_polyfit_per_channel(step):
    inp = _frame(1)
    out = np.clip(inp.astype(np.int32) * 3 // 4 + _frame(2, high=30), 0, 255).astype(np.uint8)
    a, b, mean_in = affine_fit(inp, out, step=step)
    for c in range(3):
        x = inp[::step, ::step, c].ravel().astype(np.float64)
        y = out[::step, ::step, c].ravel().astype(np.float64)
        slope, intercept = np.polyfit(x, y, 1)
        np.testing.assert_allclose(a[c], slope, rtol=1e-10)
        np.testing.assert_allclose(b[c], intercept, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(mean_in[c], x.mean(), rtol=1e-12)


def test_fixed_transform_scores_zero():
    frames = [_frame(s) for s in range(5)]
    value = flicker((f, f + np.uint8(40)) for f in frames)
    np.testing.assert_allclose(value, 0.0, atol=1e-9)


def test_known_value_for_jumping_gain_and_offset():
    # out = a_t * in + b_t exactly: in is even so in / 2 is an integer.
    frames = [(_frame(s) // 2) * 2 for s in range(3)]
    gains = [1.0, 0.5, 1.0]
    offsets = [10, 30, 0]
    pairs = [(f, (f * g + o).astype(np.uint8)) for f, g, o in zip(frames, gains, offsets, strict=True)]
    expected = []
    for t in (1, 2):
        mean_in = frames[t].reshape(-1, 3).mean(axis=0)
        expected.append(np.mean(abs(gains[t] - gains[t - 1]) * mean_in + abs(offsets[t] - offsets[t - 1])))
    np.testing.assert_allclose(flicker(pairs), np.mean(expected), rtol=1e-9)


def test_constant_channel_takes_the_given_gain():
    inp = _frame(3)
    inp[:, :, 1] = 77
    out = inp.copy()
    out[:, :, 1] = 120
    a, b, _ = affine_fit(inp, out)
    np.testing.assert_allclose(a, [1.0, 1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(b, [0.0, 43.0, 0.0], atol=1e-9)
    a, b, _ = affine_fit(inp, out, flat_gain=[9.0, 0.5, 9.0])
    np.testing.assert_allclose(a, [1.0, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(b, [0.0, 120.0 - 0.5 * 77, 0.0], atol=1e-9)


def test_fixed_transform_scores_zero_on_flat_frames_too():
    # A textured frame fixes the gain; the flat frames after it keep it. Even levels
    # make out = in / 2 + 10 exact.
    frames = [(_frame(7) // 2) * 2] + [np.full((8, 8, 3), level, np.uint8) for level in (40, 90, 60, 120)]
    pairs = [(f, f // 2 + np.uint8(10)) for f in frames]
    np.testing.assert_allclose(flicker(pairs), 0.0, atol=1e-9)


def test_meter_accumulates_like_the_function_and_resets():
    rng = np.random.default_rng(5)
    pairs = [
        (f, np.clip(f.astype(int) + rng.integers(-20, 20), 0, 255).astype(np.uint8)) for f in map(_frame, range(6))
    ]
    meter = FlickerMeter()
    for inp, out in pairs:
        meter.update(inp, out)
    assert meter.frames == 6
    np.testing.assert_allclose(meter.value, flicker(pairs), rtol=1e-12)
    assert meter.value > 1.0
    meter.reset()
    assert np.isnan(meter.value)


def test_fewer_than_two_frames_is_nan():
    assert np.isnan(flicker([]))
    f = _frame(0)
    assert np.isnan(flicker([(f, f)]))


def test_errors_name_the_problem():
    f = _frame(0)
    with pytest.raises(ValueError, match="differ in shape"):
        affine_fit(f, f[:10])
    with pytest.raises(ValueError, match="uint8"):
        affine_fit(f.astype(np.float32) / 255, f)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        affine_fit(f[:, :, 0], f[:, :, 0])
    with pytest.raises(ValueError, match="step"):
        affine_fit(f, f, step=0)
    with pytest.raises(ValueError, match="step"):
        FlickerMeter(step=1.5)
