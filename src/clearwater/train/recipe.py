"""One training run from folders of pairs to a weights file, as ``clearwater train`` and ``make train`` do it.

1. Find the pairs and split them by a hash of their names (:func:`~clearwater.train.data.split_pairs`).
2. Build the examples: every pair at ``size`` px, plus renders of its reference
   through random lamp-lit and evenly lit water (:func:`~clearwater.train.data.build_examples`),
   for both sides of the split.
3. Train (:func:`~clearwater.train.fit.fit`), from scratch or from given weights,
   logging the PSNR of the held-out examples after every epoch.
4. Score the held-out split at full resolution with the numpy method itself, against
   the raw input.
5. Write the weights with their metadata, and a manifest of every file that trained
   them (name and SHA-256). After every epoch a checkpoint is written beside them
   (``OUTPUT.checkpoint.npz``, which ``--init`` can continue from); it is removed at the end.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..nn.weights import load_weights, save_weights
from .data import HELD_OUT_WATERS, TRAIN_WATERS, Pair, build_examples, find_pairs, split_pairs
from .fit import TrainConfig, fit

__all__ = ["Recipe", "TrainResult", "train", "score_pairs"]

#: Sampling weight of a pair, by the name of its folder (UIEB has 162 pairs against
#: LSUI's 1,358; weighing it 4 gives the two styles of reference a similar share).
SOURCE_WEIGHTS = {"uieb_train": 4.0}


@dataclass(frozen=True)
class Recipe:
    """Everything that decides a training run besides the data."""

    config: TrainConfig = field(default_factory=TrainConfig)
    size: int = 144
    renders_per_pair: float = 1.0
    lamp_share: float = 0.7
    val_fraction: float = 0.12


@dataclass
class TrainResult:
    output: Path
    train_pairs: int
    val_pairs: int
    examples: int
    seconds: float
    #: held-out split, full resolution: name -> (raw PSNR, enhanced PSNR)
    val_scores: dict[str, tuple[float, float]]
    history: list[dict]


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _manifest(pairs: Sequence[Pair], side: str) -> list[dict]:
    return [
        {
            "set": p.source,
            "raw": p.raw.name,
            "reference": p.reference.name,
            "side": side,
            "raw_sha256": _sha256(p.raw),
            "reference_sha256": _sha256(p.reference),
        }
        for p in pairs
    ]


def score_pairs(pairs: Sequence[Pair], model: str | Path) -> dict[str, tuple[float, float]]:
    """Full-resolution PSNR of each pair's raw image and of its enhancement by ``model``."""
    from ..api import enhance
    from ..io.image import read_image
    from ..metrics import psnr

    out = {}
    for p in pairs:
        raw, ref = read_image(p.raw), read_image(p.reference)
        out[f"{p.source}/{p.raw.name}"] = (
            psnr(raw, ref),
            psnr(enhance(raw, method="clearwater-net", model=str(model)), ref),
        )
    return out


def train(
    folders: Sequence[str | Path],
    output: str | Path,
    recipe: Recipe = Recipe(),
    *,
    init: str | Path | None = None,
    manifest: str | Path | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    log: Callable[[str], None] | None = None,
) -> TrainResult:
    """Train on the pairs in ``folders`` and write the weights to ``output``.

    ``init`` names weights to fine-tune (``""`` for the built-in ones); ``manifest``
    a JSON file to write the list of training files to. ``progress(stage, done, total)``
    is called as examples are built and as training steps run.
    """
    start = time.perf_counter()
    pairs = find_pairs(folders)
    train_pairs, val_pairs = split_pairs(pairs, val_fraction=recipe.val_fraction, seed=recipe.config.seed)
    if not train_pairs:
        raise ValueError(f"no pairs left for training after holding out {recipe.val_fraction:.0%}; give more pairs")
    init_weights = load_weights(init or None)[0] if init is not None else None

    def stage(name: str):
        return (lambda done, total, *_: progress(name, done, total)) if progress else None

    build = dict(size=recipe.size, renders_per_pair=recipe.renders_per_pair, lamp_share=recipe.lamp_share)
    examples = build_examples(
        train_pairs, seed=recipe.config.seed, weights=SOURCE_WEIGHTS, progress=stage("examples"), **build
    )
    val_examples = build_examples(val_pairs, seed=recipe.config.seed + 1, **build) if val_pairs else None
    partial = Path(output).with_name(Path(output).name + ".checkpoint.npz")

    def checkpoint(weights: dict[str, np.ndarray], record: dict) -> None:
        save_weights(partial, weights, {"checkpoint": record})

    weights, history = fit(
        examples,
        recipe.config,
        val=val_examples,
        init=init_weights,
        progress=stage("training"),
        log=log,
        checkpoint=checkpoint,
    )
    meta = {
        "recipe": {**asdict(recipe), "config": asdict(recipe.config)},
        "folders": [Path(f).name for f in folders],
        "train_pairs": len(train_pairs),
        "val_pairs": len(val_pairs),
        "train_waters": list(TRAIN_WATERS),
        "held_out_waters": list(HELD_OUT_WATERS),
        "init": None if init is None else (str(init) or "built-in"),
        "final_loss": history[-1]["loss"] if history else None,
    }
    output = save_weights(output, weights, meta)
    partial.unlink(missing_ok=True)
    scores = score_pairs(val_pairs, output) if val_pairs else {}
    if manifest is not None:
        doc = {**meta, "files": _manifest(train_pairs, "train") + _manifest(val_pairs, "validation")}
        Path(manifest).write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return TrainResult(
        output, len(train_pairs), len(val_pairs), len(examples), time.perf_counter() - start, scores, history
    )
