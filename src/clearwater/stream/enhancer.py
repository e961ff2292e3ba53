"""Enhance frame after frame with the method's global statistics smoothed over time.

Single-image methods flicker on video because their global statistics (background
light, stretch limits, white point) jump from frame to frame. A method declares
them in its ``estimate`` step (see :mod:`clearwater.methods.registry`); this object
keeps an exponential moving average of each statistic,

    s(t) = s(t-1) + alpha * (x(t) - s(t-1)),   alpha = 1 - exp(-dt / tau),

with ``tau`` the time constant in seconds and ``dt`` the time between frames (from
the timestamps given, else ``1 / fps``), and renders every frame with the smoothed
values. A scene cut (a large change in the frame's colour histogram: half the L1
distance between 16-bin per-channel histograms of a 64x36 thumbnail) restarts the
average so the new scene is not rendered with the old one's light; so does a
timestamp earlier than the previous one (a looped file or a seek).
"""

from __future__ import annotations

import math
from typing import Any

import cv2
import numpy as np

from .._image import check_image
from .._jit import compiling
from ..api import DEFAULT_METHOD
from ..methods import get_method

__all__ = ["StreamEnhancer", "scene_change", "DEFAULT_SCENE_CUT"]

#: Histogram distance above which a frame starts a new scene (measured: consecutive
#: frames of the sample video are <= 0.025 apart, 96 % of different real scenes > 0.2).
DEFAULT_SCENE_CUT = 0.2

_THUMB = (64, 36)
_BINS = 16


def _signature(frame: np.ndarray) -> np.ndarray:
    """Normalised 16-bin per-channel histogram of a 64x36 thumbnail.

    The thumbnail is an area average of a strided subsample (every ``step``-th pixel,
    ``step`` leaving at least twice the thumbnail's size), a small fraction of the cost
    of an area average of the whole frame, which every frame of a stream pays. On a
    real 1080p frame the two signatures differ by 0.015, against a cut threshold of 0.2.
    """
    step = max(1, min(frame.shape[0] // (2 * _THUMB[1]), frame.shape[1] // (2 * _THUMB[0])))
    sample = np.ascontiguousarray(frame[::step, ::step]) if step > 1 else frame
    small = cv2.resize(sample, _THUMB, interpolation=cv2.INTER_AREA)
    q = (small.reshape(-1, 3) >> 4).astype(np.intp)  # 16 bins per channel
    hist = np.stack([np.bincount(q[:, c], minlength=_BINS) for c in range(3)]).astype(np.float64)
    return hist / hist.sum(axis=1, keepdims=True)


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(0.5 * np.abs(a - b).sum(axis=1).mean())


def scene_change(previous: np.ndarray, current: np.ndarray) -> float:
    """Half the mean L1 distance between two frames' histogram signatures, in 0..1."""
    return _distance(_signature(previous), _signature(current))


class StreamEnhancer:
    """Enhance a stream of RGB uint8 frames with temporally smoothed statistics.

    Parameters
    ----------
    method : str
        A registered method name; its parameters are given as keywords.
    time_constant : float
        EMA time constant in seconds (> 0).
    smoothing : bool
        False renders each frame with its own statistics (the single-image behaviour).
    fps : float
        Frame rate assumed when :meth:`process` gets no timestamps.
    scene_cut : float
        Histogram distance (0..1) above which the average restarts; ``1`` disables it.
        The default 0.2 was set from measurements: consecutive frames of the
        sample video are at most 0.025 apart, and 96 % of pairs of different dataset
        images (OceanDark, UIEB C60, RUIE) lie above 0.2 (88 % above 0.35).
    """

    def __init__(
        self,
        method: str = DEFAULT_METHOD,
        *,
        time_constant: float = 1.0,
        smoothing: bool = True,
        fps: float = 30.0,
        scene_cut: float = DEFAULT_SCENE_CUT,
        **params: Any,
    ) -> None:
        if not (time_constant > 0 and math.isfinite(time_constant)):
            raise ValueError(f"time_constant must be a positive number of seconds, got {time_constant!r}")
        if not (fps > 0 and math.isfinite(fps)):
            raise ValueError(f"fps must be positive, got {fps!r}")
        if not 0 < scene_cut <= 1:
            raise ValueError(f"scene_cut must lie in (0, 1], got {scene_cut!r}")
        self.method = get_method(method)
        self.params = self.method.resolve(params)
        self.time_constant = float(time_constant)
        self.smoothing = bool(smoothing)
        self.fps = float(fps)
        self.scene_cut = float(scene_cut)
        self.scene_cuts = 0
        self.frames = 0
        self._state: dict[str, np.ndarray] | None = None
        self._last_time: float | None = None
        self._last_sig: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the smoothed statistics (the next frame starts afresh)."""
        self._state = None
        self._last_time = None
        self._last_sig = None

    def set_params(self, **params: Any) -> None:
        """Change method parameters between frames (validated; the state is kept)."""
        merged = dict(self.params)
        merged.update(params)
        self.params = self.method.resolve(merged)

    @property
    def state(self) -> dict[str, np.ndarray] | None:
        """The smoothed statistics used for the last frame."""
        return self._state

    def process(self, frame: np.ndarray, timestamp: float | None = None) -> np.ndarray:
        """Enhance one RGB uint8 frame; ``timestamp`` in seconds (monotonic per stream)."""
        check_image(frame, name="frame", allow_gray=False)
        if frame.dtype != np.uint8:
            raise ValueError(f"frame must be uint8 RGB, got {frame.dtype}")
        frame = np.ascontiguousarray(frame)
        with compiling(self.method.name):  # names the method if its kernels compile now
            stats = self.method.estimate(frame, **self.params)
            if self.smoothing and stats:
                stats = self._smooth(frame, stats, timestamp)
            self.frames += 1
            return self.method.render(frame, stats, **self.params)

    def observe(self, frame: np.ndarray, timestamp: float | None = None) -> None:
        """Take one frame into the smoothed statistics without rendering it.

        A stream that starts in the middle of a video (one segment of it) is warmed
        up this way on the frames before its start: after ``k`` time constants its
        statistics are within ``exp(-k)`` of the difference they started with.
        """
        check_image(frame, name="frame", allow_gray=False)
        if frame.dtype != np.uint8:
            raise ValueError(f"frame must be uint8 RGB, got {frame.dtype}")
        if self.smoothing:
            frame = np.ascontiguousarray(frame)
            stats = self.method.estimate(frame, **self.params)
            if stats:
                self._smooth(frame, stats, timestamp)

    def _smooth(self, frame: np.ndarray, stats: dict, timestamp: float | None) -> dict:
        cut = False
        if self.scene_cut < 1:
            sig = _signature(frame)
            if self._last_sig is not None:
                cut = _distance(self._last_sig, sig) > self.scene_cut
                self.scene_cuts += int(cut)
            self._last_sig = sig
        if timestamp is None:
            dt = 1.0 / self.fps
        else:
            t = float(timestamp)
            if self._last_time is not None and t < self._last_time:
                cut = True  # time went back (a looped file, a seek): a new run of frames
            dt = 1.0 / self.fps if self._last_time is None else max(t - self._last_time, 0.0)
            self._last_time = t
        if self._state is None or cut or self._state.keys() != stats.keys():
            self._state = {k: np.array(v, dtype=np.float64, copy=True) for k, v in stats.items()}
        else:
            alpha = 1.0 - math.exp(-dt / self.time_constant)
            for key, value in stats.items():
                s = self._state[key]
                s += alpha * (np.asarray(value, dtype=np.float64) - s)
        return {k: v.copy() for k, v in self._state.items()}
