"""The adaptive transform: its float64 form against oracles, and the fused uint8 pass against it."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from clearwater.ops.adaptive_transform import adaptive_transform, apply_curves, bernstein_to_power, upsample_grid
from clearwater.ops.adaptive_transform_fast import adaptive_transform_u8


def identity_transform(grid: int = 8, degree: int = 5) -> dict[str, np.ndarray]:
    return {
        "matrix": np.eye(3),
        "offset": np.zeros(3),
        "curves": np.tile(np.arange(degree + 1) / degree, (3, 1)),  # Bernstein coefficients k/n: y = u
        "log_gain": np.zeros((grid, grid, 3)),
        "veil": np.zeros((grid, grid, 3)),
    }


def random_transform(rng: np.random.Generator, grid: int = 8) -> dict[str, np.ndarray]:
    steps = rng.uniform(0.2, 1.0, (3, 5))
    curves = np.concatenate([np.zeros((3, 1)), np.cumsum(steps, axis=1) / steps.sum(axis=1, keepdims=True)], axis=1)
    return {
        "matrix": np.eye(3) + rng.normal(0, 0.2, (3, 3)),
        "offset": rng.normal(0, 0.05, 3),
        "curves": curves,
        "log_gain": rng.normal(0, 0.4, (grid, grid, 3)),
        "veil": rng.uniform(0, 0.15, (grid, grid, 3)),
    }


def test_identity_transform_returns_the_image():
    rng = np.random.default_rng(0)
    image = rng.uniform(0, 1, (21, 34, 3))
    np.testing.assert_allclose(adaptive_transform(image, **identity_transform()), image, atol=1e-12)


@pytest.mark.parametrize("shape", [(5, 7), (37, 64), (480, 640), (1, 1)])
def test_upsample_grid_matches_opencv_bilinear(shape):
    grid = np.random.default_rng(1).normal(size=(8, 6, 3)).astype(np.float32)
    ours = upsample_grid(grid, shape)
    theirs = cv2.resize(grid, (shape[1], shape[0]), interpolation=cv2.INTER_LINEAR)
    np.testing.assert_allclose(ours, theirs.reshape(ours.shape), atol=1e-5)


def test_power_basis_evaluates_the_bernstein_curve():
    rng = np.random.default_rng(2)
    curves = np.sort(rng.uniform(0, 1, (3, 6)), axis=1)
    u = rng.uniform(0, 1, (50, 3))
    power = bernstein_to_power(curves)
    horner = np.stack([np.polyval(power[c][::-1], u[:, c]) for c in range(3)], axis=1)
    np.testing.assert_allclose(horner, apply_curves(u, curves), atol=1e-12)


def test_increasing_coefficients_give_a_monotone_curve_from_0_to_1():
    steps = np.random.default_rng(3).uniform(0.01, 1.0, (3, 5))
    curves = np.concatenate([np.zeros((3, 1)), np.cumsum(steps, axis=1) / steps.sum(axis=1, keepdims=True)], axis=1)
    u = np.tile(np.linspace(0, 1, 1001)[:, None], (1, 3))
    y = apply_curves(u, curves)
    assert np.all(np.diff(y, axis=0) >= -1e-12)
    np.testing.assert_allclose(y[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(y[-1], 1.0, atol=1e-12)


def test_gain_and_veil_act_as_defined():
    image = np.full((4, 4, 3), 0.5)
    t = identity_transform(grid=2)
    t["veil"][:] = 0.1
    t["log_gain"][:] = np.log(1.5)
    np.testing.assert_allclose(adaptive_transform(image, **t), (0.5 - 0.1) * 1.5, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_fused_pass_matches_the_float64_form(seed):
    rng = np.random.default_rng(seed)
    image = rng.integers(0, 256, (67, 129, 3), dtype=np.uint8)
    t = random_transform(rng)
    fast = adaptive_transform_u8(image, t).astype(np.int16)
    ref = np.clip(np.rint(adaptive_transform(image / 255.0, **t) * 255.0), 0, 255).astype(np.int16)
    assert np.abs(fast - ref).max() <= 1
    assert np.mean(fast != ref) < 0.01


@pytest.mark.parametrize("threads", [2, 3, 7])
def test_fused_pass_gives_the_same_bytes_on_any_number_of_bands(threads, monkeypatch):
    import clearwater.ops.adaptive_transform_fast as fast

    monkeypatch.setattr(fast, "BAND_PIXELS", 64)  # so that a small frame is split
    rng = np.random.default_rng(5)
    image = rng.integers(0, 256, (40, 50, 3), dtype=np.uint8)
    t = random_transform(rng)
    np.testing.assert_array_equal(
        fast.adaptive_transform_u8(image, t, threads=threads), fast.adaptive_transform_u8(image, t, threads=1)
    )


def test_fused_pass_reads_a_read_only_strided_frame_without_writing_it():
    rng = np.random.default_rng(6)
    base = rng.integers(0, 256, (30, 80, 3), dtype=np.uint8)
    view = base[:, ::2]
    view.flags.writeable = False
    before = base.copy()
    t = random_transform(rng)
    out = adaptive_transform_u8(view, t)
    np.testing.assert_array_equal(out, adaptive_transform_u8(np.ascontiguousarray(view), t))
    np.testing.assert_array_equal(base, before)


def test_fused_pass_refuses_other_curve_degrees():
    t = identity_transform(degree=4)
    with pytest.raises(ValueError, match="quintic"):
        adaptive_transform_u8(np.zeros((4, 4, 3), np.uint8), t)
