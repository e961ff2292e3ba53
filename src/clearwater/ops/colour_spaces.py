"""Colour spaces: sRGB <-> linear RGB <-> CIE XYZ (D65) <-> cone space (LMS).

Every matrix is a named module constant with its source; inverses are computed,
never typed in.

================  ===================  ===========================================
function          input                output
================  ===================  ===========================================
srgb_to_linear    sRGB, 0..1           linear RGB, 0..1
linear_to_srgb    linear RGB, 0..1     sRGB, 0..1 (values outside 0..1 pass the
                                       curve's extension, they are not clipped)
rgb_to_xyz        linear RGB           XYZ, Y of white = 1 (D65)
xyz_to_rgb        XYZ                  linear RGB (may leave 0..1: out of gamut)
xyz_to_lms        XYZ                  LMS of the named transform
lms_to_xyz        LMS                  XYZ
xyz_to_lab        XYZ                  CIE L*a*b* (D65), L* in 0..100
lab_to_xyz        L*a*b*               XYZ
srgb_to_lab       sRGB, 0..1           L*a*b* (the three steps above)
lab_to_srgb       L*a*b*               sRGB (not clipped)
================  ===================  ===========================================

All take ``(..., 3)`` arrays and return float64.

References
----------
IEC 61966-2-1:1999, "Multimedia systems and equipment - Colour measurement and
management - Part 2-1: Default RGB colour space - sRGB".
R. W. G. Hunt, "The Reproduction of Colour", 6th ed., Wiley 2004 (Hunt-Pointer-Estevez).
M. R. Luo and R. W. G. Hunt, "The structure of the CIE 1997 colour appearance model
(CIECAM97s)", Color Res. Appl. 23(3), 1998.
N. Moroney et al., "The CIECAM02 color appearance model", IS&T/SID CIC 2002 (CAT02).
K. M. Lam, "Metamerism and colour constancy", PhD thesis, Univ. of Bradford, 1985.
V. Rajesh, "Image Enhancement for Underwater Mining Applications", MSc thesis,
ISEP / LSA, 2019 (Eq. 4.6-4.8, 6.2).
"""

from __future__ import annotations

import numpy as np

from .._checks import one_of

__all__ = [
    "MATRIX_SRGB_TO_XYZ",
    "MATRIX_XYZ_TO_SRGB",
    "WHITE_D65_XYZ",
    "LMS_VON_KRIES_RAJESH2019",
    "LMS_HPE_D65",
    "LMS_CIECAM97S",
    "LMS_CAT02",
    "LMS_BRADFORD",
    "LMS_MATRICES",
    "lms_matrix",
    "srgb_to_linear",
    "linear_to_srgb",
    "rgb_to_xyz",
    "xyz_to_rgb",
    "xyz_to_lms",
    "lms_to_xyz",
    "xyz_to_lab",
    "lab_to_xyz",
    "srgb_to_lab",
    "lab_to_srgb",
]

#: Linear sRGB -> XYZ (D65), IEC 61966-2-1:1999 Eq. (F.7), as the standard rounds it.
MATRIX_SRGB_TO_XYZ = np.array(
    [
        [0.4124, 0.3576, 0.1805],
        [0.2126, 0.7152, 0.0722],
        [0.0193, 0.1192, 0.9505],
    ]
)
#: XYZ (D65) -> linear sRGB, the computed inverse of :data:`MATRIX_SRGB_TO_XYZ`.
MATRIX_XYZ_TO_SRGB = np.linalg.inv(MATRIX_SRGB_TO_XYZ)

#: The D65 white in XYZ (Y = 1) as the sRGB matrix above maps RGB = (1, 1, 1).
WHITE_D65_XYZ = MATRIX_SRGB_TO_XYZ.sum(axis=1)

