"""How sure a mean score over a small image set is: bootstrap confidence intervals.

A paired set of 18 images (``uieb_t90_subset``) gives a mean PSNR whose value would
move by a dB or more with another 18 images of the same kind, so a mean alone does
not say whether a method beats another or misses a target. These functions resample
the images (or, with ``groups``, whole scenes, for sets holding several frames of one
scene, as ``lsui_test_sample`` does) and report the percentile bootstrap interval
(B. Efron and R. J. Tibshirani, *An Introduction to the Bootstrap*, 1993, ch. 13).
With ``groups`` it is the cluster bootstrap: a resample draws scenes with replacement
and keeps all of a drawn scene's images, so near-duplicates do not count as
independent evidence.

The percentile interval is a little too narrow for very small sets (it covers less
than its nominal level below about 20 independent samples); read it as a lower bound
of the uncertainty, not a guarantee.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Interval", "bootstrap_mean", "bootstrap_difference"]


@dataclass(frozen=True)
class Interval:
    """A mean with its bootstrap interval ``[low, high]`` at ``level``."""

    mean: float
    low: float
    high: float
    level: float
    #: share of the resamples whose mean is above 0 (meaningful for differences)
    above_zero: float


def _check(values: ArrayLike, name: str) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if v.ndim != 1 or v.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D sequence of scores, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: scores must be finite (an identical pair gives PSNR inf; leave it out)")
    return v


def _resampled_means(v: np.ndarray, groups: Sequence[int] | None, resamples: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if groups is None:
        idx = rng.integers(0, v.size, size=(resamples, v.size))
        return v[idx].mean(axis=1)
    g = np.asarray(groups)
    if g.shape != v.shape:
        raise ValueError(f"groups: expected one label per score ({v.size}), got {g.size}")
    _, label = np.unique(g, return_inverse=True)
    k = int(label.max()) + 1
    sums = np.bincount(label, weights=v, minlength=k)
    counts = np.bincount(label, minlength=k).astype(np.float64)
    # Each resample draws k scenes with replacement; its mean is over all their images.
    picks = rng.integers(0, k, size=(resamples, k)) + k * np.arange(resamples)[:, None]
    draws = np.bincount(picks.ravel(), minlength=resamples * k).reshape(resamples, k).astype(np.float64)
    return (draws @ sums) / (draws @ counts)


def bootstrap_mean(
    values: Sequence[float],
    *,
    groups: Sequence[int] | None = None,
    level: float = 0.95,
    resamples: int = 10000,
    seed: int = 0,
) -> Interval:
    """The mean of ``values`` and its percentile bootstrap interval at ``level``.

    ``groups`` (one label per value) resamples whole groups instead of single values.
    Deterministic for a given ``seed``.
    """
    if not 0.0 < level < 1.0:
        raise ValueError(f"level: must be in (0, 1), got {level}")
    if resamples < 100:
        raise ValueError(f"resamples: need at least 100 for an interval, got {resamples}")
    v = _check(values, "values")
    means = _resampled_means(v, groups, resamples, seed)
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return Interval(float(v.mean()), float(low), float(high), level, float(np.mean(means > 0.0)))


def bootstrap_difference(a: Sequence[float], b: Sequence[float], **kwargs) -> Interval:
    """The mean of the paired differences ``a - b`` (the same images scored two ways)
    and its bootstrap interval; ``above_zero`` is the share of resamples in which ``a``
    wins. Takes the keyword arguments of :func:`bootstrap_mean`."""
    x, y = _check(a, "a"), _check(b, "b")
    if x.shape != y.shape:
        raise ValueError(f"a and b must score the same images: {x.size} against {y.size} scores")
    return bootstrap_mean(x - y, **kwargs)
