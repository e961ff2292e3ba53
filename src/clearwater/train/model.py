"""The learned method's network and transform in PyTorch, for training only.

The same architecture as :mod:`clearwater.nn.network` (which runs it in numpy for
enhancing) and the same transform as :mod:`clearwater.ops.adaptive_transform`, written
with differentiable torch operations. Parameter names match
:data:`clearwater.nn.network.WEIGHT_SHAPES`, so :func:`export_weights` is a plain copy.
"""

from __future__ import annotations

import math

import numpy as np

from ..nn.network import (
    CHANNELS,
    CURVE_DEGREE,
    HIDDEN,
    LOG_EPS,
    MAX_LOG_GAIN,
    MIN_SPAN,
    N_FEATURES,
    N_GLOBAL,
    N_INPUT,
    N_LOCAL,
    WEIGHT_SHAPES,
)
from ._torch import torch

nn = torch.nn
F = torch.nn.functional

__all__ = ["Predictor", "apply_transform", "export_weights", "load_weights"]


class Predictor(nn.Module):
    """Thumbnail ``(B, 3, THUMB, THUMB)`` in 0..1 and statistics ``(B, N_FEATURES)`` -> raw outputs."""

    def __init__(self) -> None:
        super().__init__()
        cin = N_INPUT
        for k, cout in enumerate(CHANNELS):
            setattr(self, f"conv{k}", nn.Conv2d(cin, cout, 3, stride=2, padding=1))
            cin = cout
        self.hidden = nn.Linear(CHANNELS[-1] + N_FEATURES, HIDDEN)
        self.global_out = nn.Linear(HIDDEN, N_GLOBAL)
        self.local_out = nn.Linear(CHANNELS[2] + HIDDEN, N_LOCAL)
        for head in (self.global_out, self.local_out):  # start from the per-channel stretch
            nn.init.zeros_(head.weight)
            nn.init.zeros_(head.bias)

    def forward(self, thumb: torch.Tensor, feats: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = torch.cat([thumb - 0.5, torch.log(thumb + LOG_EPS) * 0.25], dim=1)
        maps = []
        for k in range(len(CHANNELS)):
            x = F.relu(getattr(self, f"conv{k}")(x))
            maps.append(x)
        pooled = torch.cat([maps[-1].mean(dim=(2, 3)), feats], dim=1)
        hidden = F.relu(self.hidden(pooled))
        glob = self.global_out(hidden)
        grid = maps[2].permute(0, 2, 3, 1)  # (B, g, g, C)
        local_in = torch.cat([grid, hidden[:, None, None, :].expand(*grid.shape[:3], HIDDEN)], dim=3)
        return glob, self.local_out(local_in)


def _decode(glob: torch.Tensor, local: torch.Tensor, feats: torch.Tensor):
    b = glob.shape[0]
    low = feats[:, 6:9].to(glob.dtype)
    span = torch.clamp(feats[:, 18:21].to(glob.dtype) - low, min=MIN_SPAN)
    matrix = (torch.eye(3, dtype=glob.dtype)[None] + glob[:, :9].reshape(b, 3, 3)) / span[:, None, :]
    offset = glob[:, 9:12] - torch.einsum("bij,bj->bi", matrix, low)
    steps = torch.softmax(glob[:, 12:].reshape(b, 3, CURVE_DEGREE), dim=2)
    curves = torch.cat([torch.zeros(b, 3, 1, dtype=glob.dtype), torch.cumsum(steps, dim=2)], dim=2)
    log_gain = torch.clamp(local[..., :3], -MAX_LOG_GAIN, MAX_LOG_GAIN).permute(0, 3, 1, 2)
    veil = local[..., 3:].permute(0, 3, 1, 2)
    return matrix, offset, curves, log_gain, veil


def apply_transform(image: torch.Tensor, glob: torch.Tensor, local: torch.Tensor, feats: torch.Tensor) -> torch.Tensor:
    """The adaptive transform of ``image`` ``(B, 3, H, W)`` in 0..1 given the raw outputs and the statistics."""
    matrix, offset, curves, log_gain, veil = _decode(glob, local, feats)
    size = image.shape[2:]
    gain = F.interpolate(torch.exp(log_gain), size=size, mode="bilinear", align_corners=False)
    v = (image - F.interpolate(veil, size=size, mode="bilinear", align_corners=False)) * gain
    u = torch.einsum("bij,bjhw->bihw", matrix, v) + offset[:, :, None, None]
    u = torch.clamp(u, 0.0, 1.0)
    n = CURVE_DEGREE
    up, down = [torch.ones_like(u)], [torch.ones_like(u)]
    for _ in range(n):  # u^k and (1 - u)^k by repeated products, cheaper than pow
        up.append(up[-1] * u)
        down.append(down[-1] * (1.0 - u))
    out = sum(math.comb(n, k) * curves[:, :, k, None, None] * up[k] * down[n - k] for k in range(n + 1))
    return torch.clamp(out, 0.0, 1.0)


def export_weights(model: Predictor) -> dict[str, np.ndarray]:
    """The model's parameters as float32 arrays named as :data:`WEIGHT_SHAPES`."""
    state = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in model.state_dict().items()}
    if set(state) != set(WEIGHT_SHAPES) or any(state[k].shape != s for k, s in WEIGHT_SHAPES.items()):
        raise RuntimeError("the torch model's parameters do not match clearwater.nn.network.WEIGHT_SHAPES")
    return state


def load_weights(model: Predictor, weights: dict[str, np.ndarray]) -> Predictor:
    """Load numpy weights (from :func:`export_weights` or a weights file) into ``model``."""
    model.load_state_dict({k: torch.from_numpy(np.array(v, dtype=np.float32)) for k, v in weights.items()})
    return model
