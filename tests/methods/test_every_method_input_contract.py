"""Every registered method: its input is never written, read-only frames work, flat frames stay flat.

A flat frame holds no contrast to stretch and no colour cast to estimate beyond its own
level, so a method has nothing to act on: the result must stay flat and near the level
it came in at. "Near" is ``FLAT_TOLERANCE`` 8-bit levels, one sixteenth of the range:
at mid-grey 16 levels are about 6 CIELAB L* units (sRGB 128 -> L* 53.6, 144 -> L* 59.8),
the size of a deliberate global tone curve (a gamma near 1.1 moves mid-grey by ~10
levels), while the failures this guards against moved black to 110 and mid-grey to 226.
"Flat" is every channel spanning at most ``FLAT_SPREAD`` levels across the frame: one
level for the final rounding, one for a filter's border handling.
"""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.stream import StreamEnhancer

METHODS = clearwater.methods()

#: Largest change of a flat frame's level, in 8-bit levels (see the module docstring).
FLAT_TOLERANCE = 16
#: Largest spread of one channel across a flat frame's output, in 8-bit levels.
FLAT_SPREAD = 2


def _textured(h: int = 40, w: int = 56) -> np.ndarray:
    """A smooth, bluish, low-contrast frame: something every method changes."""
    yy, xx = np.mgrid[0:h, 0:w]
    base = np.stack([40 + 30 * xx / w, 90 + 40 * yy / h, 120 + 50 * (xx + yy) / (w + h)], axis=-1)
    noise = np.random.default_rng(7).normal(0, 4, (h, w, 3))
    return np.clip(np.rint(base + noise), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("reference", [False, True], ids=["fast", "reference"])
@pytest.mark.parametrize("method", METHODS)
def test_read_only_and_frombuffer_frames_work_and_are_not_written(method, reference):
    frame = _textured()
    keep = frame.copy()
    frame.setflags(write=False)
    out = clearwater.enhance(frame, method=method, reference=reference)
    assert out.shape == frame.shape and out.dtype == np.uint8
    np.testing.assert_array_equal(frame, keep)
    # what ROS messages and bag readers hand over: a view of immutable bytes
    buffered = np.frombuffer(keep.tobytes(), np.uint8).reshape(keep.shape)
    np.testing.assert_array_equal(clearwater.enhance(buffered, method=method, reference=reference), out)
    if not reference:  # the stream layer (video, ROS, bags) hands the method the frame itself
        np.testing.assert_array_equal(StreamEnhancer(method, smoothing=False).process(buffered), out)
        np.testing.assert_array_equal(frame, keep)


@pytest.mark.parametrize("method", METHODS)
def test_writable_input_is_left_unchanged(method):
    frame = _textured()
    keep = frame.copy()
    clearwater.enhance(frame, method=method)
    np.testing.assert_array_equal(frame, keep)
    for dtype, reference in ((np.float32, False), (np.float64, True)):
        as_float = keep.astype(dtype) / 255.0
        keep_float = as_float.copy()
        clearwater.enhance(as_float, method=method, reference=reference)
        np.testing.assert_array_equal(as_float, keep_float)


@pytest.mark.parametrize(
    ("level", "shape"),
    [(0, (24, 32)), (255, (24, 32)), (128, (24, 32)), (0, (1, 1)), (255, (1, 1)), (128, (1, 1))],
    ids=["black", "white", "mid-grey", "1x1-black", "1x1-white", "1x1-mid-grey"],
)
@pytest.mark.parametrize("method", METHODS)
def test_flat_frame_stays_flat_and_near_its_level(method, level, shape):
    frame = np.full((*shape, 3), level, np.uint8)
    frame.setflags(write=False)
    out = clearwater.enhance(frame, method=method).astype(int)
    spread = out.max(axis=(0, 1)) - out.min(axis=(0, 1))
    assert spread.max() <= FLAT_SPREAD, f"{method}: flat {level} came out with channel spreads {spread.tolist()}"
    worst = int(np.abs(out - level).max())
    assert worst <= FLAT_TOLERANCE, (
        f"{method}: flat {level} came out at {out.reshape(-1, 3).mean(axis=0).round(1).tolist()} "
        f"(off by {worst} > {FLAT_TOLERANCE} levels)"
    )
