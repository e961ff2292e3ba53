"""The learned method's network in numpy: thumbnail, forward pass and decoding, against oracles."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.nn.network import CURVE_DEGREE, GRID, WEIGHT_SHAPES, decode, features, forward, thumbnail
from clearwater.nn.thumbnail_fast import thumbnail_u8


def random_weights(seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    weights = {k: rng.normal(0, 0.15, s).astype(np.float32) for k, s in WEIGHT_SHAPES.items()}
    for w in weights.values():
        w.setflags(write=False)
    return weights


@pytest.mark.parametrize("shape", [(1080, 1920), (128, 128), (333, 500), (7, 5), (1, 1), (64, 300)])
def test_compiled_thumbnail_equals_the_plain_one(shape):
    frame = np.random.default_rng(1).integers(0, 256, (*shape, 3), dtype=np.uint8)
    np.testing.assert_array_equal(thumbnail_u8(frame), thumbnail(frame))


def test_thumbnail_of_a_128px_frame_is_its_2x2_block_mean():
    frame = np.random.default_rng(2).integers(0, 256, (128, 128, 3), dtype=np.uint8)
    blocks = frame.reshape(64, 2, 64, 2, 3).mean(axis=(1, 3)) / 255.0
    np.testing.assert_allclose(thumbnail_u8(frame), blocks, atol=1e-6)


def test_thumbnail_reads_strided_views():
    frame = np.random.default_rng(3).integers(0, 256, (200, 400, 3), dtype=np.uint8)
    view = frame[:, ::2]
    np.testing.assert_array_equal(thumbnail_u8(view), thumbnail(np.ascontiguousarray(view)))


def test_features_are_the_channel_statistics():
    thumb = np.random.default_rng(4).uniform(0, 1, (64, 64, 3)).astype(np.float32)
    f = features(thumb)
    np.testing.assert_allclose(f[:3], thumb.reshape(-1, 3).mean(axis=0), rtol=1e-5)
    np.testing.assert_allclose(f[3:6], thumb.reshape(-1, 3).std(axis=0), rtol=1e-5)
    np.testing.assert_allclose(f[-3:], np.quantile(thumb.reshape(-1, 3), 0.99, axis=0), rtol=1e-5)


def test_compiled_convolutions_match_the_float64_forward_pass():
    weights = random_weights()
    thumb = thumbnail(np.random.default_rng(5).integers(0, 256, (90, 120, 3), dtype=np.uint8))
    feats = features(thumb)
    plain = forward(weights, thumb, feats)
    fast = forward(weights, thumb, feats, fast=True)
    for a, b in zip(plain, fast, strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-4, atol=1e-5)


def test_decode_gives_monotone_curves_from_0_to_1_and_bounded_gains():
    rng = np.random.default_rng(6)
    feats = features(rng.uniform(0, 1, (64, 64, 3)).astype(np.float32))
    glob, local = forward(random_weights(1), rng.uniform(0, 1, (64, 64, 3)).astype(np.float32), feats)
    t = decode(glob * 50, local * 50, feats)  # large outputs: the limits must hold
    assert t["curves"].shape == (3, CURVE_DEGREE + 1)
    assert np.all(np.diff(t["curves"], axis=1) >= 0)
    np.testing.assert_array_equal(t["curves"][:, 0], 0.0)
    np.testing.assert_array_equal(t["curves"][:, -1], 1.0)
    assert t["log_gain"].shape == (GRID, GRID, 3) and np.abs(t["log_gain"]).max() <= 3.0


def test_zero_heads_decode_to_the_per_channel_stretch_of_the_1st_to_99th_percentile():
    from clearwater.ops.adaptive_transform import adaptive_transform

    weights = dict(random_weights(2))
    for k in ("global_out.weight", "global_out.bias", "local_out.weight", "local_out.bias"):
        weights[k] = np.zeros_like(weights[k])
    rng = np.random.default_rng(7)
    thumb = (rng.uniform(0, 1, (64, 64, 3)) * np.array([0.3, 0.8, 0.6]) + np.array([0.05, 0.1, 0.2])).astype(np.float32)
    feats = features(thumb)
    t = decode(*forward(weights, thumb, feats), feats)
    low = np.quantile(thumb.reshape(-1, 3).astype(np.float64), 0.01, axis=0)
    high = np.quantile(thumb.reshape(-1, 3).astype(np.float64), 0.99, axis=0)
    np.testing.assert_allclose(t["curves"], np.tile(np.arange(6) / 5, (3, 1)), atol=1e-12)
    np.testing.assert_allclose(t["log_gain"], 0.0)
    expected = np.clip((thumb - low) / (high - low), 0, 1)
    np.testing.assert_allclose(adaptive_transform(thumb, **t), expected, atol=1e-5)


def test_numpy_forward_and_transform_match_the_torch_training_model():
    torch = pytest.importorskip("torch", reason="the training extra (PyTorch) is not installed")
    from clearwater.ops.adaptive_transform import adaptive_transform
    from clearwater.train.model import Predictor, apply_transform, load_weights

    weights = random_weights(3)
    model = load_weights(Predictor(), weights)
    frame = np.random.default_rng(8).integers(0, 256, (96, 80, 3), dtype=np.uint8)
    thumb = thumbnail(frame)
    feats = features(thumb)
    glob, local = forward(weights, thumb, feats)
    with torch.no_grad():
        tg, tl = model(torch.from_numpy(thumb).permute(2, 0, 1)[None], torch.from_numpy(feats)[None])
        image = torch.from_numpy(frame.astype(np.float32) / 255.0).permute(2, 0, 1)[None]
        torch_out = apply_transform(image, tg, tl, torch.from_numpy(feats)[None])[0].permute(1, 2, 0).numpy()
    np.testing.assert_allclose(tg[0].numpy(), glob, atol=1e-4)
    np.testing.assert_allclose(tl[0].numpy(), local, atol=1e-4)
    ours = adaptive_transform(frame / 255.0, **decode(glob, local, feats))
    np.testing.assert_allclose(torch_out, ours, atol=1e-4)
