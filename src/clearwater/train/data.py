"""Training examples for the learned method: real pairs, and pairs rendered through water.

Every example is a raw image and the reference it should become, both resized to
``size x size`` (an area average: the network sees a thumbnail of the whole frame, and
the transform it predicts lives in coordinates relative to the frame, so the aspect
ratio does not matter). Three sources:

* **Pairs** from folders (``raw/`` and ``reference/``, or any layout that
  :func:`clearwater.bench.datasets.find_dataset` knows).
* **Lamp-lit renders**: a reference seen through lamp-lit water with the project's
  renderer (:func:`clearwater.synth.render_underwater`): a random wall, floor or tunnel,
  one to three random lamps, random water, particles and sensor noise. The reference
  is the ground truth.
* **Evenly lit renders**: the same with daylight from above (no lamps).

Water for the renders is a random mixture of two of :data:`TRAIN_WATERS` at a random
turbidity. :data:`HELD_OUT_WATERS` are never used, so a benchmark can render with them
and measure the method on water it was not trained on.

A split is made by hashing file names (:func:`split_pairs`), so it does not depend on
the order in which files are listed and a file stays on its side when others are added.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..synth.geometry import distance_map
from ..synth.render import Lamp, render_underwater
from ..synth.water import WaterType, get_water

__all__ = [
    "Pair",
    "TRAIN_WATERS",
    "HELD_OUT_WATERS",
    "find_pairs",
    "split_pairs",
    "load_pair",
    "random_render",
    "Examples",
    "build_examples",
]

#: The water types that training renders mix.
TRAIN_WATERS = (
    "ocean-I",
    "ocean-IA",
    "ocean-IB",
    "ocean-III",
    "coastal-1C",
    "coastal-3C",
    "coastal-7C",
    "coastal-9C",
    "mine-yellow",
)
#: Water types no training render uses (the demo's brown, green and blue waters).
HELD_OUT_WATERS = ("mine-brown", "coastal-5C", "ocean-II")


@dataclass(frozen=True)
class Pair:
    """A raw image and its reference, with the name of the set it comes from."""

    raw: Path
    reference: Path
    source: str


def find_pairs(folders: Sequence[str | Path]) -> list[Pair]:
    """Every (raw, reference) pair in the given dataset folders, in a stable order.

    Raises ValueError naming a folder that holds no pair.
    """
    from ..bench.datasets import find_dataset

    pairs: list[Pair] = []
    for folder in folders:
        ds = find_dataset(folder)
        found = [Pair(i.path, i.reference, Path(folder).name) for i in ds.items if i.reference is not None]
        if not found:
            raise ValueError(f"training folder {folder}: no raw/reference pairs found (layout {ds.layout})")
        pairs.extend(found)
    return pairs


def _side(name: str, seed: int) -> float:
    digest = hashlib.sha256(f"{seed}:{name}".encode()).digest()
    return int.from_bytes(digest[:8], "little") / 2.0**64


def split_pairs(pairs: Sequence[Pair], *, val_fraction: float, seed: int) -> tuple[list[Pair], list[Pair]]:
    """Split pairs into (train, validation) by a hash of the set and file name."""
    if not 0.0 <= val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in [0, 1), got {val_fraction!r}")
    train: list[Pair] = []
    val: list[Pair] = []
    for p in pairs:
        (val if _side(f"{p.source}/{p.raw.name}", seed) < val_fraction else train).append(p)
    return train, val


def _read_rgb(path: Path) -> np.ndarray:
    from ..io.image import read_image

    image = read_image(path)
    if image.dtype != np.uint8:
        image = np.clip(np.rint(image.astype(np.float64) * 255.0), 0, 255).astype(np.uint8)
    return image


def _area(image: np.ndarray, size: int) -> np.ndarray:
    return cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)


def load_pair(pair: Pair, size: int) -> tuple[np.ndarray, np.ndarray]:
    """The raw image and its reference as ``size x size`` uint8 RGB.

    Raises ValueError when the two differ in size (they must be pixel-aligned).
    """
    raw, ref = _read_rgb(pair.raw), _read_rgb(pair.reference)
    if raw.shape != ref.shape:
        raise ValueError(f"pair {pair.raw} / {pair.reference}: sizes differ ({raw.shape[:2]} vs {ref.shape[:2]})")
    return _area(raw, size), _area(ref, size)


def _random_water(rng: np.random.Generator, most_turbid: float) -> WaterType:
    a, b = rng.choice(len(TRAIN_WATERS), size=2, replace=False)
    wa, wb = get_water(TRAIN_WATERS[a]), get_water(TRAIN_WATERS[b])
    t = rng.uniform()
    turbidity = float(np.exp(rng.uniform(np.log(0.3), np.log(most_turbid))))
    c = turbidity * ((1 - t) * wa.c + t * wb.c)
    s = turbidity * ((1 - t) * wa.b + t * wb.b)
    return WaterType("train-mix", tuple(c), tuple(s), "training mixture", "clearwater.train", wa.water_class)


def _random_depth(rng: np.random.Generator, size: int, fov: float) -> np.ndarray:
    kind = rng.choice(["wall", "floor", "tunnel"], p=[0.45, 0.3, 0.25])
    if kind == "tunnel":
        return distance_map(
            "tunnel", (size, size), radius=rng.uniform(0.8, 3.0), length=rng.uniform(3.0, 20.0), fov_deg=fov
        )
    edge = 85.0 - fov / 2.0  # beyond this the plane turns edge-on inside the field of view
    tilt = rng.uniform(-min(55.0, edge), min(55.0, edge)) if kind == "wall" else rng.uniform(0.6 * edge, edge)
    d = distance_map("wall", (size, size), distance=rng.uniform(0.6, 4.0), tilt_deg=tilt, fov_deg=fov)
    return np.ascontiguousarray(d.T[::-1]) if kind == "floor" else d  # a floor: the wall turned onto its side


def _random_lamps(rng: np.random.Generator) -> tuple[Lamp, ...]:
    lamps = []
    for _ in range(int(rng.integers(1, 4))):
        pos = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.2), rng.uniform(-0.1, 0.1)])
        target = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(1.0, 4.0)])
        axis = (target - pos) / np.linalg.norm(target - pos)
        lamps.append(
            Lamp(tuple(pos), tuple(axis), half_angle_deg=rng.uniform(15.0, 50.0), intensity=rng.uniform(0.5, 1.5))
        )
    return tuple(lamps)


def random_render(clean_u8: np.ndarray, rng: np.random.Generator, *, lamp_lit: bool) -> np.ndarray:
    """``clean_u8`` (square uint8 RGB) seen through random training water, as uint8.

    ``lamp_lit`` chooses one to three random lamps; otherwise daylight from above.
    """
    size = clean_u8.shape[0]
    fov = rng.uniform(50.0, 90.0)
    depth = _random_depth(rng, size, fov)
    raw = render_underwater(
        clean_u8,
        depth,
        water=_random_water(rng, 2.0 if lamp_lit else 3.0),  # lamp light in more turbid water is all veil
        lamps=_random_lamps(rng) if lamp_lit else (),
        particles=rng.uniform(0.0, 0.8) if lamp_lit else rng.uniform(0.0, 0.3),
        noise=rng.uniform(0.3, 2.0),
        seed=int(rng.integers(2**31)),
        fov_deg=fov,
    )
    return np.clip(np.rint(raw * 255.0), 0, 255).astype(np.uint8)


@dataclass
class Examples:
    """Stacked examples: ``raw`` and ``reference`` ``(N, S, S, 3)`` uint8, a weight and a kind each."""

    raw: np.ndarray
    reference: np.ndarray
    weight: np.ndarray
    kind: list[str]

    def __len__(self) -> int:
        return len(self.kind)


def build_examples(
    pairs: Sequence[Pair],
    *,
    size: int,
    renders_per_pair: float,
    lamp_share: float,
    seed: int,
    weights: dict[str, float] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Examples:
    """Load ``pairs`` and render about ``renders_per_pair`` underwater copies of each reference.

    ``lamp_share`` of the renders are lamp-lit, the rest evenly lit. ``weights`` maps a
    pair's source name to its sampling weight (default 1); renders weigh 1.
    """
    if renders_per_pair < 0 or not 0.0 <= lamp_share <= 1.0:
        raise ValueError(
            f"renders_per_pair must be >= 0 and lamp_share in [0, 1], got {renders_per_pair}, {lamp_share}"
        )
    rng = np.random.default_rng(seed)
    raws, refs, wts, kinds = [], [], [], []
    for k, pair in enumerate(pairs):
        raw, ref = load_pair(pair, size)
        raws.append(raw)
        refs.append(ref)
        wts.append((weights or {}).get(pair.source, 1.0))
        kinds.append(pair.source)
        n = int(renders_per_pair) + int(rng.uniform() < renders_per_pair - int(renders_per_pair))
        for _ in range(n):
            lamp = bool(rng.uniform() < lamp_share)
            raws.append(random_render(ref, rng, lamp_lit=lamp))
            refs.append(ref)
            wts.append(1.0)
            kinds.append("lamp-render" if lamp else "even-render")
        if progress:
            progress(k + 1, len(pairs))
    empty = np.zeros((0, size, size, 3), np.uint8)
    return Examples(
        raw=np.stack(raws) if raws else empty,
        reference=np.stack(refs) if refs else empty,
        weight=np.asarray(wts, dtype=np.float64),
        kind=kinds,
    )
