"""The small network of the learned method, in numpy: a thumbnail in, a transform out.

Architecture (HDRNet-like: Gharbi et al., "Deep bilateral learning for real-time image
enhancement", SIGGRAPH 2017, in its split of a low-resolution predictor from a
full-resolution pass):

* input: the frame averaged to ``THUMB x THUMB`` (:func:`thumbnail`) in two forms,
  ``x - 0.5`` and ``log(x + 1/64) / 4`` (:func:`network_input`: the log form makes the
  lamps' multiplicative fall-off additive), and :data:`N_FEATURES` global statistics of
  it (:func:`features`);
* four 3x3 convolutions of stride 2 with ReLU (``CHANNELS``): 64 -> 32 -> 16 -> 8 -> 4 px;
* global branch: the mean of the last feature map and the statistics, through one
  hidden layer of ``HIDDEN`` ReLU units, to a 3x3 colour matrix (identity plus the
  output), an offset and ``CURVE_DEGREE`` logits per channel for the tone curves, the
  colour part correcting a per-channel stretch of the thumbnail (:func:`decode`);
* local branch: the 8x8 feature map with the hidden units added to every cell, through
  a 1x1 convolution to a per-channel log gain and a veil on a ``GRID x GRID`` grid.

:func:`decode` turns the raw outputs into the transform that
:func:`clearwater.ops.adaptive_transform.adaptive_transform` applies. The training
code (:mod:`clearwater.train.model`) builds the same network in PyTorch; a test holds
the two to the same outputs.

Weights are a dict of float32 arrays named as in :data:`WEIGHT_SHAPES`.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "THUMB",
    "GRID",
    "CHANNELS",
    "HIDDEN",
    "CURVE_DEGREE",
    "N_FEATURES",
    "N_INPUT",
    "network_input",
    "WEIGHT_SHAPES",
    "MAX_LOG_GAIN",
    "thumbnail",
    "features",
    "forward",
    "decode",
    "stretch_limits",
    "MIN_SPAN",
]

#: Side of the square thumbnail the network sees (px).
THUMB = 64
#: Output channels of the four stride-2 convolutions.
CHANNELS = (16, 32, 48, 64)
#: Side of the gain and veil grid (the resolution of the third feature map).
GRID = THUMB // 8
#: Hidden units of the global branch.
HIDDEN = 64
#: Degree of each channel's tone curve, a Bernstein polynomial (:func:`decode`).
CURVE_DEGREE = 5
#: Quantiles of each channel among the statistics.
QUANTILES = (0.01, 0.1, 0.5, 0.9, 0.99)
#: Per channel: mean, standard deviation and the quantiles.
N_FEATURES = 3 * (2 + len(QUANTILES))
#: Narrowest span of a channel's stretch (0..1 scale): a channel is amplified at most 20 times.
MIN_SPAN = 0.05
#: Largest |log gain| of the gain field (a gain of e^3, about 20).
MAX_LOG_GAIN = 3.0
#: Global outputs: 9 matrix terms, 3 offsets, the curve logits.
N_GLOBAL = 9 + 3 + 3 * CURVE_DEGREE
#: Local outputs per grid cell: 3 log gains, 3 veil values.
N_LOCAL = 6

#: Channels of the network's input (:func:`network_input`).
N_INPUT = 6
#: Offset inside the log of the input's second form (1/64: about four 8-bit levels).
LOG_EPS = 1.0 / 64.0

WEIGHT_SHAPES: dict[str, tuple[int, ...]] = {}
_cin = N_INPUT
for _k, _cout in enumerate(CHANNELS):
    WEIGHT_SHAPES[f"conv{_k}.weight"] = (_cout, _cin, 3, 3)
    WEIGHT_SHAPES[f"conv{_k}.bias"] = (_cout,)
    _cin = _cout
WEIGHT_SHAPES.update(
    {
        "hidden.weight": (HIDDEN, CHANNELS[-1] + N_FEATURES),
        "hidden.bias": (HIDDEN,),
        "global_out.weight": (N_GLOBAL, HIDDEN),
        "global_out.bias": (N_GLOBAL,),
        "local_out.weight": (N_LOCAL, CHANNELS[2] + HIDDEN),
        "local_out.bias": (N_LOCAL,),
    }
)


def _bins(n: int) -> np.ndarray:
    """First source index of each of the THUMB bins along an axis of ``n`` pixels, then the end.

    Bins are ``[i n / THUMB, (i + 1) n / THUMB)`` rounded down, at least one pixel
    wide (on an axis shorter than THUMB, a pixel serves several bins).
    """
    starts = (np.arange(THUMB + 1) * n) // THUMB
    ends = np.maximum(starts[1:], starts[:-1] + 1)
    return np.stack([starts[:-1], np.minimum(ends, n)], axis=1)


def _step(h: int, w: int) -> int:
    return max(1, min(h, w) // (4 * THUMB))


def thumbnail(frame: np.ndarray) -> np.ndarray:
    """The network's view of an RGB uint8 frame: ``(THUMB, THUMB, 3)`` float32 in 0..1.

    Cell ``(i, j)`` is the mean of the frame's pixels in row bin ``i`` and column bin
    ``j`` (:func:`_bins`), sampled every ``step`` rows and columns from the bin's start,
    ``step`` leaving at least four samples per bin along the shorter side: a 1080p frame
    is averaged from a sixteenth of its pixels, a 128 px crop from all of them. The
    compiled form (:func:`clearwater.nn.thumbnail_fast.thumbnail_u8`) gives the same
    values; this is the plain one.
    """
    h, w = frame.shape[:2]
    step = _step(h, w)
    rows, cols = _bins(h), _bins(w)
    x = np.asarray(frame, dtype=np.float64)
    out = np.empty((THUMB, THUMB, 3), np.float64)
    for i, (r0, r1) in enumerate(rows):
        band = x[r0:r1:step]
        for j, (c0, c1) in enumerate(cols):
            out[i, j] = band[:, c0:c1:step].mean(axis=(0, 1))
    return (out * (1.0 / 255.0)).astype(np.float32)


def features(thumb: np.ndarray) -> np.ndarray:
    """Global statistics of a thumbnail: per channel mean, std and :data:`QUANTILES` (float32)."""
    x = thumb.reshape(-1, 3).astype(np.float64)
    q = np.quantile(x, QUANTILES, axis=0)
    return np.concatenate([x.mean(axis=0), x.std(axis=0), q.ravel()]).astype(np.float32)


def network_input(thumb: np.ndarray) -> np.ndarray:
    """The network's ``(THUMB, THUMB, N_INPUT)`` input from a thumbnail: ``x - 0.5`` and ``log(x + LOG_EPS) / 4``."""
    x = thumb.astype(np.float64)
    return np.concatenate([x - 0.5, np.log(x + LOG_EPS) * 0.25], axis=2)


