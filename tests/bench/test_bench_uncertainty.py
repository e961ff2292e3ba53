"""Bootstrap intervals of mean scores."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clearwater.bench.uncertainty import bootstrap_difference, bootstrap_mean


def test_interval_matches_the_normal_theory_interval_on_a_large_sample():
    v = np.random.default_rng(1).normal(20.0, 3.0, size=400)
    ci = bootstrap_mean(v, resamples=20000)
    half = 1.96 * v.std(ddof=1) / math.sqrt(v.size)  # about 0.29
    assert ci.mean == pytest.approx(v.mean())
    assert ci.low == pytest.approx(v.mean() - half, abs=0.05 * half * 2)
    assert ci.high == pytest.approx(v.mean() + half, abs=0.05 * half * 2)


def test_intervals_cover_the_true_mean_about_as_often_as_their_level():
    rng = np.random.default_rng(2)
    covered = 0
    trials = 300
    for s in range(trials):
        ci = bootstrap_mean(rng.normal(5.0, 1.0, size=60), resamples=2000, seed=s)
        covered += ci.low <= 5.0 <= ci.high
    assert 0.90 <= covered / trials <= 0.985


def test_same_seed_same_interval_and_another_seed_nearly_so():
    v = np.random.default_rng(3).normal(size=30)
    assert bootstrap_mean(v, seed=7) == bootstrap_mean(v, seed=7)
    a, b = bootstrap_mean(v, seed=7), bootstrap_mean(v, seed=8)
    assert abs(a.low - b.low) < 0.05 and abs(a.high - b.high) < 0.05


def test_scene_groups_keep_duplicates_from_counting_twice():
    v = np.random.default_rng(4).normal(0.0, 1.0, size=40)
    doubled = np.repeat(v, 2)  # every image twice, as near-duplicate frames of one scene
    groups = np.repeat(np.arange(40), 2)
    alone = bootstrap_mean(v, resamples=20000)
    grouped = bootstrap_mean(doubled, groups=groups, resamples=20000)
    naive = bootstrap_mean(doubled, resamples=20000)
    width = alone.high - alone.low
    assert grouped.high - grouped.low == pytest.approx(width, rel=0.05)
    # Treating the copies as independent narrows the interval by about sqrt(2).
    assert (naive.high - naive.low) == pytest.approx(width / math.sqrt(2), rel=0.08)


def test_paired_difference_and_share_of_wins():
    rng = np.random.default_rng(5)
    b = rng.normal(20.0, 3.0, size=50)
    same = bootstrap_difference(b, b)
    assert (same.mean, same.low, same.high, same.above_zero) == (0.0, 0.0, 0.0, 0.0)
    better = bootstrap_difference(b + 1.0 + rng.normal(0.0, 0.1, size=50), b)
    assert 0.9 < better.low < better.mean < better.high < 1.1
    assert better.above_zero == 1.0
    # A paired interval is far narrower than the two sets' own intervals overlap suggests.
    assert better.high - better.low < 0.2 * (bootstrap_mean(b).high - bootstrap_mean(b).low)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: bootstrap_mean([]), "values: expected a non-empty"),
        (lambda: bootstrap_mean([1.0, math.inf]), "values: scores must be finite"),
        (lambda: bootstrap_mean([1.0, 2.0], level=1.0), "level: must be in"),
        (lambda: bootstrap_mean([1.0, 2.0], resamples=10), "resamples: need at least 100"),
        (lambda: bootstrap_mean([1.0, 2.0], groups=[0]), "groups: expected one label per score"),
        (lambda: bootstrap_difference([1.0, 2.0], [1.0]), "a and b must score the same images"),
    ],
)
def test_bad_input_names_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()