#: XYZ -> LMS of the thesis' von Kries step (Rajesh 2019, Eq. 6.2): the
#: Hunt-Pointer-Estevez matrix normalised to the equal-energy illuminant
#: (Hunt 2004; also the matrix of the CIECAM97s non-linear stage).
LMS_VON_KRIES_RAJESH2019 = np.array(
    [
        [0.3897, 0.6889, -0.0786],
        [-0.2298, 1.1834, 0.0464],
        [0.0, 0.0, 1.0],
    ]
)
#: XYZ -> LMS, Hunt-Pointer-Estevez normalised to D65 (Rajesh 2019 Eq. 4.6; Hunt 2004;
#: colour-science's "Von Kries" transform).
LMS_HPE_D65 = np.array(
    [
        [0.40024, 0.70760, -0.08081],
        [-0.22630, 1.16532, 0.04570],
        [0.0, 0.0, 0.91822],
    ]
)
#: XYZ -> sharpened RGB of the CIECAM97s chromatic adaptation (Rajesh 2019 Eq. 4.7;
#: Luo & Hunt 1998, CMCCAT97). CIECAM97s adopted the Bradford coefficients, so its
#: values equal :data:`LMS_BRADFORD`.
LMS_CIECAM97S = np.array(
    [
        [0.8951, 0.2664, -0.1614],
        [-0.7502, 1.7135, 0.0367],
        [0.0389, -0.0685, 1.0296],
    ]
)
#: XYZ -> LMS of CAT02 (Rajesh 2019 Eq. 4.8; Moroney et al. 2002, CIE 159:2004).
LMS_CAT02 = np.array(
    [
        [0.7328, 0.4296, -0.1624],
        [-0.7036, 1.6975, 0.0061],
        [0.0030, 0.0136, 0.9834],
    ]
)
#: XYZ -> sharpened RGB of the Bradford transform (Lam 1985).
LMS_BRADFORD = np.array(
    [
        [0.8951, 0.2664, -0.1614],
        [-0.7502, 1.7135, 0.0367],
        [0.0389, -0.0685, 1.0296],
    ]
)

#: The cone-space matrices by name (the valid values of ``cat=`` everywhere).
LMS_MATRICES: dict[str, np.ndarray] = {
    "rajesh2019": LMS_VON_KRIES_RAJESH2019,
    "hpe-d65": LMS_HPE_D65,
    "ciecam97s": LMS_CIECAM97S,
    "cat02": LMS_CAT02,
    "bradford": LMS_BRADFORD,
}

# IEC 61966-2-1 transfer function constants.
_SRGB_A = 0.055
_SRGB_GAMMA = 2.4
_SRGB_SLOPE = 12.92
_SRGB_ENCODED_KNEE = 0.04045
_SRGB_LINEAR_KNEE = 0.0031308


def lms_matrix(name: str) -> np.ndarray:
    """The XYZ -> LMS matrix called ``name`` (a copy); ValueError lists the valid names."""
    return LMS_MATRICES[one_of(name, LMS_MATRICES, name="cat")].copy()


