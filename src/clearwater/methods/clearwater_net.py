"""``clearwater-net``: a small network picks, for each frame, the transform that enhances it.

The network (:mod:`clearwater.nn.network`) sees a 64x64 thumbnail of the frame and a
few statistics of it, and predicts an adaptive transform
(:mod:`clearwater.ops.adaptive_transform`): a smooth gain field and a veil on an 8x8
grid (lamp fall-off, hot spot, vignetting, backscatter), a colour matrix with an offset,
and a tone curve per channel. The transform is applied at full resolution in one fused
pass (:mod:`clearwater.ops.adaptive_transform_fast`). The split follows HDRNet (Gharbi
et al., "Deep bilateral learning for real-time image enhancement", ACM TOG 36(4),
SIGGRAPH 2017): predict at low resolution, apply at full resolution.

A frame without contrast (every channel within a few levels) gets the identity: there
is nothing in it to correct (:func:`evidence`).

``estimate`` returns the transform, so the stream layer smooths it over time like any
method's statistics; ``render`` applies it; ``reference`` is the same in float64.

The built-in weights were trained with ``make train`` on ``uieb_train`` and
``lsui_train`` and on renders of their references through lamp-lit and evenly lit
water (docs/learned-method.md; the manifest is ``clearwater/nn/clearwater_net.json``).
``model=PATH`` loads weights from ``clearwater train``.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from ..nn.network import CURVE_DEGREE, GRID, decode, features, forward, thumbnail
from ..nn.thumbnail_fast import thumbnail_u8
from ..nn.weights import load_weights
from ..ops.adaptive_transform import adaptive_transform
from ..ops.adaptive_transform_fast import adaptive_transform_u8
from .registry import Method, Param, checked_stats

__all__ = ["METHOD", "STAT_SHAPES"]

#: Levels (0..255) of a channel's span below which a frame counts as flat, and from
#: which the whole transform applies (:func:`evidence`).
FLAT_SPAN = (1.0, 5.0)

#: The statistics ``estimate`` returns (the transform), with their shapes.
STAT_SHAPES = {
    "matrix": (3, 3),
    "offset": (3,),
    "curves": (3, CURVE_DEGREE + 1),
    "log_gain": (GRID, GRID, 3),
    "veil": (GRID, GRID, 3),
}


def _check_model(value: str) -> str:
    load_weights(value or None)  # raises a one-line WeightsError (a ValueError) naming the file
    return value


PARAMS = (
    Param(
        "model",
        "",
        "weights file (.npz) from `clearwater train`; empty: the built-in weights",
        str,
        validate=_check_model,
    ),
)


def _identity_transform() -> dict[str, np.ndarray]:
    return {
        "matrix": np.eye(3),
        "offset": np.zeros(3),
        "curves": np.tile(np.arange(CURVE_DEGREE + 1) / CURVE_DEGREE, (3, 1)),  # Bernstein k/n: y = u
        "log_gain": np.zeros((GRID, GRID, 3)),
        "veil": np.zeros((GRID, GRID, 3)),
    }


def evidence(feats: np.ndarray) -> float:
    """How much of the predicted transform to apply, 0..1, from the thumbnail's contrast.

    A frame whose every channel spans (1st to 99th percentile of the thumbnail) at most
    ``FLAT_SPAN[0]`` levels holds no contrast and no cast to estimate beyond its own
    level, so it is left as it is; from ``FLAT_SPAN[1]`` levels on the whole transform
    applies. Real frames, dark deep-sea ones included, span far more.
    """
    q = feats[6:].reshape(-1, 3)  # the quantiles, lowest first
    span = float(np.max(q[-1] - q[0])) * 255.0
    return float(np.clip((span - FLAT_SPAN[0]) / (FLAT_SPAN[1] - FLAT_SPAN[0]), 0.0, 1.0))


def _predict(thumb: np.ndarray, model: str, *, fast: bool) -> dict[str, np.ndarray]:
    weights, _ = load_weights(model or None)
    feats = features(thumb)
    transform = decode(*forward(weights, thumb, feats, fast=fast), feats)
    w = evidence(feats)
    if w < 1.0:  # blend towards the identity: every term is linear in the parameters
        identity = _identity_transform()
        transform = {k: w * v + (1.0 - w) * identity[k] for k, v in transform.items()}
    return transform


def _estimate(image: np.ndarray, *, model: str = "", **_: Any) -> dict[str, np.ndarray]:
    """The transform for a uint8 RGB frame."""
    return _predict(thumbnail_u8(image), model, fast=True)


def _render(image: np.ndarray, stats: dict, **_: Any) -> np.ndarray:
    """Fast path: the transform applied to the uint8 frame in one fused pass."""
    return adaptive_transform_u8(
        image, checked_stats(stats, STAT_SHAPES, method="clearwater-net"), threads=numba.get_num_threads()
    )


def _reference(image: np.ndarray, *, model: str = "") -> np.ndarray:
    """The same computation in float64 on a 0..1 RGB image."""
    x = np.asarray(image, dtype=np.float64)
    thumb = thumbnail(np.clip(np.rint(x * 255.0), 0, 255).astype(np.uint8))
    return adaptive_transform(x, **_predict(thumb, model, fast=False))


METHOD = Method(
    name="clearwater-net",
    summary="a small network predicts gain field, veil, colour matrix and curves per frame; real time",
    citation=(
        "this project; the low-resolution predictor and full-resolution transform follow Gharbi et al., "
        "ACM TOG 36(4) 2017 (HDRNet)"
    ),
    params=PARAMS,
    render=_render,
    estimate=_estimate,
    reference=_reference,
    family="clearwater",
)
