"""UIQM, the underwater image quality measure, in the variants that published numbers use.

UIQM = c1 * UICM + c2 * UISM + c3 * UIConM (Panetta, Gao and Agaian, "Human-visual-
system-inspired underwater image quality measures", IEEE J. Oceanic Eng. 41(3), 2016).
The authors published no code; the variants here reproduce the community
implementations exactly, as defined in ``shared/reference/README.md``:

=============  ================================================================
variant        what it reproduces
=============  ================================================================
``funiegan``   the Python ``uqim_utils.py`` of FUnIE-GAN (Islam et al. 2020), float32,
               10x10 blocks, Sobel magnitude times the channel, 0.144 blue weight
``matlab``     the circulated UIQM.m / UICM.m / UISM.m / UIConM.m as intended,
               float64, 5x5 blocks, MATLAB bicubic resize of non-multiple-of-5 maps
``matlab-u45`` what MATLAB tables (U45, Li et al. arXiv:1906.06819) contain: the
               ``matlab`` code with "UICM" bound to meanRG, the trimmed mean of R - G
=============  ================================================================

Nothing here raises on image content: where a definition breaks (a flat channel, a
side shorter than one block) the value is NaN and ``reason`` says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ._bicubic import imresize_bicubic_block_extrema
from ._kernels import funiegan_edge_blocks_padded, opponent_counts, sequential_sum_f32, sobel_peak2_padded
from ._prepare import as_rgb_u8, resize_rgb_u8

__all__ = ["UIQMResult", "UIQM_VARIANTS", "uiqm", "UIQM_C1", "UIQM_C2", "UIQM_C3"]

#: UIQM weights c1, c2, c3 (Panetta et al. 2016, Eq. 19).
UIQM_C1 = 0.0282
UIQM_C2 = 0.2953
UIQM_C3 = 3.5753
#: UICM weights (Panetta et al. 2016, Eq. 9): -0.0268 * sqrt(mu^2) + 0.1586 * sqrt(sigma^2).
UICM_MU_WEIGHT = -0.0268
UICM_SIGMA_WEIGHT = 0.1586
#: Symmetric trimming of the UICM alpha-trimmed mean (Panetta et al. 2016: alpha_L = alpha_R = 0.1).
UICM_ALPHA = 0.1
#: UISM channel weights of the FUnIE-GAN code: BT.601 luma with its typo (0.144 for 0.114).
UISM_WEIGHTS_FUNIEGAN = (0.299, 0.587, 0.144)
#: UISM channel weights of the MATLAB code (BT.601 luma).
UISM_WEIGHTS_MATLAB = (0.299, 0.587, 0.114)
#: EME / AMEE block side: 10 in FUnIE-GAN's Python, 5 in the MATLAB files.
BLOCK_FUNIEGAN = 10
BLOCK_MATLAB = 5
#: The summed kernel of UISM.m's two convolutions, hx + hy with hx = [[1,2,1],[0,0,0],[-1,-2,-1]],
#: hy = [[-1,0,1],[-2,0,2],[-1,0,1]]; |conv(I,hx) + conv(I,hy)| = |conv(I, hx + hy)| by linearity,
#: and the 180-degree flip that turns a convolution into a correlation only changes the sign.
MATLAB_EDGE_KERNEL = np.array([[1, 2, 1], [0, 0, 0], [-1, -2, -1]], np.float64) + np.array(
    [[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]], np.float64
)

UIQM_VARIANTS: dict[str, str] = {
    "funiegan": "FUnIE-GAN's Python uqim_utils.py (most papers since 2020)",
    "matlab": "the circulated UIQM.m/UICM.m/UISM.m/UIConM.m, as intended",
    "matlab-u45": "the MATLAB code as published tables ran it: 'UICM' is meanRG (not the paper's formula)",
}


@dataclass(frozen=True)
class UIQMResult:
    """One UIQM score with its components; ``reason`` says why ``value`` is NaN (else None)."""

    value: float
    uicm: float
    uism: float
    uiconm: float
    variant: str
    reason: str | None = None


def _combine(uicm: float, uism: float, uiconm: float) -> float:
    return UIQM_C1 * uicm + UIQM_C2 * uism + UIQM_C3 * uiconm


# ----------------------------------------------------------------------------- funiegan


def _opponent_histograms(rgb: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The distinct values and counts of RG = R - G and YB = (R + G)/2 - B (exact in float32 and float64).

    Both are integers or half-integers in -255..255, so a histogram holds the whole sorted
    sequence: ``np.repeat(values, counts)`` is ``np.sort(RG)``, without the sort.
    """
    rg, yb2 = opponent_counts(np.ascontiguousarray(rgb).reshape(-1, 3))
    return (np.arange(-255, 256, dtype=np.float64), rg), (np.arange(-510, 511, dtype=np.float64) / 2.0, yb2)