def _as3(x: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ValueError(f"{name} must have a last axis of length 3, got shape {a.shape}")
    return a


def srgb_to_linear(srgb: np.ndarray) -> np.ndarray:
    """Decode sRGB values (0..1) to linear light, IEC 61966-2-1:

    ``L = V / 12.92`` for ``V <= 0.04045``, else ``((V + 0.055) / 1.055) ** 2.4``.
    Any shape; returns float64.
    """
    v = np.asarray(srgb, dtype=np.float64)
    return np.where(
        v <= _SRGB_ENCODED_KNEE,
        v / _SRGB_SLOPE,
        ((np.maximum(v, _SRGB_ENCODED_KNEE) + _SRGB_A) / (1.0 + _SRGB_A)) ** _SRGB_GAMMA,
    )


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """Encode linear light to sRGB (inverse of :func:`srgb_to_linear`):

    ``V = 12.92 L`` for ``L <= 0.0031308``, else ``1.055 L ** (1/2.4) - 0.055``.
    """
    x = np.asarray(linear, dtype=np.float64)
    return np.where(
        x <= _SRGB_LINEAR_KNEE,
        x * _SRGB_SLOPE,
        (1.0 + _SRGB_A) * np.maximum(x, _SRGB_LINEAR_KNEE) ** (1.0 / _SRGB_GAMMA) - _SRGB_A,
    )


def rgb_to_xyz(rgb_linear: np.ndarray) -> np.ndarray:
    """Linear sRGB ``(..., 3)`` -> XYZ (D65): ``XYZ = M rgb`` with :data:`MATRIX_SRGB_TO_XYZ`."""
    return _as3(rgb_linear, "rgb_linear") @ MATRIX_SRGB_TO_XYZ.T


def xyz_to_rgb(xyz: np.ndarray) -> np.ndarray:
    """XYZ (D65) ``(..., 3)`` -> linear sRGB with the computed inverse matrix."""
    return _as3(xyz, "xyz") @ MATRIX_XYZ_TO_SRGB.T


def xyz_to_lms(xyz: np.ndarray, *, cat: str = "rajesh2019") -> np.ndarray:
    """XYZ ``(..., 3)`` -> cone space of the named matrix (see :data:`LMS_MATRICES`)."""
    return _as3(xyz, "xyz") @ lms_matrix(cat).T


def lms_to_xyz(lms: np.ndarray, *, cat: str = "rajesh2019") -> np.ndarray:
    """Cone space -> XYZ with the computed inverse of the named matrix."""
    return _as3(lms, "lms") @ np.linalg.inv(lms_matrix(cat)).T


# CIE 15:2004 L*a*b* constants: f(t) = t^(1/3) above (6/29)^3, linear below.
_LAB_DELTA = 6.0 / 29.0


def _lab_f(t: np.ndarray) -> np.ndarray:
    return np.where(t > _LAB_DELTA**3, np.cbrt(t), t / (3.0 * _LAB_DELTA**2) + 4.0 / 29.0)


def _lab_f_inv(u: np.ndarray) -> np.ndarray:
    return np.where(u > _LAB_DELTA, u**3, 3.0 * _LAB_DELTA**2 * (u - 4.0 / 29.0))


def xyz_to_lab(xyz: np.ndarray, *, white: np.ndarray = WHITE_D65_XYZ) -> np.ndarray:
    """XYZ -> CIE 1976 L*a*b* (CIE 15:2004): ``L* = 116 f(Y/Yn) - 16``,
    ``a* = 500 (f(X/Xn) - f(Y/Yn))``, ``b* = 200 (f(Y/Yn) - f(Z/Zn))``."""
    f = _lab_f(_as3(xyz, "xyz") / np.asarray(white, dtype=np.float64))
    return np.stack(
        [116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]), 200.0 * (f[..., 1] - f[..., 2])], axis=-1
    )


def lab_to_xyz(lab: np.ndarray, *, white: np.ndarray = WHITE_D65_XYZ) -> np.ndarray:
    """CIE L*a*b* -> XYZ, the exact inverse of :func:`xyz_to_lab`."""
    a = _as3(lab, "lab")
    fy = (a[..., 0] + 16.0) / 116.0
    f = np.stack([fy + a[..., 1] / 500.0, fy, fy - a[..., 2] / 200.0], axis=-1)
    return _lab_f_inv(f) * np.asarray(white, dtype=np.float64)


def srgb_to_lab(srgb: np.ndarray) -> np.ndarray:
    """sRGB (0..1) -> L*a*b* (D65), float64."""
    return xyz_to_lab(rgb_to_xyz(srgb_to_linear(srgb)))


def lab_to_srgb(lab: np.ndarray) -> np.ndarray:
    """L*a*b* (D65) -> sRGB, float64, not clipped (out-of-gamut colours leave 0..1)."""
    return linear_to_srgb(xyz_to_rgb(lab_to_xyz(lab)))
