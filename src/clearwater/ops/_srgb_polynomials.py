"""The sRGB curve (IEC 61966-2-1) as polynomials and tables for the fused kernels:
polynomials vectorise, table look-ups (gathers) do not."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._jit import JIT_FAST

__all__ = [
    "CURVE_DEGREE",
    "ENCODE_DEGREE",
    "ENCODE_SPLIT",
    "ENCODE_STEPS",
    "curve_polynomials",
    "decode_srgb",
    "encode_lut",
    "encode_srgb",
]

#: Entries of the sRGB-encoding table over linear light (1/65535 steps: at most
#: 0.05 of an 8-bit level, at the steepest part of the curve near black).
ENCODE_STEPS = 65535


#: Degree of the polynomial that replaces the sRGB decoding curve in the final pass.
CURVE_DEGREE = 6
#: Degree of each of the two pieces of the encoding polynomial, and where in
#: ``q = sqrt(x)`` the second piece takes over.
ENCODE_DEGREE = 5
ENCODE_SPLIT = 0.27


def curve_polynomials(degree: int = CURVE_DEGREE) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares polynomials (float32 coefficients, lowest order first) for the sRGB
    curve of IEC 61966-2-1 on its power segments:

    - decode (``degree + 1`` coefficients), in ``v`` on [0.04045, 1]:
      ``((v + 0.055)/1.055)^2.4``;
    - encode (``(2, ENCODE_DEGREE + 1)``), in ``q = sqrt(x)`` on
      [0.0031308^(1/2), ENCODE_SPLIT] and [ENCODE_SPLIT, 1]: ``1.055 x^(1/2.4) - 0.055``.

    The largest error is 0.0044 (decode) and 0.0060 (encode) of an 8-bit level; the
    linear segments near black are computed exactly. Table look-ups cannot be
    vectorised (gathers), these can. The encode used one polynomial in ``x^(1/4)``
    before: its two square roots were most of the encode's time (1080p, one thread:
    3.6 ms; one root and two short pieces: 2.6 ms). One polynomial in ``sqrt(x)`` needs
    degree 11 for 0.01 of a level and then loses it to float32 rounding.
    """
    from .colour_spaces import linear_to_srgb, srgb_to_linear

    v = np.linspace(0.04045, 1.0, 20001)
    dec = np.polynomial.polynomial.polyfit(v, srgb_to_linear(v), degree)
    pieces = []
    for lo, hi in ((np.sqrt(0.0031308), ENCODE_SPLIT), (ENCODE_SPLIT, 1.0)):
        q = np.linspace(lo, hi, 100001)
        pieces.append(np.polynomial.polynomial.polyfit(q, linear_to_srgb(q * q), ENCODE_DEGREE))
    return dec.astype(np.float32), np.array(pieces, np.float32)


def encode_lut(steps: int = ENCODE_STEPS) -> np.ndarray:
    """uint8 table: ``lut[k] = rint(255 * linear_to_srgb(k / steps))``."""
    from .colour_spaces import linear_to_srgb

    return np.clip(np.rint(255.0 * linear_to_srgb(np.arange(steps + 1) / steps)), 0, 255).astype(np.uint8)


@nb.njit(inline="always", **JIT_FAST)
def decode_srgb(v, knee, islope, c0, c1, c2, c3, c4, c5, c6):  # pragma: no cover - compiled
    p = c0 + v * (c1 + v * (c2 + v * (c3 + v * (c4 + v * (c5 + v * c6)))))
    return v * islope if v <= knee else p


@nb.njit(inline="always", **JIT_FAST)
def encode_srgb(x, knee, slope, split, c0, c1, c2, c3, c4, c5, e0, e1, e2, e3, e4, e5):  # pragma: no cover - compiled
    # every segment, then blends by 0/1 masks: with conditional expressions the loop
    # did not vectorise (1080p: 11.7 -> 3.3 ms for the encode alone)
    q = np.sqrt(x)
    lower = c0 + q * (c1 + q * (c2 + q * (c3 + q * (c4 + q * c5))))
    upper = e0 + q * (e1 + q * (e2 + q * (e3 + q * (e4 + q * e5))))
    p = min(lower + np.float32(q > split) * (upper - lower), np.float32(1.0))
    lin = x * slope
    return lin + np.float32(x > knee) * (p - lin)