def _conv3x3_s2(x: np.ndarray, weight: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """3x3 convolution, stride 2, zero padding 1, then ReLU; ``x`` is (H, W, C)."""
    h, w, c = x.shape
    pad = np.zeros((h + 2, w + 2, c), x.dtype)
    pad[1:-1, 1:-1] = x
    ho, wo = (h + 1) // 2, (w + 1) // 2
    cols = np.empty((ho, wo, 3, 3, c), x.dtype)
    for dy in range(3):
        for dx in range(3):
            cols[:, :, dy, dx] = pad[dy : dy + 2 * ho : 2, dx : dx + 2 * wo : 2]
    kernel = weight.transpose(2, 3, 1, 0).reshape(9 * c, -1)  # (dy, dx, cin) x cout
    out = cols.reshape(ho * wo, 9 * c) @ kernel + bias
    return np.maximum(out, 0.0).reshape(ho, wo, -1)


def forward(
    weights: dict[str, np.ndarray], thumb: np.ndarray, feats: np.ndarray, *, fast: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Raw outputs: ``(N_GLOBAL,)`` and ``(GRID, GRID, N_LOCAL)``, float64.

    The plain form computes in float64 with numpy; ``fast`` runs the convolutions
    compiled in float32 (:mod:`clearwater.nn.conv_fast`) and the small dense layers in
    float64.
    """
    x = network_input(thumb)
    maps = []
    for k in range(len(CHANNELS)):
        w, b = weights[f"conv{k}.weight"], weights[f"conv{k}.bias"]
        if fast:
            from .conv_fast import conv3x3_s2_relu, prepare_kernel

            x = conv3x3_s2_relu(x, _prepared(w, prepare_kernel), b)
        else:
            x = _conv3x3_s2(x, w.astype(np.float64), b.astype(np.float64))
        maps.append(x.astype(np.float64))
    pooled = np.concatenate([maps[-1].mean(axis=(0, 1)), feats.astype(np.float64)])
    hidden = np.maximum(weights["hidden.weight"].astype(np.float64) @ pooled + weights["hidden.bias"], 0.0)
    glob = weights["global_out.weight"].astype(np.float64) @ hidden + weights["global_out.bias"]
    local_in = np.concatenate([maps[2], np.broadcast_to(hidden, maps[2].shape[:2] + hidden.shape)], axis=2)
    local = local_in @ weights["local_out.weight"].astype(np.float64).T + weights["local_out.bias"]
    return glob, local


_PREPARED: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _prepared(weight: np.ndarray, prepare) -> np.ndarray:
    """``prepare(weight)``, kept while ``weight`` (a read-only array of loaded weights) lives."""
    key = id(weight)
    hit = _PREPARED.get(key)
    if hit is None or hit[0] is not weight:
        hit = (weight, prepare(weight))
        if not weight.flags.writeable:  # only loaded, immutable weights are kept
            _PREPARED[key] = hit
    return hit[1]


def _softmax(z: np.ndarray) -> np.ndarray:
    e = np.exp(z - z.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def stretch_limits(feats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel ``low`` (1st percentile) and ``span`` (to the 99th, at least ``MIN_SPAN``) from the statistics."""
    low = feats[6:9].astype(np.float64)
    return low, np.maximum(feats[18:21].astype(np.float64) - low, MIN_SPAN)


def decode(glob: np.ndarray, local: np.ndarray, feats: np.ndarray) -> dict[str, np.ndarray]:
    """The transform from the raw outputs (float64 arrays) and the thumbnail's statistics.

    The colour part is a correction of the per-channel stretch of the thumbnail's 1st
    to 99th percentile (Limare et al., "Simplest Color Balance", IPOL 2011): with
    ``P`` the network's matrix (identity + output) and ``q`` its offset,
    ``u = P (v - low) / span + q``, folded into ``matrix = P diag(1 / span)`` and
    ``offset = q - matrix low``. A network that outputs zeros is that colour balance.

    ``matrix`` (3, 3); ``offset`` (3,); ``curves`` (3, CURVE_DEGREE + 1)
    the Bernstein coefficients of each channel's tone curve,
    ``y(u) = sum_k curves[c, k] C(n, k) u^k (1 - u)^(n - k)``: they rise from 0 to 1
    (cumulated softmax), so the curve is monotone with ``y(0) = 0`` and ``y(1) = 1``
    (a property of Bernstein polynomials with increasing coefficients);
    ``log_gain`` and ``veil`` (GRID, GRID, 3), the log gain clipped to +-MAX_LOG_GAIN.
    """
    low, span = stretch_limits(feats)
    matrix = (np.eye(3) + glob[:9].reshape(3, 3)) / span[None, :]
    offset = glob[9:12] - matrix @ low
    steps = _softmax(glob[12:].reshape(3, CURVE_DEGREE))
    curves = np.concatenate([np.zeros((3, 1)), np.cumsum(steps, axis=1)], axis=1)
    curves[:, -1] = 1.0
    log_gain = np.clip(local[..., :3], -MAX_LOG_GAIN, MAX_LOG_GAIN)
    veil = local[..., 3:]
    return {"matrix": matrix, "offset": offset, "curves": curves, "log_gain": log_gain, "veil": veil}
