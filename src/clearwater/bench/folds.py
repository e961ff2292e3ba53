"""Cross-validation folds that keep each scene in one fold.

Paired sets such as ``lsui_test_sample`` hold near-duplicates (several frames of one
scene) and runs of consecutive frames numbered in sequence. With random folds a scene
sits on both sides of a split, and a tuned setting looks better on the held fold than
it will on new scenes: on LSUI a learned colour stage gained +3.2 in PSNR + 30 SSIM
with random folds and +1.9 with scene folds, and then lost on every held-out set
(docs/default-method.md). Grouping: images whose 16x16 thumbnails correlate above a
threshold are one scene (transitively); scenes are then cut into ``k`` contiguous
blocks in the order of their first name, so neighbouring frame numbers stay together.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

__all__ = ["scene_folds", "scene_groups"]


def _thumbnail(image: np.ndarray) -> np.ndarray:
    t = cv2.resize(np.asarray(image, np.float32), (16, 16), interpolation=cv2.INTER_AREA).ravel().astype(np.float64)
    return (t - t.mean()) / (t.std() + 1e-9)


def scene_groups(images: Sequence[np.ndarray], *, threshold: float = 0.9) -> list[int]:
    """A scene label per image: images whose 16x16 thumbnails (z-scored) correlate above
    ``threshold`` share a label, transitively (union-find). Labels are the index of a
    member, not consecutive."""
    if not 0.0 < threshold <= 1.0:
        raise ValueError(f"threshold must lie in (0, 1], got {threshold!r}")
    thumbs = np.array([_thumbnail(im) for im in images])
    corr = thumbs @ thumbs.T / thumbs.shape[1] if len(images) else np.zeros((0, 0))
    parent = list(range(len(images)))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i, j in zip(*np.nonzero(np.triu(corr > threshold, k=1)), strict=True):
        parent[root(int(i))] = root(int(j))
    return [root(i) for i in range(len(images))]


def scene_folds(images: Sequence[np.ndarray], order: Sequence[float], k: int, *, threshold: float = 0.9) -> np.ndarray:
    """Fold index (0..k-1) per image, each scene of :func:`scene_groups` in one fold.

    ``order`` ranks the images (e.g. their frame numbers): scenes are sorted by their
    smallest rank and cut into ``k`` contiguous blocks of about ``n / k`` images.
    """
    n = len(images)
    if len(order) != n:
        raise ValueError(f"order must have one entry per image ({n}), got {len(order)}")
    if isinstance(k, bool) or int(k) != k or not 2 <= k <= max(2, n):
        raise ValueError(f"k must be an integer in 2..{max(2, n)} (the number of images), got {k!r}")
    labels = scene_groups(images, threshold=threshold)
    scenes: dict[int, list[int]] = {}
    for i, lab in enumerate(labels):
        scenes.setdefault(lab, []).append(i)
    rank = np.asarray(order, dtype=np.float64)
    fold = np.empty(n, dtype=int)
    done = 0
    for members in sorted(scenes.values(), key=lambda m: rank[m].min()):
        fold[members] = min(k - 1, done * k // n)
        done += len(members)
    return fold
