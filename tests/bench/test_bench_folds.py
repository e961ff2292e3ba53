"""Scene-grouped cross-validation folds."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.bench.folds import scene_folds, scene_groups


def _scene(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((32, 48, 3))


def test_near_duplicates_share_a_scene_and_others_do_not():
    a = _scene(0)
    images = [a, np.clip(a + 0.01, 0, 1), _scene(1), _scene(2)]
    labels = scene_groups(images)
    assert labels[0] == labels[1]
    assert len({labels[0], labels[2], labels[3]}) == 3


def test_scene_folds_keep_a_scene_in_one_fold_and_balance_the_rest():
    a = _scene(10)
    images = [_scene(i) for i in range(8)] + [a, a * 0.9, a * 0.8]  # a scene of 3 frames, numbered 8-10
    order = list(range(11))
    fold = scene_folds(images, order, 3)
    assert len(set(fold[8:])) == 1  # the scene is not split
    np.testing.assert_array_equal(np.bincount(fold, minlength=3), [4, 4, 3])  # blocks of about 11 / 3
    assert list(fold) == sorted(fold)  # contiguous blocks in the order given


@pytest.mark.parametrize(
    ("kwargs", "match"), [({"k": 1}, "k must be an integer"), ({"k": 3, "order": [0]}, "order must have")]
)
def test_scene_folds_reject_bad_parameters(kwargs, match):
    images = [_scene(i) for i in range(4)]
    with pytest.raises(ValueError, match=match):
        scene_folds(images, kwargs.pop("order", [0, 1, 2, 3]), **kwargs)
