"""Contrast-limited adaptive histogram equalisation (K. Zuiderveld, "Contrast limited
adaptive histogram equalization", Graphics Gems IV, 1994), via OpenCV, on one channel
or on L* of CIE L*a*b* (the thesis' alternative colour correction, Rajesh 2019 Sec. 6).

Clip limits: OpenCV's ``clipLimit`` ``c`` clips each tile's 256-bin histogram at
``c * tile_pixels / 256`` counts (a multiple of the flat histogram). MATLAB's
``adapthisteq`` takes a normalised ``ClipLimit`` ``m`` in [0, 1] and clips at
``tile_pixels/256 + m (tile_pixels - tile_pixels/256)`` counts. Equating the two,

    c = 1 + m (bins - 1),  bins = 256,

so the thesis' 0.53 is OpenCV 136.15 (almost no clipping: close to plain AHE), and
MATLAB's default 0.01 is OpenCV 3.55. :func:`matlab_clip_limit` does the conversion.

A channel of one level has nothing to equalise, and CLAHE's arithmetic would move it:
clipping gives the single bin's excess to all 256 bins, so black maps to about 42, and
a 1x1 image's one pixel is the whole CDF, so it maps to 255. Such a channel (or L*) is
returned unchanged by :func:`clahe`, :func:`clahe_lab` and :func:`clahe_lab_continuous`.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .colour_spaces import lab_to_srgb, srgb_to_lab

__all__ = [
    "HIST_BINS",
    "matlab_clip_limit",
    "clahe",
    "clahe_lab",
    "clahe_tile_luts",
    "clahe_apply",
    "clahe_lab_continuous",
]

#: Histogram bins of OpenCV's 8-bit CLAHE (and MATLAB's default NumBins).
HIST_BINS = 256


def matlab_clip_limit(normalized: float, *, bins: int = HIST_BINS) -> float:
    """OpenCV ``clipLimit`` equal to MATLAB ``adapthisteq`` ``ClipLimit`` = ``normalized``.

    >>> round(matlab_clip_limit(0.53), 2)
    136.15
    """
    if not (math.isfinite(normalized) and 0.0 <= normalized <= 1.0):
        raise ValueError(f"normalized (MATLAB ClipLimit) must lie in [0, 1], got {normalized!r}")
    return 1.0 + float(normalized) * (bins - 1)


def _check_params(clip_limit: float, tile_grid) -> tuple[float, tuple[int, int]]:
    if not (math.isfinite(clip_limit) and clip_limit > 0):
        raise ValueError(f"clip_limit must be a positive number (OpenCV scale), got {clip_limit!r}")
    try:
        tx, ty = (int(tile_grid[0]), int(tile_grid[1]))
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"tile_grid must be (columns, rows), got {tile_grid!r}") from None
    if tx < 1 or ty < 1:
        raise ValueError(f"tile_grid must hold two positive integers, got {tile_grid!r}")
    return float(clip_limit), (tx, ty)


def _one_level(levels: np.ndarray) -> bool:
    """Whether a channel holds a single level (a histogram of one bin)."""
    return bool(levels.min() == levels.max())


def clahe(channel: np.ndarray, *, clip_limit: float = 2.0, tile_grid: tuple[int, int] = (8, 8)) -> np.ndarray:
    """CLAHE of one uint8 channel ``(H, W)`` with OpenCV; ``tile_grid`` is (columns, rows).
    A channel of one level comes back unchanged (a copy)."""
    a = np.asarray(channel)
    if a.dtype != np.uint8 or a.ndim != 2 or a.size == 0:
        raise ValueError(f"channel must be a non-empty uint8 (H, W) array, got {a.dtype} {a.shape}")
    c, grid = _check_params(clip_limit, tile_grid)
    if _one_level(a):
        return a.copy()
    return cv2.createCLAHE(clipLimit=c, tileGridSize=grid).apply(np.ascontiguousarray(a))


def clahe_lab(image: np.ndarray, *, clip_limit: float = 2.0, tile_grid: tuple[int, int] = (8, 8)) -> np.ndarray:
    """CLAHE on L* of L*a*b* (D65), a* and b* kept; RGB in, RGB out, same dtype.

    uint8 goes through OpenCV's 8-bit Lab (L* scaled to 0..255, a*, b* offset by 128).
    Float input goes through the exact float64 CIE L*a*b* of
    :func:`~clearwater.ops.colour_spaces.srgb_to_lab` and keeps a* and b* in float:
    L* (0..100) is quantised to 8 bits for the equalisation only
    (``rint(L * 255/100)``), the equalised level maps back as ``L' = level * 100/255``,
    and the result is clipped to 0..1.
    """
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"image must be RGB (H, W, 3), got shape {a.shape}")
    c, grid = _check_params(clip_limit, tile_grid)
    op = cv2.createCLAHE(clipLimit=c, tileGridSize=grid)
    if a.dtype == np.uint8:
        lab = cv2.cvtColor(np.ascontiguousarray(a), cv2.COLOR_RGB2LAB)
        if _one_level(lab[..., 0]):
            return a.copy()
        lab[..., 0] = op.apply(np.ascontiguousarray(lab[..., 0]))
        return cv2.cvtColor(lab, cv2.COLOR_LAB2RGB)
    if a.dtype not in (np.float32, np.float64):
        raise TypeError(f"image must be uint8 or float32/float64, got dtype {a.dtype}")
    lab = srgb_to_lab(a)
    level = np.clip(np.rint(lab[..., 0] * (255.0 / 100.0)), 0, 255).astype(np.uint8)
    if _one_level(level):
        return a.copy()
    lab[..., 0] = op.apply(level) * (100.0 / 255.0)
    return np.clip(lab_to_srgb(lab), 0.0, 1.0).astype(a.dtype)


def clahe_tile_luts(levels: np.ndarray, *, clip_limit: float = 2.0, tile_grid: tuple[int, int] = (8, 8)):
    """The per-tile transfer functions of CLAHE, as OpenCV builds them, unrounded.

    ``levels`` is a uint8 ``(H, W)`` channel. As in OpenCV: unless both sides divide by
    the grid, the channel is padded at the bottom and right (BORDER_REFLECT_101) by
    ``tiles - side % tiles`` (a whole tile on a side that divides), each tile's
    256-bin histogram is clipped at ``max(1, int(clip_limit * tile_pixels / 256))``, the
    excess spread evenly (the remainder one count per step from bin 0), and the
    transfer function is ``cdf * 255 / tile_pixels``.

    Returns ``(luts, tile_h, tile_w)`` with ``luts`` float64 ``(rows, cols, 256)``.
    """
    a = np.asarray(levels)
    if a.dtype != np.uint8 or a.ndim != 2 or a.size == 0:
        raise ValueError(f"levels must be a non-empty uint8 (H, W) array, got {a.dtype} {a.shape}")
    c, (tx, ty) = _check_params(clip_limit, tile_grid)
    h, w = a.shape
    if h % ty or w % tx:
        # OpenCV pads both sides by ``tiles - size % tiles``: a full tile where it divides
        a = cv2.copyMakeBorder(a, 0, ty - h % ty, 0, tx - w % tx, cv2.BORDER_REFLECT_101)
    th, tw = a.shape[0] // ty, a.shape[1] // tx
    area = th * tw
    limit = max(1, int(c * area / HIST_BINS))
    tiles = a.reshape(ty, th, tx, tw).transpose(0, 2, 1, 3).reshape(ty * tx, area)
    offsets = (np.arange(ty * tx) * HIST_BINS)[:, None]
    hist = np.bincount((tiles + offsets).ravel(), minlength=ty * tx * HIST_BINS).reshape(ty * tx, HIST_BINS)
    excess = np.maximum(hist - limit, 0).sum(axis=1)
    hist = np.minimum(hist, limit) + (excess // HIST_BINS)[:, None]
    residual = excess % HIST_BINS
    for k in np.nonzero(residual)[0]:
        step = max(HIST_BINS // int(residual[k]), 1)
        idx = np.arange(0, HIST_BINS, step)[: int(residual[k])]
        hist[k, idx] += 1
    luts = np.cumsum(hist, axis=1) * ((HIST_BINS - 1) / area)
    return luts.reshape(ty, tx, HIST_BINS), th, tw


def clahe_apply(level: np.ndarray, luts: np.ndarray, tile_h: int, tile_w: int) -> np.ndarray:
    """Evaluate CLAHE transfer functions at (possibly fractional) levels 0..255, float64.

    Bilinear between the four nearest tile centres, as OpenCV does; between two integer
    levels the transfer function is linear (so a continuous input gives a continuous
    output; at integer levels this is OpenCV's value before rounding).
    """
    lv = np.clip(np.asarray(level, dtype=np.float64), 0.0, HIST_BINS - 1)
    h, w = lv.shape
    ty, tx = luts.shape[:2]
    l0 = np.minimum(np.floor(lv).astype(np.intp), HIST_BINS - 2)
    fr = lv - l0

    def axis(n, size, tiles):
        f = np.arange(n) / size - 0.5
        i1 = np.floor(f).astype(np.intp)
        wgt = f - i1
        return np.maximum(i1, 0), np.minimum(i1 + 1, tiles - 1), wgt

    y1, y2, ya = axis(h, tile_h, ty)
    x1, x2, xa = axis(w, tile_w, tx)
    flat = luts.reshape(ty * tx, HIST_BINS)

    def at(ry, cx):
        idx = ry[:, None] * tx + cx[None, :]
        lo = flat[idx, l0]
        return lo + fr * (flat[idx, l0 + 1] - lo)

    top = at(y1, x1) * (1 - xa) + at(y1, x2) * xa
    bot = at(y2, x1) * (1 - xa) + at(y2, x2) * xa
    return top * (1 - ya)[:, None] + bot * ya[:, None]


def clahe_lab_continuous(
    image: np.ndarray, *, clip_limit: float = 2.0, tile_grid: tuple[int, int] = (8, 8)
) -> np.ndarray:
    """CLAHE on L* with a continuous transfer function; float RGB (0..1) in, float64 out.

    The tile transfer functions are OpenCV's (:func:`clahe_tile_luts`, from the histogram
    of ``rint(L * 255/100)``), but each pixel's level ``L * 255/100`` is NOT rounded:
    the function is interpolated between integer levels (:func:`clahe_apply`). A small
    change of the input then gives a small change of the output, where 8-bit CLAHE jumps
    by the local slope of the transfer function (up to ``clip_limit`` levels per level).
    a* and b* are kept; exact float64 CIE L*a*b* (D65); the result is clipped to 0..1.
    """
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise ValueError(f"image must be RGB (H, W, 3), got shape {a.shape}")
    x = a.astype(np.float64) / 255.0 if a.dtype == np.uint8 else a.astype(np.float64)
    lab = srgb_to_lab(x)
    level = np.clip(lab[..., 0] * (255.0 / 100.0), 0.0, 255.0)
    quantised = np.rint(level).astype(np.uint8)
    if _one_level(quantised):  # one histogram bin: nothing to equalise
        return np.clip(x, 0.0, 1.0)
    luts, th, tw = clahe_tile_luts(quantised, clip_limit=clip_limit, tile_grid=tile_grid)
    lab[..., 0] = clahe_apply(level, luts, th, tw) * (100.0 / 255.0)
    return np.clip(lab_to_srgb(lab), 0.0, 1.0)