def _uicm_funiegan(rgb: np.ndarray) -> tuple[float, str | None]:
    """FUnIE-GAN UICM: float32 data, sequential float32 trimmed sum, float64 variance over all K values."""
    stats = []
    for values, counts in _opponent_histograms(rgb):
        k = int(counts.sum())
        t_l = math.ceil(UICM_ALPHA * k)
        t_r = math.floor(UICM_ALPHA * k)
        n = k - t_l - t_r
        if n <= 0:
            return (
                math.nan,
                f"UICM: {k} pixel(s) leave nothing after trimming {t_l} + {t_r} (the reference divides by zero)",
            )
        v32 = values.astype(np.float32)
        # the reference sums sorted positions T_L+1 .. K-T_R-1, one float32 after another
        # (np.cumsum(np.repeat(v32, counts)[T_L+1:K-T_R], dtype=float32)[-1], without the copy)
        total = np.float32(sequential_sum_f32(v32, counts, t_l + 1, k - t_r))  # numba returns it as a Python float
        mu = np.float32(1.0 / n) * total
        dev = (v32 - mu).astype(np.float64)  # float32 difference, squared and summed in float64
        var = float(np.dot(counts, dev * dev)) / k
        stats.append((float(mu), var))
    (mu_rg, var_rg), (mu_yb, var_yb) = stats
    return UICM_MU_WEIGHT * math.sqrt(mu_rg**2 + mu_yb**2) + UICM_SIGMA_WEIGHT * math.sqrt(var_rg + var_yb), None


