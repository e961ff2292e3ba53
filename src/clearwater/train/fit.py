"""The training loop of the learned method (PyTorch, CPU).

Each step draws a batch of examples (with replacement, in proportion to their weights),
takes a random ``crop x crop`` window of each (and a random horizontal flip), makes the
network's thumbnail and statistics of the raw window with the same numpy functions
that enhancing uses (:func:`clearwater.nn.network.thumbnail`,
:func:`~clearwater.nn.network.features`), predicts the transform, applies it to the raw
window and compares it with the reference window.

The loss is the mean over the batch of ``log(MSE + 1e-5)``: minimising it maximises
the mean PSNR over images (``PSNR = -10 log10 MSE``), which is how methods are ranked
here, rather than the PSNR of the pooled error, which the worst images dominate.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..nn.network import features
from ..nn.thumbnail_fast import thumbnail_u8 as thumbnail
from ._torch import torch
from .data import Examples
from .model import Predictor, apply_transform, export_weights, load_weights

__all__ = ["TrainConfig", "fit", "evaluate"]


@dataclass(frozen=True)
class TrainConfig:
    """Settings of one training run (all of them go into the weights file's metadata)."""

    epochs: int = 40
    batch_size: int = 32
    learning_rate: float = 3e-3
    weight_decay: float = 1e-4
    crop: int = 128
    seed: int = 0
    threads: int = 2

    def check(self) -> None:
        for name in ("epochs", "batch_size", "crop", "threads"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if not (self.learning_rate > 0 and math.isfinite(self.learning_rate)):
            raise ValueError(f"learning_rate must be positive, got {self.learning_rate!r}")


def _inputs(raw: np.ndarray) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Thumbnails, statistics and the image itself as tensors, for uint8 ``(B, S, S, 3)``."""
    thumbs = np.stack([thumbnail(r) for r in raw])
    feats = np.stack([features(t) for t in thumbs])
    image = torch.from_numpy(raw.astype(np.float32) / 255.0).permute(0, 3, 1, 2)
    return torch.from_numpy(thumbs).permute(0, 3, 1, 2), torch.from_numpy(feats), image


def _crops(ex: Examples, idx: np.ndarray, crop: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    size = ex.raw.shape[1]
    if crop > size:
        raise ValueError(f"crop {crop} is larger than the examples ({size} px)")
    raws, refs = [], []
    for i in idx:
        y, x = rng.integers(0, size - crop + 1, size=2)
        r, t = ex.raw[i, y : y + crop, x : x + crop], ex.reference[i, y : y + crop, x : x + crop]
        if rng.uniform() < 0.5:
            r, t = r[:, ::-1], t[:, ::-1]
        raws.append(r)
        refs.append(t)
    return np.ascontiguousarray(np.stack(raws)), np.ascontiguousarray(np.stack(refs))


def _loss(out: torch.Tensor, ref: torch.Tensor) -> torch.Tensor:
    mse = ((out - ref) ** 2).mean(dim=(1, 2, 3))
    return torch.log(mse + 1e-5).mean()


def evaluate(model: Predictor, ex: Examples, batch_size: int = 64) -> dict[str, float]:
    """Mean PSNR (dB, whole examples, 8-bit reference) per kind of example."""
    scores: dict[str, list[float]] = {}
    model.eval()
    with torch.no_grad():
        for start in range(0, len(ex), batch_size):
            sl = slice(start, start + batch_size)
            thumbs, feats, image = _inputs(ex.raw[sl])
            glob, local = model(thumbs, feats)
            out = apply_transform(image, glob, local, feats).permute(0, 2, 3, 1).numpy()
            out8 = np.clip(np.rint(out * 255.0), 0, 255)
            mse = ((out8 - ex.reference[sl].astype(np.float64)) ** 2).mean(axis=(1, 2, 3))
            for kind, m in zip(ex.kind[sl], mse, strict=True):
                scores.setdefault(kind, []).append(10.0 * math.log10(255.0**2 / max(m, 1e-10)))
    model.train()
    return {k: float(np.mean(v)) for k, v in sorted(scores.items())}


def fit(
    train: Examples,
    config: TrainConfig,
    *,
    val: Examples | None = None,
    init: dict[str, np.ndarray] | None = None,
    progress: Callable[[int, int, float], None] | None = None,
    log: Callable[[str], None] | None = None,
    checkpoint: Callable[[dict[str, np.ndarray], dict], None] | None = None,
) -> tuple[dict[str, np.ndarray], list[dict]]:
    """Train (or, from ``init`` weights, fine-tune) the predictor; return its weights and a history.

    ``progress(step, steps, loss)`` is called after every step; ``log`` gets one line
    per epoch with the validation PSNR per kind when ``val`` is given;
    ``checkpoint(weights, record)`` gets the weights after every epoch.
    """
    config.check()
    if len(train) == 0:
        raise ValueError("no training examples")
    torch.manual_seed(config.seed)
    torch.set_num_threads(config.threads)
    rng = np.random.default_rng(config.seed)
    model = Predictor()
    if init is not None:
        load_weights(model, init)
    opt = torch.optim.AdamW(model.parameters(), lr=config.learning_rate, weight_decay=config.weight_decay)
    per_epoch = max(1, len(train) // config.batch_size)
    steps = config.epochs * per_epoch
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=config.learning_rate, total_steps=steps, pct_start=0.1)
    p = train.weight / train.weight.sum()
    history: list[dict] = []
    step = 0
    for epoch in range(config.epochs):
        start, total = time.perf_counter(), 0.0
        for _ in range(per_epoch):
            idx = rng.choice(len(train), size=config.batch_size, p=p)
            raw, ref = _crops(train, idx, config.crop, rng)
            thumbs, feats, image = _inputs(raw)
            target = torch.from_numpy(ref.astype(np.float32) / 255.0).permute(0, 3, 1, 2)
            glob, local = model(thumbs, feats)
            loss = _loss(apply_transform(image, glob, local, feats), target)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            total += loss.item()
            if progress:
                progress(step, steps, loss.item())
        record: dict[str, Any] = {"epoch": epoch + 1, "loss": total / per_epoch, "seconds": time.perf_counter() - start}
        if val is not None and len(val):
            record["val_psnr"] = evaluate(model, val)
        history.append(record)
        if checkpoint:
            checkpoint(export_weights(model), record)
        if log:
            val_text = "  ".join(f"{k} {v:.2f}" for k, v in record.get("val_psnr", {}).items())
            log(f"epoch {epoch + 1}/{config.epochs}  loss {record['loss']:.4f}  {record['seconds']:.1f} s  {val_text}")
    return export_weights(model), history


def config_dict(config: TrainConfig) -> dict:
    """The settings as a plain dict (for metadata)."""
    return asdict(config)
