"""The guided filter (K. He, J. Sun, X. Tang, "Guided image filtering", ECCV 2010 /
IEEE TPAMI 35(6), 2013) and the fast guided filter (K. He and J. Sun, "Fast guided
filter", arXiv:1505.00996, 2015), gray guide.

In every window w_k of radius r the output is a linear function of the guide I,
``q = a_k I + b_k``, with (TPAMI Eq. 7-8)

    a_k = cov_k(I, p) / (var_k(I) + eps),   b_k = mean_k(p) - a_k mean_k(I),

and each pixel averages the coefficients of the windows that hold it (Eq. 9):
``q_i = mean_a(i) I_i + mean_b(i)``. Means are box means over the part of the window
inside the image (He's ``boxfilter(.)/N``), so borders need no padding convention.

The fast version computes ``mean_a`` and ``mean_b`` on the guide and input subsampled
by ``s`` (radius ``r/s``), upsamples them bilinearly and applies them to the
full-resolution guide: O(N/s^2) for the filter, with edges taken from the full guide.
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np

from .._checks import positive_int

__all__ = ["box_mean", "guided_filter_coefficients", "guided_filter", "fast_guided_filter"]


def _check_radius(radius: int) -> int:
    return positive_int(radius, name="radius")


def box_mean(x: np.ndarray, *, radius: int) -> np.ndarray:
    """Mean of ``x`` (2-D, or ``(H, W, C)``) over each ``(2r+1)^2`` window clipped to the image."""
    r = _check_radius(radius)
    a = np.asarray(x)
    if a.dtype not in (np.float32, np.float64):
        a = a.astype(np.float64)
    k = (2 * r + 1, 2 * r + 1)
    s = cv2.boxFilter(a, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    n = _window_counts(a.shape[0], a.shape[1], r, a.dtype.str)
    return s / (n if a.ndim == 2 else n[..., None])


@functools.lru_cache(maxsize=16)
def _window_counts(h: int, w: int, r: int, dtype: str) -> np.ndarray:
    """Pixels of each clipped window: a product of the row and column counts (read-only, cached)."""

    def counts(n: int) -> np.ndarray:
        i = np.arange(n)
        return (np.minimum(i + r, n - 1) - np.maximum(i - r, 0) + 1).astype(np.float64)

    out = (counts(h)[:, None] * counts(w)[None, :]).astype(dtype)
    out.flags.writeable = False
    return out


def _pair(guide: np.ndarray, src: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    g = np.asarray(guide)
    p = np.asarray(src)
    if g.ndim != 2 or g.size == 0:
        raise ValueError(f"guide must be a non-empty 2-D (H, W) array, got shape {g.shape}")
    if p.shape[:2] != g.shape or p.ndim not in (2, 3):
        raise ValueError(f"src must be (H, W) or (H, W, C) with the guide's (H, W) = {g.shape}, got {p.shape}")
    dtype = np.float32 if (g.dtype == np.float32 and p.dtype == np.float32) else np.float64
    return g.astype(dtype, copy=False), p.astype(dtype, copy=False)


def guided_filter_coefficients(guide: np.ndarray, src: np.ndarray, *, radius: int = 60, eps: float = 1e-4):
    """``(mean_a, mean_b)`` of TPAMI Eq. 7-9, each with ``src``'s shape (float32 or float64)."""
    if not (math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps must be a positive number, got {eps!r}")
    g, p = _pair(guide, src)
    gi = g if p.ndim == 2 else g[..., None]
    mean_i = box_mean(g, radius=radius)
    mean_ii = box_mean(g * g, radius=radius)
    mean_p = box_mean(p, radius=radius)
    mean_ip = box_mean(gi * p, radius=radius)
    mi = mean_i if p.ndim == 2 else mean_i[..., None]
    var_i = mean_ii - mean_i * mean_i
    vi = var_i if p.ndim == 2 else var_i[..., None]
    a = (mean_ip - mi * mean_p) / (vi + g.dtype.type(eps))
    b = mean_p - a * mi
    return box_mean(a, radius=radius), box_mean(b, radius=radius)


def guided_filter(guide: np.ndarray, src: np.ndarray, *, radius: int = 60, eps: float = 1e-4) -> np.ndarray:
    """Edge-preserving smoothing of ``src`` guided by ``guide`` (gray, 0..1 scale).

    Parameters
    ----------
    guide : ndarray
        ``(H, W)`` float guide image.
    src : ndarray
        ``(H, W)`` or ``(H, W, C)`` input to filter.
    radius : int
        Window radius r (window ``2r+1`` square), >= 1.
    eps : float
        Regularisation, > 0, in squared guide units (1e-4 = 0.01^2 on a 0..1 guide).

    Returns
    -------
    ndarray
        ``mean_a * I + mean_b``, ``src``'s shape; float32 when both inputs are float32,
        else float64.
    """
    mean_a, mean_b = guided_filter_coefficients(guide, src, radius=radius, eps=eps)
    g, p = _pair(guide, src)
    return mean_a * (g if p.ndim == 2 else g[..., None]) + mean_b


def fast_guided_filter(
    guide: np.ndarray, src: np.ndarray, *, radius: int = 60, eps: float = 1e-4, scale: int = 4
) -> np.ndarray:
    """The fast guided filter: coefficients on a grid ``scale`` times smaller, then upsampled.

    The guide and input are area-averaged onto a ``ceil(H/s) x ceil(W/s)`` grid, the
    coefficients computed there with radius ``max(1, round(r/s))``, upsampled bilinearly
    (OpenCV ``INTER_LINEAR``) and applied to the full-resolution guide.
    ``scale=1`` is :func:`guided_filter`.
    """
    positive_int(scale, name="scale")
    r = _check_radius(radius)
    g, p = _pair(guide, src)
    if scale == 1:
        return guided_filter(g, p, radius=r, eps=eps)
    h, w = g.shape
    size = (int(math.ceil(w / scale)), int(math.ceil(h / scale)))
    gs = cv2.resize(g, size, interpolation=cv2.INTER_AREA)
    ps = cv2.resize(p, size, interpolation=cv2.INTER_AREA)
    if p.ndim == 3 and ps.ndim == 2:
        ps = ps[..., None]
    a, b = guided_filter_coefficients(gs, ps, radius=max(1, round(r / scale)), eps=eps)
    a = cv2.resize(a, (w, h), interpolation=cv2.INTER_LINEAR)
    b = cv2.resize(b, (w, h), interpolation=cv2.INTER_LINEAR)
    if p.ndim == 3 and a.ndim == 2:
        a, b = a[..., None], b[..., None]
    return a * (g if p.ndim == 2 else g[..., None]) + b
