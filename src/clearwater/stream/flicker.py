"""A flicker measure for enhanced video: how much the per-frame colour map jumps.

For each frame ``t`` and channel ``c`` the affine map from input to output levels is
fitted by least squares,

    out_c ~= a_c(t) * in_c + b_c(t),
    a_c = cov(in_c, out_c) / var(in_c),   b_c = mean(out_c) - a_c * mean(in_c),

and the flicker of a clip is the mean over consecutive frame pairs and channels of

    |a_c(t) - a_c(t-1)| * mean(in_c(t)) + |b_c(t) - b_c(t-1)|,

in output levels (0..255). A fixed transform scores 0; a method whose gain or offset
jumps from frame to frame scores high. The first term is the jump of the gain
expressed as the change it makes at the channel's mean input level.

A channel whose input is constant over the frame has no defined gain: it keeps the
previous frame's gain (1 on a first frame) and ``b = mean(out) - a * mean(in)``, so
a fixed transform still scores 0 on flat frames.
"""

from __future__ import annotations

from collections.abc import Iterable

import numba
import numpy as np

__all__ = ["affine_fit", "FlickerMeter", "flicker"]


def _check(image: np.ndarray, name: str) -> np.ndarray:
    if not isinstance(image, np.ndarray) or image.ndim != 3 or image.shape[2] != 3:
        shape = getattr(image, "shape", None)
        raise ValueError(f"{name} must be an RGB array of shape (H, W, 3), got shape {shape}")
    if image.dtype != np.uint8:
        raise ValueError(f"{name} must be uint8 (levels 0..255), got dtype {image.dtype}")
    return image


@numba.njit(cache=True, nogil=True)
def _moments(x: np.ndarray, y: np.ndarray, step: int) -> np.ndarray:  # pragma: no cover - compiled
    """Per channel: pixel count, sum x, sum y, sum x*x, sum x*y, in exact integers."""
    acc = np.zeros((3, 5), dtype=np.int64)
    h, w = x.shape[0], x.shape[1]
    for i in range(0, h, step):
        for c in range(3):
            sx = 0
            sy = 0
            sxx = 0
            sxy = 0
            n = 0
            for j in range(0, w, step):
                a = np.int64(x[i, j, c])
                b = np.int64(y[i, j, c])
                sx += a
                sy += b
                sxx += a * a
                sxy += a * b
                n += 1
            acc[c, 0] += n
            acc[c, 1] += sx
            acc[c, 2] += sy
            acc[c, 3] += sxx
            acc[c, 4] += sxy
    return acc


def affine_fit(
    inp: np.ndarray, out: np.ndarray, *, step: int = 1, flat_gain: float | np.ndarray = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares ``out = a * in + b`` per channel between two RGB uint8 frames.

    The sums are accumulated in exact integers (a fused, GIL-free kernel), so the fit
    equals the closed form ``a = (n Sxy - Sx Sy) / (n Sxx - Sx^2)``, ``b = (Sy - a Sx) / n``.

    Parameters
    ----------
    inp, out : ndarray
        RGB uint8 ``(H, W, 3)`` frames of the same shape (input and enhanced).
    step : int
        Fit on every ``step``-th row and column (a regular subsample; 1 uses all pixels).
    flat_gain : float or ndarray of shape (3,)
        Gain used for a channel whose input is constant (its gain is undefined).

    Returns
    -------
    a, b, mean_in : ndarray
        Gain, offset (levels) and mean input level per channel, each of shape ``(3,)``.
    """
    if isinstance(step, bool) or not (isinstance(step, (int, np.integer)) and step >= 1):
        raise ValueError(f"step must be an integer >= 1, got {step!r}")
    _check(inp, "input frame")
    _check(out, "output frame")
    if inp.shape != out.shape:
        raise ValueError(f"input and output frames differ in shape: {inp.shape} vs {out.shape}")
    acc = _moments(inp, out, int(step))
    flat = np.broadcast_to(np.asarray(flat_gain, dtype=np.float64), (3,))
    a = np.zeros(3)
    b = np.zeros(3)
    mean_in = np.zeros(3)
    for c in range(3):
        n, sx, sy, sxx, sxy = (int(v) for v in acc[c])  # Python ints: exact products
        var_n2 = n * sxx - sx * sx
        a[c] = (n * sxy - sx * sy) / var_n2 if var_n2 > 0 else flat[c]
        b[c] = (sy - a[c] * sx) / n
        mean_in[c] = sx / n
    return a, b, mean_in


class FlickerMeter:
    """Accumulate the flicker measure frame by frame (see the module docstring).

    Parameters
    ----------
    step : int
        Pixel subsampling of the per-frame fit (1: every pixel).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> meter = FlickerMeter()
    >>> for _ in range(3):
    ...     frame = rng.integers(0, 200, (8, 8, 3), dtype=np.uint8)
    ...     meter.update(frame, frame + 20)
    >>> float(meter.value)
    0.0
    """

    def __init__(self, *, step: int = 1) -> None:
        if isinstance(step, bool) or not (isinstance(step, (int, np.integer)) and step >= 1):
            raise ValueError(f"step must be an integer >= 1, got {step!r}")
        self.step = int(step)
        self.frames = 0
        self._total = 0.0
        self._pairs = 0
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def update(self, inp: np.ndarray, out: np.ndarray) -> None:
        """Add one (input, output) frame pair."""
        previous_gain = 1.0 if self._last is None else self._last[0]
        a, b, mean_in = affine_fit(inp, out, step=self.step, flat_gain=previous_gain)
        if self._last is not None:
            a0, b0 = self._last
            self._total += float(np.mean(np.abs(a - a0) * mean_in + np.abs(b - b0)))
            self._pairs += 1
        self._last = (a, b)
        self.frames += 1

    def reset(self) -> None:
        """Forget everything (a new clip)."""
        self.frames = 0
        self._total = 0.0
        self._pairs = 0
        self._last = None

    @property
    def value(self) -> float:
        """Mean flicker over the consecutive pairs seen so far, in levels; NaN with fewer than 2 frames."""
        return self._total / self._pairs if self._pairs else float("nan")


def flicker(pairs: Iterable[tuple[np.ndarray, np.ndarray]], *, step: int = 1) -> float:
    """Flicker of a clip given as ``(input, output)`` RGB uint8 frame pairs, in levels 0..255.

    NaN for fewer than two frames. See the module docstring for the definition.
    """
    meter = FlickerMeter(step=step)
    for inp, out in pairs:
        meter.update(inp, out)
    return meter.value
