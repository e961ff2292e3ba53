"""Von Kries chromatic adaptation in a cone space (LMS), matrix builder and applier.

With ``M`` the XYZ -> LMS matrix of the chosen transform, the adaptation of a colour
seen under the source white ``W_s`` to the target white ``W_t`` is

    XYZ' = M^-1 diag(LMS_t / LMS_s) M XYZ,   LMS_s = M W_s,  LMS_t = M W_t

(J. von Kries 1902; in the form of Fairchild, "Color Appearance Models", 3rd ed.,
Wiley 2013, ch. 9; Rajesh 2019 Eq. 6.2 uses the Hunt-Pointer-Estevez matrix
:data:`~clearwater.ops.colour_spaces.LMS_VON_KRIES_RAJESH2019`).

As in colour-science, the matrix is built by one function
(:func:`matrix_von_kries`) and applied by another (:func:`chromatic_adaptation`).
:func:`matrix_rgb_adaptation` folds sRGB -> XYZ -> LMS -> adaptation -> XYZ -> sRGB
into one 3x3 matrix acting on linear RGB, which is what the fast paths apply.
"""

from __future__ import annotations

import numpy as np

from .colour_spaces import LMS_MATRICES, MATRIX_SRGB_TO_XYZ, MATRIX_XYZ_TO_SRGB, WHITE_D65_XYZ, lms_matrix

__all__ = ["CATS", "matrix_von_kries", "chromatic_adaptation", "matrix_rgb_adaptation"]

#: Valid names for ``cat=`` (the cone-space matrices of :mod:`.colour_spaces`).
CATS: tuple[str, ...] = tuple(LMS_MATRICES)

_MIN_CONE = 1e-6


def _white(w: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(w, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"{name} must be an XYZ triple of shape (3,), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


def matrix_von_kries(source_white: np.ndarray, target_white: np.ndarray, *, cat: str = "rajesh2019") -> np.ndarray:
    """The 3x3 XYZ -> XYZ von Kries adaptation matrix from ``source_white`` to ``target_white``.

    Parameters
    ----------
    source_white, target_white : ndarray
        XYZ of the whites, shape ``(3,)``.
    cat : str
        Cone-space matrix: ``"rajesh2019"``, ``"hpe-d65"``, ``"ciecam97s"``, ``"cat02"``
        or ``"bradford"``.

    Returns
    -------
    ndarray
        ``M^-1 diag(M W_t / M W_s) M``, float64 (3, 3).

    Raises
    ------
    ValueError
        Unknown ``cat``, a white of the wrong shape, or a source white whose cone
        response is not positive (it cannot be divided by).
    """
    m = lms_matrix(cat)
    lms_s = m @ _white(source_white, "source_white")
    lms_t = m @ _white(target_white, "target_white")
    if np.any(lms_s <= _MIN_CONE):
        raise ValueError(
            f"source_white {np.asarray(source_white).tolist()} has cone response {lms_s.tolist()} "
            f"in {cat!r}; every component must be > {_MIN_CONE}"
        )
    return np.linalg.inv(m) @ np.diag(lms_t / lms_s) @ m


def chromatic_adaptation(
    xyz: np.ndarray, source_white: np.ndarray, target_white: np.ndarray, *, cat: str = "rajesh2019"
) -> np.ndarray:
    """Adapt XYZ colours ``(..., 3)`` from ``source_white`` to ``target_white`` (float64)."""
    a = np.asarray(xyz, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ValueError(f"xyz must have a last axis of length 3, got shape {a.shape}")
    return a @ matrix_von_kries(source_white, target_white, cat=cat).T


def matrix_rgb_adaptation(
    source_white_rgb: np.ndarray, *, cat: str = "rajesh2019", keep_luminance: bool = True
) -> np.ndarray:
    """One 3x3 matrix on linear sRGB: adapt from an estimated white to D65.

    ``C = M_xyz->rgb  V  M_rgb->xyz`` with ``V`` from :func:`matrix_von_kries`, the
    source white ``W_s = M_rgb->xyz rgb_w`` and the target D65 white scaled to the
    luminance Y of ``W_s`` when ``keep_luminance`` (so the step changes colour, not
    brightness), else D65 with Y = 1.

    Parameters
    ----------
    source_white_rgb : ndarray
        Linear RGB of the estimated white, shape ``(3,)``, each > 0.
    """
    rgb_w = np.asarray(source_white_rgb, dtype=np.float64)
    if rgb_w.shape != (3,) or not np.all(np.isfinite(rgb_w)) or np.any(rgb_w <= 0):
        raise ValueError(
            f"source_white_rgb must be three positive linear RGB values, got {np.asarray(source_white_rgb).tolist()}"
        )
    w_s = MATRIX_SRGB_TO_XYZ @ rgb_w
    w_t = WHITE_D65_XYZ * (w_s[1] / WHITE_D65_XYZ[1] if keep_luminance else 1.0)
    return MATRIX_XYZ_TO_SRGB @ matrix_von_kries(w_s, w_t, cat=cat) @ MATRIX_SRGB_TO_XYZ