def _block_extrema(a: np.ndarray, side: int, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Max and min over ``side x side`` blocks of ``a`` (H, W, C), top-left ``rows x cols`` blocks: (rows, cols, C).

    First over the block's rows (one contiguous reduction), then over its ``side``
    columns with ``side`` elementwise maximum/minimum passes on the small result.
    """
    c = a.shape[2]
    v = a[: rows * side, : cols * side].reshape(rows, side, cols * side * c)
    hi = v.max(axis=1).reshape(rows, cols, side, c)
    lo = v.min(axis=1).reshape(rows, cols, side, c)
    bmax, bmin = hi[:, :, 0].copy(), lo[:, :, 0].copy()
    for j in range(1, side):
        np.maximum(bmax, hi[:, :, j], out=bmax)
        np.minimum(bmin, lo[:, :, j], out=bmin)
    return bmax, bmin


def _uism_funiegan(rgb: np.ndarray) -> tuple[float, str | None]:
    h, w = rgb.shape[:2]
    k1, k2 = w // BLOCK_FUNIEGAN, h // BLOCK_FUNIEGAN
    if k1 == 0 or k2 == 0:
        return math.nan, f"UISM: image {w}x{h} is smaller than one {BLOCK_FUNIEGAN}x{BLOCK_FUNIEGAN} block"
    # scipy.ndimage.sobel semantics, mode 'reflect' (== OpenCV BORDER_REFLECT): exact integers
    padded = cv2.copyMakeBorder(np.ascontiguousarray(rgb), 1, 1, 1, 1, cv2.BORDER_REFLECT)
    # d0^2 + d1^2 is an exact integer; its float32 square root is np.hypot's float32 result
    peak = np.sqrt(sobel_peak2_padded(padded).astype(np.float64)).astype(np.float32)
    flat = [c for c in range(3) if peak[c] == 0]
    if flat:
        return math.nan, f"UISM: channel {'RGB'[flat[0]]} is flat (Sobel maximum 0; the reference gives NaN)"
    scale = np.float32(255.0) / peak  # float32, as the reference rescales
    bmax, bmin = funiegan_edge_blocks_padded(padded, scale, BLOCK_FUNIEGAN, k2, k1)
    total = 0.0
    for c, weight in enumerate(UISM_WEIGHTS_FUNIEGAN):
        ok = (bmax[..., c] != 0) & (bmin[..., c] != 0)
        ratio = (bmax[..., c][ok] / bmin[..., c][ok]).astype(np.float64)
        total += weight * (2.0 / (k1 * k2) * float(np.log(ratio).sum()))
    return total, None


def _uiconm_funiegan(rgb: np.ndarray) -> tuple[float, str | None]:
    h, w = rgb.shape[:2]
    k1, k2 = w // BLOCK_FUNIEGAN, h // BLOCK_FUNIEGAN
    if k1 == 0 or k2 == 0:
        return math.nan, f"UIConM: image {w}x{h} is smaller than one {BLOCK_FUNIEGAN}x{BLOCK_FUNIEGAN} block"
    # each block spans all three channels jointly
    hi, lo = _block_extrema(rgb, BLOCK_FUNIEGAN, k2, k1)
    bmax = hi.max(axis=2).astype(np.float32)
    bmin = lo.min(axis=2).astype(np.float32)
    top, bot = bmax - bmin, bmax + bmin
    ok = (top != 0) & (bot != 0)
    ratio = (top[ok] / bot[ok]).astype(np.float64)
    return -1.0 / (k1 * k2) * float((ratio * np.log(ratio)).sum()), None


def _uiqm_funiegan(rgb: np.ndarray) -> tuple[float, float, float, str | None]:
    uicm, r1 = _uicm_funiegan(rgb)
    uism, r2 = _uism_funiegan(rgb)
    uiconm, r3 = _uiconm_funiegan(rgb)
    return uicm, uism, uiconm, "; ".join(r for r in (r1, r2, r3) if r) or None


# ----------------------------------------------------------------------------- matlab


def _matlab_round(x: float) -> int:
    """MATLAB ``round``: half away from zero (exact: ``x - floor(x)`` has no rounding error)."""
    f = math.floor(x)
    up = (x - f) >= 0.5 if x >= 0 else (x - f) > 0.5
    return int(f + 1 if up else f)


def _uicm_matlab_parts(rgb: np.ndarray) -> tuple[float, float, float, float]:
    """(meanRG, deltaRG, meanYB, deltaYB) of UICM.m, float64, from the exact histograms."""
    out = []
    for values, counts in _opponent_histograms(rgb):
        k = int(counts.sum())
        lo = _matlab_round(UICM_ALPHA * k + 1)  # 1-based, inclusive
        hi = _matlab_round((1.0 - UICM_ALPHA) * k)
        n = (1.0 - 2.0 * UICM_ALPHA) * k  # a real number, not the count kept
        # how many of each value fall in sorted positions lo-1 .. hi-1 (0-based)
        end = np.cumsum(counts)
        start = end - counts
        kept = np.clip(end, lo - 1, max(hi, lo - 1)) - np.clip(start, lo - 1, max(hi, lo - 1))
        mean = float(np.dot(kept, values)) / n  # integers and halves: this sum is exact
        dev = values - mean
        delta = math.sqrt(float(np.dot(kept, dev * dev)) / n)
        out += [mean, delta]
    return out[0], out[1], out[2], out[3]


def _matlab_grid(h: int, w: int) -> tuple[int, int] | None:
    """Resized size (rows, cols) when a side is not a multiple of 5, else None."""
    if h % BLOCK_MATLAB == 0 and w % BLOCK_MATLAB == 0:
        return None
    return h - h % BLOCK_MATLAB + BLOCK_MATLAB, w - w % BLOCK_MATLAB + BLOCK_MATLAB


def _complex_log_sum(ratio: np.ndarray) -> complex:
    """Sum of MATLAB's complex ``log`` over real ratios: ln|x| + i*pi for x < 0."""
    return complex(float(np.log(np.abs(ratio)).sum()), math.pi * int(np.count_nonzero(ratio < 0)))


def _uism_matlab(rgb: np.ndarray) -> float:
    h, w = rgb.shape[:2]
    # exact integers (|edge| <= 8 * 255) in int16; replicated border
    edge = np.abs(cv2.filter2D(rgb, cv2.CV_16S, MATLAB_EDGE_KERNEL, borderType=cv2.BORDER_REPLICATE))
    grown = _matlab_grid(h, w)
    # blocks start at 0, 5, ... < H (and < W) of the ORIGINAL size; k1, k2 from it too
    rows, cols = -(-h // BLOCK_MATLAB), -(-w // BLOCK_MATLAB)
    k1, k2 = h / BLOCK_MATLAB, w / BLOCK_MATLAB
    if grown is not None:  # MATLAB imresize bicubic of the edge map, then the blocks
        bmax, bmin = imresize_bicubic_block_extrema(edge, size=grown, side=BLOCK_MATLAB, rows=rows, cols=cols)
    else:
        bmax, bmin = _block_extrema(edge, BLOCK_MATLAB, rows, cols)
    bmax, bmin = bmax.astype(np.float64), bmin.astype(np.float64)
    total = 0.0
    for c, weight in enumerate(UISM_WEIGHTS_MATLAB):
        ok = (bmax[..., c] != 0) & (bmin[..., c] != 0)
        s = _complex_log_sum(bmax[..., c][ok] / bmin[..., c][ok])
        total += weight * (2.0 / (k1 * k2) * abs(s))
    return total


def _uiconm_matlab(rgb: np.ndarray) -> float:
    h, w = rgb.shape[:2]
    grown = _matlab_grid(h, w)
    if grown is not None:
        h, w = grown  # here k1, k2 and the grid use the RESIZED size
    rows, cols = h // BLOCK_MATLAB, w // BLOCK_MATLAB
    k1, k2 = h / BLOCK_MATLAB, w / BLOCK_MATLAB
    if grown is not None:  # MATLAB imresize bicubic of each channel, then the blocks
        bmax, bmin = imresize_bicubic_block_extrema(rgb, size=grown, side=BLOCK_MATLAB, rows=rows, cols=cols)
    else:
        bmax, bmin = _block_extrema(rgb, BLOCK_MATLAB, rows, cols)
    bmax, bmin = bmax.astype(np.float64), bmin.astype(np.float64)
    total = 0.0
    for c in range(3):
        mx, mn = bmax[..., c], bmin[..., c]
        ok = ((mx != 0) | (mn != 0)) & (mx != mn)
        r = (mx[ok] - mn[ok]) / (mx[ok] + mn[ok])
        # r * log(r) with MATLAB's complex log: r*ln|r| + i*pi*r for r < 0
        s = complex(float((r * np.log(np.abs(r))).sum()), math.pi * float(r[r < 0].sum()))
        total += abs(s) / (k1 * k2)
    return total


def _uiqm_matlab(rgb: np.ndarray, u45: bool) -> tuple[float, float, float, str | None]:
    mean_rg, delta_rg, mean_yb, delta_yb = _uicm_matlab_parts(rgb)
    if u45:
        uicm = mean_rg
    else:
        uicm = UICM_MU_WEIGHT * math.sqrt(mean_rg**2 + mean_yb**2) + UICM_SIGMA_WEIGHT * math.sqrt(
            delta_rg**2 + delta_yb**2
        )
    return uicm, _uism_matlab(rgb), _uiconm_matlab(rgb), None


# ----------------------------------------------------------------------------- public


def uiqm(
    image: np.ndarray, variant: str = "funiegan", *, resize: tuple[int, int] | None = None, resample: str = "bicubic"
) -> UIQMResult:
    """Underwater Image Quality Measure of one RGB image, in a named implementation variant.

    ``UIQM = 0.0282 UICM + 0.2953 UISM + 3.5753 UIConM`` (Panetta, Gao and Agaian,
    IEEE J. Oceanic Eng. 41(3):541-551, 2016).

    UICM (colourfulness) uses the alpha-trimmed (alpha = 0.1) mean ``mu`` and the spread
    ``sigma^2`` of ``RG = R - G`` and ``YB = (R + G)/2 - B``:
    ``UICM = -0.0268 sqrt(mu_RG^2 + mu_YB^2) + 0.1586 sqrt(sigma_RG^2 + sigma_YB^2)``.
    UISM (sharpness) is a weighted sum over R, G, B of the EME of an edge map,
    ``EME = 2/(k1 k2) sum log(max/min)`` over blocks. UIConM (contrast) is the
    logarithmic AMEE over blocks, ``-1/(k1 k2) sum r log r`` with
    ``r = (max - min)/(max + min)``. The variants differ in block size, edge map,
    precision and resizing exactly as ``shared/reference/README.md`` defines; see the
    module docstring and ``docs/metrics.md``.

    Parameters
    ----------
    image : ndarray
        RGB ``(H, W, 3)``, uint8 0..255 or float32/float64 0..1 (quantised first as
        ``clip(rint(x * 255), 0, 255)``, the way it would be saved).
    variant : str
        ``funiegan`` (default), ``matlab`` or ``matlab-u45``.
    resize : (int, int) or None
        Resize to ``(W, H)`` before scoring (protocols that score at 256x256).
    resample : str
        Filter for ``resize``: ``bicubic`` (Pillow, default), ``bilinear``, ``lanczos``,
        ``nearest``, ``box`` or ``matlab-bicubic`` (MATLAB imresize).

    Returns
    -------
    UIQMResult
        ``value, uicm, uism, uiconm, variant, reason``. ``reason`` is None when
        ``value`` is a number, otherwise it names the cause (flat channel, image smaller
        than one block, ...). For ``matlab-u45`` ``uicm`` is meanRG.

    Raises
    ------
    ValueError
        Unknown ``variant`` or ``resample`` (the message lists the valid ones), or an
        image outside the contract.

    Examples
    --------
    >>> import numpy as np
    >>> r = uiqm(np.zeros((64, 64, 3), np.uint8), "matlab")
    >>> (r.value, r.reason)
    (0.0, None)
    >>> r = uiqm(np.zeros((64, 64, 3), np.uint8))
    >>> bool(np.isnan(r.value)), r.reason.startswith("UISM: channel R is flat")
    (True, True)
    """
    if variant not in UIQM_VARIANTS:
        raise ValueError(f"variant must be one of {', '.join(UIQM_VARIANTS)}; got {variant!r}")
    rgb = resize_rgb_u8(as_rgb_u8(image), size=resize, resample=resample)
    with np.errstate(all="ignore"):
        if variant == "funiegan":
            uicm, uism, uiconm, reason = _uiqm_funiegan(rgb)
        else:
            uicm, uism, uiconm, reason = _uiqm_matlab(rgb, u45=(variant == "matlab-u45"))
        value = _combine(uicm, uism, uiconm)
    if not math.isfinite(value) and reason is None:
        reason = f"UIQM is not finite (UICM {uicm}, UISM {uism}, UIConM {uiconm})"
    if not math.isfinite(value):
        value = math.nan
    return UIQMResult(float(value), float(uicm), float(uism), float(uiconm), variant, reason)
