"""Full-reference metrics for paired data: MSE, PSNR, SSIM and mean CIEDE2000.

All of them compare two RGB images of the same shape on the 8-bit scale: float inputs
(0..1) are quantised first, ``clip(rint(x * 255), 0, 255)``, as they would be saved,
so a float result and its saved PNG score the same.

==========  ==========================================================  ===========
metric      definition                                                  better
==========  ==========================================================  ===========
mse         mean over H, W and the 3 channels of (x - y)^2, 0..255      lower
psnr        10 log10(255^2 / mse) in dB, RGB, data range 255            higher
ssim        scikit-image ``structural_similarity``, see :func:`ssim`    higher
ciede2000   mean CIEDE2000 over pixels, CIE Lab D65 / 2 degree          lower
==========  ==========================================================  ===========
"""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np

from ._prepare import as_rgb_u8

__all__ = ["mse", "psnr", "ssim", "ciede2000", "SSIM_PARAMETERS", "DATA_RANGE"]

#: The 8-bit data range every full-reference metric here works on.
DATA_RANGE = 255.0


# scikit-image's keyword names for structural_similarity
class _SsimParameters(TypedDict):
    channel_axis: int
    data_range: float
    gaussian_weights: bool
    win_size: int
    K1: float
    K2: float
    use_sample_covariance: bool


#: The exact SSIM settings (scikit-image defaults made explicit: 7x7 uniform window,
#: K1 = 0.01, K2 = 0.03, sample covariance; Wang et al. 2004 use an 11x11 Gaussian,
#: which is ``gaussian_weights=True, sigma=1.5, use_sample_covariance=False``).
SSIM_PARAMETERS: _SsimParameters = {
    "channel_axis": 2,
    "data_range": DATA_RANGE,
    "gaussian_weights": False,
    "win_size": 7,
    "K1": 0.01,
    "K2": 0.03,
    "use_sample_covariance": True,
}


def _pair(image: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    img = as_rgb_u8(image, name="image")
    ref = as_rgb_u8(reference, name="reference")
    if img.shape != ref.shape:
        raise ValueError(
            f"image and reference must have the same shape, got image {img.shape} and reference {ref.shape}; "
            "resize one of them first (e.g. resize=(W, H))"
        )
    return img, ref


def mse(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean squared error on the 0..255 scale over all pixels and channels.

    ``MSE = mean((x - y)^2)``, x and y RGB uint8 (floats quantised first).

    Raises
    ------
    ValueError
        If the shapes differ or an image is outside the contract.
    """
    img, ref = _pair(image, reference)
    d = img.astype(np.float64) - ref.astype(np.float64)
    return float(np.mean(d * d))


def psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """Peak signal-to-noise ratio in dB, on RGB with data range 255.

    ``PSNR = 10 log10(255^2 / MSE)``, the MSE over all three channels (not on Y).
    Identical images give ``inf``. Equal to scikit-image
    ``peak_signal_noise_ratio(reference, image, data_range=255)``.

    Raises
    ------
    ValueError
        If the shapes differ or an image is outside the contract.
    """
    err = mse(image, reference)
    if err == 0.0:
        return math.inf
    return 10.0 * math.log10(DATA_RANGE**2 / err)


def ssim(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean structural similarity (Wang, Bovik, Sheikh and Simoncelli, IEEE TIP 13(4), 2004).

    scikit-image ``structural_similarity(reference, image, **SSIM_PARAMETERS)``:
    ``channel_axis=2`` (each RGB channel separately, then averaged), ``data_range=255``,
    ``gaussian_weights=False`` (a 7x7 uniform window), ``K1=0.01``, ``K2=0.03``,
    ``use_sample_covariance=True``; computed on float64 copies of the 8-bit images.
    The computation is :func:`clearwater.metrics._fr_kernels.ssim_uniform` (OpenCV box
    filters, about 3x faster); tests hold it to scikit-image's value within 1e-12.

    Raises
    ------
    ValueError
        If the shapes differ, or a side is shorter than the 7-pixel window.
    """
    img, ref = _pair(image, reference)
    if min(img.shape[:2]) < SSIM_PARAMETERS["win_size"]:
        raise ValueError(
            f"ssim needs both sides >= {SSIM_PARAMETERS['win_size']} pixels (its window), got "
            f"{img.shape[1]}x{img.shape[0]}"
        )
    from ._fr_kernels import ssim_uniform  # imported on use: keeps `clearwater` start-up fast

    p = SSIM_PARAMETERS
    return ssim_uniform(
        ref,
        img,
        win_size=p["win_size"],
        data_range=p["data_range"],
        k1=p["K1"],
        k2=p["K2"],
        sample_covariance=p["use_sample_covariance"],
    )


def ciede2000(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean CIEDE2000 colour difference (Sharma, Wu and Dalal, Color Res. Appl. 30(1), 2005).

    Both images go sRGB -> CIE Lab with the D65 white and the 2 degree observer
    (``skimage.color.rgb2lab``), then ``skimage.color.deltaE_ciede2000`` per pixel
    (kL = kC = kH = 1), averaged over pixels. The computation is one fused pass
    (:func:`clearwater.metrics._fr_kernels.ciede2000_mean`, about 5x faster); tests hold
    it to scikit-image's value within 1e-10.

    Raises
    ------
    ValueError
        If the shapes differ or an image is outside the contract.
    """
    from ._fr_kernels import ciede2000_mean  # imported on use: keeps start-up fast

    img, ref = _pair(image, reference)
    return ciede2000_mean(img, ref)
