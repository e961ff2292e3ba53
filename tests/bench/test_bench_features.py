"""The feature-match measure: homography inliers between two views."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.bench.features import (
    consecutive_matches,
    count_homography_inliers,
    detectors_available,
    feature_matches,
    synthetic_view,
)


def _texture(seed=0, size=(240, 320)):
    import cv2

    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, (size[0] // 8, size[1] // 8, 3), dtype=np.uint8)
    img = cv2.resize(base, (size[1], size[0]), interpolation=cv2.INTER_NEAREST)
    return cv2.GaussianBlur(img, (3, 3), 0)


@pytest.mark.parametrize("detector", detectors_available())
def test_a_warped_copy_keeps_many_inliers_and_noise_keeps_few(detector):
    img = _texture()
    same = count_homography_inliers(img, synthetic_view(img), detector=detector)
    flat = count_homography_inliers(img, np.full_like(img, 128), detector=detector)
    assert same >= 50
    assert flat == 0


def test_a_method_that_flattens_the_image_loses_its_matches():
    img = _texture(1)
    result = feature_matches(img, lambda x: np.full_like(x, 90), detectors=["orb"])
    raw, enhanced = result["orb"]
    assert raw >= 50 and enhanced == 0


def test_consecutive_matches_has_one_value_per_pair():
    frames = [_texture(0)] * 3
    counts = consecutive_matches(frames, detector="orb")
    assert len(counts) == 2 and min(counts) > 100


def test_unknown_detector_is_named():
    with pytest.raises(ValueError, match="detector must be one of orb, sift"):
        count_homography_inliers(_texture(), _texture(), detector="surf")
