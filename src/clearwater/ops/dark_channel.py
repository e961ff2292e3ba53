"""Dark channel prior dehazing (K. He, J. Sun, X. Tang, "Single image haze removal using
dark channel prior", CVPR 2009 / IEEE TPAMI 33(12), 2011).

Haze model ``I = J t + A (1 - t)``. The pieces, each a function here:

- dark channel (Eq. 5): ``dark(I)(x) = min_{y in Omega(x)} min_c I_c(y)``, a square
  patch Omega (default 15);
- atmospheric light A (Sec. 4.4): from the brightest 0.1 % of the dark channel. He
  takes the single brightest input pixel among them (``mode="brightest"``); the
  default ``mode="mean"`` averages their colours, which is steadier from frame to frame
  and between resolutions;
- transmission (Eq. 12): ``t = 1 - omega * dark(I / A)``, omega = 0.95 keeps a little
  haze for depth perception;
- refinement: the guided filter (He et al. 2010/2013) replaces soft matting;
- recovery (Eq. 22): ``J = (I - A) / max(t, t0) + A``, t0 = 0.1, clamped to 0..1.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .._checks import one_of, positive_int
from .guided_filter import fast_guided_filter, guided_filter

__all__ = ["A_MODES", "dark_channel", "atmospheric_light", "transmission", "recover", "dehaze", "luma"]

#: Valid ``mode`` values of :func:`atmospheric_light`.
A_MODES: tuple[str, ...] = ("mean", "brightest")

#: Rec. 601 luma weights, the gray guide of the guided filter.
LUMA = np.array([0.299, 0.587, 0.114])


def _check_patch(patch: int) -> int:
    return positive_int(patch, name="patch", unit="pixels")


def _rgb(image: np.ndarray, name: str = "image") -> np.ndarray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"{name} must be RGB (H, W, 3), got shape {a.shape}")
    if a.dtype not in (np.uint8, np.float32, np.float64):
        raise TypeError(f"{name} must be uint8 or float32/float64, got dtype {a.dtype}")
    return a


def luma(image: np.ndarray) -> np.ndarray:
    """Rec. 601 gray ``0.299 R + 0.587 G + 0.114 B`` of a float RGB image (float64)."""
    return _rgb(image).astype(np.float64) @ LUMA


def dark_channel(image: np.ndarray, *, patch: int = 15) -> np.ndarray:
    """Minimum over the channels, then over a ``patch x patch`` square (He Eq. 5).

    The square is centred; near the border only its part inside the image counts
    (OpenCV ``erode``, whose border value is the dtype's maximum). Returns ``(H, W)`` in
    the input dtype.
    """
    a = _rgb(image)
    k = _check_patch(patch)
    m = np.min(a, axis=2)
    if k == 1:
        return m
    return cv2.erode(m, np.ones((k, k), np.uint8))


def atmospheric_light(
    image: np.ndarray, dark: np.ndarray, *, top_fraction: float = 0.001, mode: str = "mean"
) -> np.ndarray:
    """Atmospheric light A from the ``top_fraction`` brightest pixels of the dark channel.

    Parameters
    ----------
    image : ndarray
        RGB ``(H, W, 3)``, uint8 or float.
    dark : ndarray
        Its dark channel ``(H, W)``.
    top_fraction : float
        Fraction of pixels kept, in (0, 1]; He uses 0.001. At least one pixel.
    mode : {"mean", "brightest"}
        Mean colour of those pixels, or the one with the largest R+G+B (He 2011).

    Returns
    -------
    ndarray
        float64 ``(3,)`` on the 0..1 scale.
    """
    a = _rgb(image)
    d = np.asarray(dark)
    if d.shape != a.shape[:2]:
        raise ValueError(f"dark must have the image's shape {a.shape[:2]}, got {d.shape}")
    if not (0.0 < float(top_fraction) <= 1.0):
        raise ValueError(f"top_fraction must lie in (0, 1], got {top_fraction!r}")
    one_of(mode, A_MODES, name="mode")
    flat = d.reshape(-1)
    n = max(1, int(flat.size * float(top_fraction)))
    idx = np.argpartition(flat, flat.size - n)[flat.size - n :]
    colours = a.reshape(-1, 3)[idx].astype(np.float64)
    scale = 1.0 / 255.0 if a.dtype == np.uint8 else 1.0
    if mode == "mean":
        return colours.mean(axis=0) * scale
    return colours[np.argmax(colours.sum(axis=1))] * scale


def transmission(image: np.ndarray, atmospheric: np.ndarray, *, omega: float = 0.95, patch: int = 15) -> np.ndarray:
    """Coarse transmission ``t = 1 - omega * dark(I / A)`` (He Eq. 12), float64 ``(H, W)``."""
    a = _rgb(image)
    A = np.asarray(atmospheric, dtype=np.float64)
    if A.shape != (3,) or not np.all(A > 0):
        raise ValueError(f"atmospheric must be three positive values (0..1 scale), got {A.tolist()}")
    if not (0.0 <= float(omega) <= 1.0):
        raise ValueError(f"omega must lie in [0, 1], got {omega!r}")
    x = a.astype(np.float64) * (1.0 / 255.0 if a.dtype == np.uint8 else 1.0)
    return 1.0 - float(omega) * dark_channel(x / A, patch=patch)


def recover(image: np.ndarray, t: np.ndarray, atmospheric: np.ndarray, *, t0: float = 0.1) -> np.ndarray:
    """Scene radiance ``J = (I - A) / max(t, t0) + A`` (He Eq. 22), clipped to 0..1, float64."""
    a = _rgb(image)
    A = np.asarray(atmospheric, dtype=np.float64)
    if A.shape != (3,):
        raise ValueError(f"atmospheric must have shape (3,), got {A.shape}")
    if not (0.0 < float(t0) <= 1.0):
        raise ValueError(f"t0 must lie in (0, 1], got {t0!r}")
    tt = np.asarray(t, dtype=np.float64)
    if tt.shape != a.shape[:2]:
        raise ValueError(f"t must have the image's shape {a.shape[:2]}, got {tt.shape}")
    x = a.astype(np.float64) * (1.0 / 255.0 if a.dtype == np.uint8 else 1.0)
    j = (x - A) / np.maximum(tt, float(t0))[..., None] + A
    return np.clip(j, 0.0, 1.0)


def dehaze(
    image: np.ndarray,
    *,
    patch: int = 15,
    omega: float = 0.95,
    t0: float = 0.1,
    radius: int = 60,
    eps: float = 1e-4,
    top_fraction: float = 0.001,
    mode: str = "mean",
    scale: int = 1,
    atmospheric: np.ndarray | None = None,
) -> np.ndarray:
    """He's complete method, plainly: dark channel, A, t, guided filter, recovery.

    ``scale > 1`` refines t with the fast guided filter instead of the full one.
    ``atmospheric`` given skips the estimate of A. Returns float64 RGB in 0..1.
    """
    a = _rgb(image)
    x = a.astype(np.float64) * (1.0 / 255.0 if a.dtype == np.uint8 else 1.0)
    if atmospheric is None:
        atmospheric = atmospheric_light(x, dark_channel(x, patch=patch), top_fraction=top_fraction, mode=mode)
    A = np.maximum(np.asarray(atmospheric, dtype=np.float64), 1.0 / 255.0)
    t = transmission(x, A, omega=omega, patch=patch)
    gray = x @ LUMA
    if scale == 1:
        t = guided_filter(gray, t, radius=radius, eps=eps)
    else:
        t = fast_guided_filter(gray, t, radius=radius, eps=eps, scale=scale)
    if not math.isfinite(float(t.mean())):
        raise ValueError("transmission is not finite; check the image and atmospheric light")
    return recover(x, t, A, t0=t0)
