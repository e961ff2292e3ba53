"""A task-based measure: feature matches that survive a RANSAC homography.

Robots navigate and build maps from feature matches, so an enhancement that helps
a person but removes texture (or invents it) should show here. For two views of a
scene, keypoints are detected and described (ORB, Rublee et al. ICCV 2011; SIFT,
Lowe IJCV 2004, where OpenCV has it), matched by brute force with Lowe's ratio
test (0.8), and a homography is fitted with RANSAC (``cv2.findHomography``,
reprojection threshold 3 px). The measure is the number of inlier matches.

Protocol for still images (``synthetic_view``): a dataset of single images has no
second view, so each image is paired with a copy of itself seen through a fixed
homography (4 degrees of rotation, 0.92 scale, a mild perspective tilt, 2 % shift),
applied to the RAW image before any enhancement; each view is then enhanced on its
own, as a robot would enhance each frame. For video, consecutive frames are the pairs.
"""

from __future__ import annotations

from collections.abc import Iterable

import cv2
import numpy as np

__all__ = [
    "DETECTORS",
    "detectors_available",
    "count_homography_inliers",
    "feature_matches",
    "synthetic_view",
    "consecutive_matches",
]

DETECTORS = ("orb", "sift")
_RATIO = 0.8
_RANSAC_PX = 3.0


def detectors_available() -> tuple[str, ...]:
    """The detectors this OpenCV build has (SIFT is in the main module since 4.4)."""
    return tuple(d for d in DETECTORS if d == "orb" or hasattr(cv2, "SIFT_create"))


def _detector(name: str, max_features: int):
    if name == "orb":
        return cv2.ORB.create(nfeatures=max_features), cv2.NORM_HAMMING
    if name == "sift":
        if not hasattr(cv2, "SIFT_create"):
            raise ValueError("detector 'sift': this OpenCV build has no SIFT")
        return cv2.SIFT_create(nfeatures=max_features), cv2.NORM_L2
    raise ValueError(f"detector must be one of {', '.join(DETECTORS)}, got {name!r}")


def _gray(image: np.ndarray) -> np.ndarray:
    if image.ndim == 2:
        return image
    return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)


def count_homography_inliers(
    image_a: np.ndarray, image_b: np.ndarray, *, detector: str = "orb", max_features: int = 2000
) -> int:
    """Number of ratio-test matches between two RGB uint8 images that are RANSAC homography inliers.

    Returns 0 when fewer than 4 matches survive the ratio test (no homography can be fitted).
    """
    det, norm = _detector(detector, max_features)
    ka, da = det.detectAndCompute(_gray(image_a), None)
    kb, db = det.detectAndCompute(_gray(image_b), None)
    if da is None or db is None or len(ka) < 2 or len(kb) < 2:
        return 0
    pairs = cv2.BFMatcher(norm).knnMatch(da, db, k=2)
    good = [m for m, n in (p for p in pairs if len(p) == 2) if m.distance < _RATIO * n.distance]
    if len(good) < 4:
        return 0
    src = np.array([ka[m.queryIdx].pt for m in good], dtype=np.float32).reshape(-1, 1, 2)
    dst = np.array([kb[m.trainIdx].pt for m in good], dtype=np.float32).reshape(-1, 1, 2)
    _, mask = cv2.findHomography(src, dst, cv2.RANSAC, _RANSAC_PX)
    return 0 if mask is None else int(mask.sum())


def synthetic_view(image: np.ndarray) -> np.ndarray:
    """The fixed second view of the still-image protocol (see the module docstring)."""
    h, w = image.shape[:2]
    centre = (w / 2.0, h / 2.0)
    affine = cv2.getRotationMatrix2D(centre, 4.0, 0.92)
    hom = np.vstack([affine, [0.0, 0.0, 1.0]])
    hom[0, 2] += 0.02 * w
    hom[2, 0] = 0.04 / max(w, 1)  # mild perspective tilt
    return cv2.warpPerspective(image, hom, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


def feature_matches(
    raw: np.ndarray, enhance, *, other: np.ndarray | None = None, detectors: Iterable[str] | None = None
) -> dict[str, tuple[int, int]]:
    """Inliers between two views, raw against enhanced: ``{detector: (raw, enhanced)}``.

    ``other`` is the second raw view (the next video frame); by default the fixed
    :func:`synthetic_view` of ``raw``. ``enhance`` takes and returns an RGB uint8 image.
    """
    if other is None:
        other = synthetic_view(raw)
    out_a, out_b = enhance(raw), enhance(other)
    result = {}
    for name in detectors or detectors_available():
        result[name] = (
            count_homography_inliers(raw, other, detector=name),
            count_homography_inliers(out_a, out_b, detector=name),
        )
    return result


def consecutive_matches(frames: Iterable[np.ndarray], *, detector: str = "orb", step: int = 1) -> list[int]:
    """Inliers between frame t and frame t + step, for every t of a sequence."""
    frames = list(frames)
    return [count_homography_inliers(frames[i], frames[i + step], detector=detector) for i in range(len(frames) - step)]
