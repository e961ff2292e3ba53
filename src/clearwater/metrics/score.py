"""Every metric of one image in one flat dict: what ``clearwater metrics`` and the benchmark write.

The keys are exactly those of ``clearwater metrics``'s jsonl lines (less ``image``, which the
caller adds): ``uiqm, uicm, uism, uiconm, uiqm_variant, uciqe, sigma_c, con_l, mu_s,
uciqe_variant, psnr, ssim, ciede2000, notes``. A value that is not a finite number is
``None`` and ``notes`` says why; the full-reference values are ``None`` without a
reference.
"""

from __future__ import annotations

import math

import numpy as np

from . import full_reference
from ._prepare import as_rgb_u8, resize_rgb_u8
from .uciqe import UCIQE_VARIANTS, uciqe
from .uiqm import UIQM_VARIANTS, uiqm

__all__ = ["SCORE_KEYS", "NUMERIC_KEYS", "score"]

#: The keys of :func:`score`, in order (the jsonl record is ``image`` followed by these).
SCORE_KEYS: tuple[str, ...] = (
    "uiqm",
    "uicm",
    "uism",
    "uiconm",
    "uiqm_variant",
    "uciqe",
    "sigma_c",
    "con_l",
    "mu_s",
    "uciqe_variant",
    "psnr",
    "ssim",
    "ciede2000",
    "notes",
)
#: The keys holding numbers (or None).
NUMERIC_KEYS: tuple[str, ...] = tuple(k for k in SCORE_KEYS if k not in ("uiqm_variant", "uciqe_variant", "notes"))


def _finite(value: float | None) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def _group(values: dict[str, float], reason: str | None, notes: list[str]) -> dict[str, float | None]:
    """Finite values as floats, the others None, with one note naming the null keys and why."""
    out = {k: _finite(v) for k, v in values.items()}
    null = [k for k, v in out.items() if v is None]
    if null:
        verb = "is" if len(null) == 1 else "are"
        notes.append(f"{', '.join(null)} {verb} null: {reason or 'not a finite number'}")
    return out


def score(
    image: np.ndarray,
    reference: np.ndarray | None = None,
    *,
    uiqm_variant: str = "funiegan",
    uciqe_variant: str = "matlab",
    resize: tuple[int, int] | None = None,
    resample: str = "bicubic",
) -> dict:
    """UIQM, UCIQE and (with a reference) PSNR, SSIM and mean CIEDE2000 of one RGB image.

    Parameters
    ----------
    image, reference : ndarray
        RGB uint8 or float 0..1 (quantised as saved); ``reference`` is optional.
    uiqm_variant, uciqe_variant : str
        Variants as in :func:`clearwater.metrics.uiqm` and :func:`clearwater.metrics.uciqe`.
    resize : (int, int) or None
        Resize both images to ``(W, H)`` with ``resample`` before scoring.

    Returns
    -------
    dict
        The keys of :data:`SCORE_KEYS`. Never raises on image content: a value that
        cannot be computed is None with a note (also a reference of another shape).

    Raises
    ------
    ValueError
        Unknown variant or resample, or an image outside the contract.
    """
    if uiqm_variant not in UIQM_VARIANTS:
        raise ValueError(f"uiqm_variant must be one of {', '.join(UIQM_VARIANTS)}; got {uiqm_variant!r}")
    if uciqe_variant not in UCIQE_VARIANTS:
        raise ValueError(f"uciqe_variant must be one of {', '.join(UCIQE_VARIANTS)}; got {uciqe_variant!r}")
    rgb = resize_rgb_u8(as_rgb_u8(image), size=resize, resample=resample)
    notes: list[str] = []
    q = uiqm(rgb, uiqm_variant)
    u = uciqe(rgb, uciqe_variant)
    out: dict = {}
    out.update(_group({"uiqm": q.value, "uicm": q.uicm, "uism": q.uism, "uiconm": q.uiconm}, q.reason, notes))
    out["uiqm_variant"] = uiqm_variant
    out.update(_group({"uciqe": u.value, "sigma_c": u.sigma_c, "con_l": u.con_l, "mu_s": u.mu_s}, u.reason, notes))
    out["uciqe_variant"] = uciqe_variant
    out.update({"psnr": None, "ssim": None, "ciede2000": None})
    if uiqm_variant == "matlab-u45":
        notes.append("uicm is meanRG (matlab-u45 reproduces published MATLAB tables, not the paper's UICM)")
    notes.extend(u.flags)
    if reference is not None:
        ref = resize_rgb_u8(as_rgb_u8(reference, name="reference"), size=resize, resample=resample)
        if ref.shape != rgb.shape:
            notes.append(
                f"psnr, ssim, ciede2000 are null: reference is {ref.shape[1]}x{ref.shape[0]}, "
                f"image is {rgb.shape[1]}x{rgb.shape[0]}"
            )
        else:
            psnr = full_reference.psnr(rgb, ref)
            why = "identical to the reference (PSNR is infinite)" if psnr == math.inf else None
            out.update(_group({"psnr": psnr}, why, notes))
            try:
                out.update(_group({"ssim": full_reference.ssim(rgb, ref)}, None, notes))
            except ValueError as exc:
                notes.append(f"ssim is null: {exc}")
            out.update(_group({"ciede2000": full_reference.ciede2000(rgb, ref)}, None, notes))
    out["notes"] = notes
    return out
