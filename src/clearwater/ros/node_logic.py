"""The ROS-free core of the ROS 1 and ROS 2 nodes (and of the bag processor).

Everything a node does besides talking to its middleware lives here, so it is tested
without ROS: the parameter set (the node's own and the method's, with ranges),
validated updates at run time, frame conversion and enhancement through the stream
layer, the latest-frame slot that drops stale frames instead of queueing them, the
diagnostics counters, and a warning throttle per kind of fault.

Threading model of both nodes: the middleware's callback only puts the message into a
:class:`FrameSlot` (replacing, and counting as dropped, a frame not yet taken); one
worker thread takes the newest frame, enhances it with :meth:`EnhancerCore.process_image`
and publishes. So the node always works on the newest frame and its latency stays one
frame however far behind the camera it falls.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..api import DEFAULT_METHOD
from ..methods import Method, Param, get_method, method_names
from ..stream import StreamEnhancer
from ..stream.enhancer import DEFAULT_SCENE_CUT
from .image_conv import (
    DecodedImage,
    EncodedImage,
    MalformedImage,
    decode_compressed,
    decode_image,
    encode_compressed,
    encode_image,
)

__all__ = [
    "NODE_PARAMS",
    "parameter_specs",
    "EnhancerCore",
    "FrameSlot",
    "Diagnostics",
    "DiagnosticReport",
    "Throttle",
    "KindThrottle",
    "FrameWorker",
    "stamp_seconds",
    "enhanced_topic_for",
]

#: The node's own parameters (the method's are added by :func:`parameter_specs`).
NODE_PARAMS: tuple[Param, ...] = (
    Param(
        "method",
        DEFAULT_METHOD,
        "enhancement method (see `clearwater methods`)",
        kind=str,
        choices=tuple(method_names()),
    ),
    Param("smoothing", True, "smooth the method's global statistics over time (stream layer)", kind=bool),
    Param("time_constant", 1.0, "smoothing time constant, seconds", low=0.01, high=60.0),
    Param(
        "scene_cut",
        DEFAULT_SCENE_CUT,
        "histogram distance that restarts the smoothing (1 disables it)",
        low=0.01,
        high=1.0,
    ),
    Param("publish_compressed", False, "also publish image_enhanced/compressed (JPEG)", kind=bool),
    Param("jpeg_quality", 90, "JPEG quality of image_enhanced/compressed", kind=int, low=1, high=100),
)

_STREAM_KEYS = ("method", "smoothing", "time_constant", "scene_cut")


def parameter_specs(method: str | Method) -> tuple[Param, ...]:
    """The node's parameters followed by those of ``method`` (ValueError if unknown)."""
    m = get_method(method)
    own = {p.name for p in NODE_PARAMS}
    clash = [p.name for p in m.params if p.name in own]
    if clash:
        raise ValueError(f"method {m.name!r} declares parameters {clash} that clash with the node's own")
    return NODE_PARAMS + tuple(m.params)


def stamp_seconds(stamp: Any) -> float:
    """A header stamp in seconds: ROS 2 / rosbags (``sec``, ``nanosec``) or rospy (``secs``, ``nsecs``)."""
    if hasattr(stamp, "nanosec"):
        return float(stamp.sec) + float(stamp.nanosec) * 1e-9
    return float(stamp.secs) + float(stamp.nsecs) * 1e-9


def enhanced_topic_for(topic: str) -> str:
    """The enhanced topic beside ``topic``, named as ``image_transport`` names topics.

    ``/cam/image_raw`` -> ``/cam/image_enhanced``; any other ``/cam/X`` ->
    ``/cam/X_enhanced`` (``/cam/image_rect`` -> ``/cam/image_rect_enhanced``). A
    compressed transport topic keeps its ``/compressed`` and the rule applies to its base
    topic: ``/cam/image_raw/compressed`` -> ``/cam/image_enhanced/compressed``.
    """
    base, suffix = topic.rstrip("/"), ""
    if base.endswith("/compressed"):
        base, suffix = base[: -len("/compressed")], "/compressed"
    ns, _, name = base.rpartition("/")
    name = "image_enhanced" if name == "image_raw" else f"{name}_enhanced"
    return f"{ns}/{name}{suffix}" if ns or base.startswith("/") else f"{name}{suffix}"


class EnhancerCore:
    """Validated parameters plus a :class:`~clearwater.stream.StreamEnhancer`; thread-safe.

    Parameters
    ----------
    values : mapping, optional
        Parameter values by name (node parameters of :data:`NODE_PARAMS` and the
        chosen method's); ``method`` is a registered name or a
        :class:`~clearwater.methods.Method`. Names that are neither are not errors (a parameter server
        holds other things, and the parameters of a method used before): they are
        listed in :attr:`ignored`.

    Raises
    ------
    ValueError
        An unknown method or an invalid value, naming the parameter.
    """

    def __init__(self, values: Mapping[str, Any] | None = None) -> None:
        self._lock = threading.Lock()
        self.ignored: list[str] = []
        self.values: dict[str, Any] = {}
        self._stream: StreamEnhancer | None = None
        self._apply(dict(values or {}), initial=True)

    @property
    def specs(self) -> tuple[Param, ...]:
        """The parameters of the node with its current method."""
        return parameter_specs(self.values["method"])

    @property
    def method(self) -> str:
        """The current method's name."""
        m = self.values["method"]
        return m.name if isinstance(m, Method) else m

    def _resolve(self, values: Mapping[str, Any], base: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
        node = {p.name: p for p in NODE_PARAMS}
        method = values.get("method", base.get("method", DEFAULT_METHOD))
        if not isinstance(method, Method):  # a Method object is taken as is (tests, Python callers)
            method = node["method"].check(method)
        specs = {p.name: p for p in parameter_specs(method)}
        out: dict[str, Any] = {"method": method}
        for name, spec in specs.items():
            if name == "method":
                continue
            if name in values:
                out[name] = spec.check(values[name])
            elif name in base:
                out[name] = base[name]
            else:
                out[name] = spec.default
        ignored = sorted(k for k in values if k not in specs)
        return out, ignored

    def _apply(self, changes: dict[str, Any], *, initial: bool = False) -> dict[str, Any]:
        base = {} if initial else self.values
        if not initial and "method" in changes and changes["method"] != self.values["method"]:
            # a new method starts from its own defaults, not the old method's values
            base = {k: v for k, v in self.values.items() if k in {p.name for p in NODE_PARAMS}}
        values, ignored = self._resolve(changes, base)
        applied = {k: v for k, v in values.items() if self.values.get(k, object()) != v}
        rebuild = self._stream is None or any(k in applied for k in _STREAM_KEYS)
        own = {p.name for p in NODE_PARAMS}
        method_values = {k: v for k, v in values.items() if k not in own}
        if rebuild:
            stream = StreamEnhancer(
                values["method"],
                time_constant=values["time_constant"],
                smoothing=values["smoothing"],
                scene_cut=values["scene_cut"],
                **method_values,
            )
            self._stream = stream
        elif applied and self._stream is not None:  # not rebuilt: the stream exists
            self._stream.set_params(**method_values)
        self.values = values
        self.ignored = ignored
        return applied

    def _built_stream(self) -> StreamEnhancer:
        if self._stream is None:  # not reached: __init__ builds it
            raise RuntimeError("the stream enhancer was not built")
        return self._stream

    def update(self, changes: Mapping[str, Any]) -> dict[str, Any]:
        """Apply changed values between frames; return those that changed.

        Invalid values raise ValueError and leave everything as it was. Changing
        ``method``, ``smoothing``, ``time_constant`` or ``scene_cut`` restarts the
        smoothing; a method parameter keeps it.
        """
        with self._lock:
            return self._apply(dict(changes))

    def reset(self) -> None:
        """Forget the smoothed statistics (e.g. after a jump back in time)."""
        with self._lock:
            self._built_stream().reset()

    def enhance_rgb(self, rgb: np.ndarray, timestamp: float | None = None) -> np.ndarray:
        """Enhance one RGB uint8 frame through the stream layer."""
        with self._lock:
            return self._built_stream().process(rgb, timestamp)

    def process_image(self, msg: Any, timestamp: float | None = None) -> tuple[EncodedImage, np.ndarray]:
        """Decode a ``sensor_msgs/Image``, enhance it, encode it in the input's encoding.

        Returns the output fields and the enhanced RGB frame (for a compressed copy).
        Raises :class:`~clearwater.ros.image_conv.MalformedImage` for a bad message.
        """
        decoded: DecodedImage = decode_image(msg)
        out = self.enhance_rgb(decoded.rgb, timestamp)
        return encode_image(out, decoded), out

    def process_compressed(self, msg: Any, timestamp: float | None = None) -> tuple[str, np.ndarray]:
        """Decode a ``sensor_msgs/CompressedImage``, enhance it, re-encode in its format."""
        out = self.enhance_rgb(decode_compressed(msg), timestamp)
        return encode_compressed(out, fmt=str(msg.format), jpeg_quality=self.values["jpeg_quality"])

    def compress(self, rgb: np.ndarray) -> tuple[str, np.ndarray]:
        """JPEG for ``image_enhanced/compressed`` at the configured quality."""
        return encode_compressed(rgb, fmt="jpeg", jpeg_quality=self.values["jpeg_quality"])


class FrameSlot:
    """Holds only the newest item; a put over an item not yet taken drops the old one."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._item: Any = None
        self._full = False
        self._closed = False
        self.dropped = 0

    def put(self, item: Any) -> bool:
        """Store ``item``; return True when it replaced (dropped) an untaken one."""
        with self._cond:
            replaced = self._full
            self.dropped += int(replaced)
            self._item, self._full = item, True
            self._cond.notify()
            return replaced

    def take(self, timeout: float | None = None) -> Any:
        """The newest item, waiting up to ``timeout`` s; None on timeout or when closed."""
        with self._cond:
            if not self._full and not self._closed:
                self._cond.wait(timeout)
            if not self._full:
                return None
            item, self._item, self._full = self._item, None, False
            return item

    def close(self) -> None:
        """Wake every waiting :meth:`take` (which then returns None)."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()


@dataclass(frozen=True)
class DiagnosticReport:
    """One diagnostics status: level 0 OK, 1 WARN (``diagnostic_msgs/DiagnosticStatus``)."""

    level: int
    message: str
    values: tuple[tuple[str, str], ...]


@dataclass
class Diagnostics:
    """Counters for the 1 Hz diagnostics: rate, processing time, dropped, malformed."""

    received: int = 0
    processed: int = 0
    dropped: int = 0
    malformed: int = 0
    idle: int = 0
    _last_seq: int | None = None
    _window: deque = field(default_factory=lambda: deque(maxlen=1000))
    _last_report: float | None = None
    _last_counts: tuple[int, int, int] = (0, 0, 0)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def on_received(self) -> None:
        with self._lock:
            self.received += 1

    def on_sequence(self, seq: int) -> int:
        """Count frames lost before they reached the node, from ROS 1 ``header.seq`` gaps.

        A publisher numbers its messages 1, 2, 3...; a jump of more than one means the
        transport dropped frames (rospy's ``queue_size=1`` keeps only the newest of a
        read). A smaller or equal number (a new publisher) restarts the count. Returns
        the frames counted as dropped.
        """
        with self._lock:
            last, self._last_seq = self._last_seq, int(seq)
            gap = int(seq) - last - 1 if last is not None and int(seq) > last else 0
            self.dropped += gap
            return gap

    def on_dropped(self, n: int = 1) -> None:
        with self._lock:
            self.dropped += n

    def on_idle(self) -> None:
        """A frame taken while no output had a subscriber (not processed)."""
        with self._lock:
            self.idle += 1

    def on_malformed(self) -> None:
        with self._lock:
            self.malformed += 1

    def on_processed(self, seconds: float, now: float | None = None) -> None:
        with self._lock:
            self.processed += 1
            self._window.append((time.monotonic() if now is None else now, seconds))

    def report(self, now: float | None = None, *, method: str = "", subscribed: bool = True) -> DiagnosticReport:
        """Status since the previous report: output rate, processing time, drops."""
        now = time.monotonic() if now is None else now
        with self._lock:
            since = self._last_report
            times = [s for t, s in self._window if since is None or t > since]
            elapsed = (now - since) if since is not None else None
            p0, d0, m0 = self._last_counts
            new_p, new_d, new_m = self.processed - p0, self.dropped - d0, self.malformed - m0
            self._last_report, self._last_counts = now, (self.processed, self.dropped, self.malformed)
            totals = (self.received, self.processed, self.dropped, self.malformed, self.idle)
        rate = new_p / elapsed if elapsed and elapsed > 0 else 0.0
        mean_ms = 1000.0 * float(np.mean(times)) if times else math.nan
        max_ms = 1000.0 * float(np.max(times)) if times else math.nan
        level, message = 0, "enhancing" if new_p else ("idle: no subscribers" if not subscribed else "no frames")
        if new_m:
            level, message = 1, f"{new_m} malformed frame(s) in the last period"
        elif new_d and new_d >= new_p:
            level, message = 1, f"falling behind: {new_d} dropped, {new_p} processed in the last period"
        values = (
            ("method", method),
            ("rate (Hz)", f"{rate:.2f}"),
            ("processing time mean (ms)", f"{mean_ms:.2f}"),
            ("processing time max (ms)", f"{max_ms:.2f}"),
            ("frames received", str(totals[0])),
            ("frames processed", str(totals[1])),
            ("frames dropped", str(totals[2])),
            ("frames malformed", str(totals[3])),
            ("frames ignored (no subscriber)", str(totals[4])),
        )
        return DiagnosticReport(level, message, values)


class Throttle:
    """Let an event through at most once per ``period`` seconds, counting the rest."""

    def __init__(self, period: float = 5.0) -> None:
        if not period > 0:
            raise ValueError(f"period must be positive seconds, got {period!r}")
        self.period = float(period)
        self._last: float | None = None
        self.suppressed = 0

    def ready(self, now: float | None = None) -> tuple[bool, int]:
        """(True, events suppressed since the last one) when due, else (False, 0)."""
        now = time.monotonic() if now is None else now
        if self._last is None or now - self._last >= self.period:
            self._last, n, self.suppressed = now, self.suppressed, 0
            return True, n
        self.suppressed += 1
        return False, 0


class KindThrottle:
    """At most one warning per ``period`` seconds for each kind of fault, each kind on its own.

    So eight different faults in a second give eight lines, and a fault that repeats
    gives one line per period; the next line of a kind says how many of that kind were
    held back, naming it.
    """

    def __init__(self, period: float = 5.0) -> None:
        if not period > 0:
            raise ValueError(f"period must be positive seconds, got {period!r}")
        self.period = float(period)
        self._kinds: dict[str, Throttle] = {}

    def message(self, kind: str, text: str, now: float | None = None) -> str | None:
        """The line to log for a fault of ``kind``, or None while that kind is held back."""
        throttle = self._kinds.get(kind)
        if throttle is None:
            throttle = self._kinds[kind] = Throttle(self.period)
        ok, suppressed = throttle.ready(now)
        if not ok:
            return None
        if not suppressed:
            return text
        return f"{text} ({suppressed} more {kind!r} warning{'s' if suppressed != 1 else ''} suppressed)"


class FrameWorker:
    """The worker thread of both nodes: newest frame -> ``handle(msg)`` -> diagnostics.

    The middleware callback calls :meth:`offer` (cheap: it only fills the slot). The
    thread takes the newest frame, skips it while ``wanted()`` is false (nobody
    subscribes), and runs ``handle`` (enhance and publish). Any exception from ``handle``
    counts as a malformed frame and is reported through ``warn`` at most once per
    ``warn_period`` seconds for each kind of fault (a :class:`MalformedImage`'s ``kind``,
    or the type of another exception), naming the kind; the thread goes on with the
    next frame.
    """

    def __init__(
        self,
        handle: Callable[[Any], None],
        *,
        wanted: Callable[[], bool],
        warn: Callable[[str], Any],
        diag: Diagnostics | None = None,
        warn_period: float = 5.0,
        name: str = "clearwater-worker",
    ) -> None:
        self.handle, self.wanted, self.warn = handle, wanted, warn
        self.diag = diag if diag is not None else Diagnostics()
        self.slot = FrameSlot()
        self.throttle = KindThrottle(warn_period)
        self._running = True
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self) -> FrameWorker:
        self._thread.start()
        return self

    def offer(self, msg: Any) -> None:
        """From the subscription callback: keep ``msg`` as the newest frame."""
        self.diag.on_received()
        if self.slot.put(msg):
            self.diag.on_dropped()

    def stop(self, timeout: float | None = 5.0) -> None:
        """End the thread (after the frame in hand, if any)."""
        self._running = False
        self.slot.close()
        if self._thread.is_alive():
            self._thread.join(timeout)

    def _run(self) -> None:
        while self._running:
            msg = self.slot.take(timeout=0.5)
            if msg is None:
                continue
            if not self.wanted():
                self.diag.on_idle()
                continue
            t0 = time.perf_counter()
            try:
                self.handle(msg)
            except Exception as exc:  # a malformed frame or a failing method must not stop the node
                self.diag.on_malformed()
                if isinstance(exc, MalformedImage):
                    kind, what = exc.kind, f"malformed frame ({exc.kind})"
                else:
                    kind = what = f"frame that failed ({type(exc).__name__})"
                line = self.throttle.message(kind, f"clearwater: skipping a {what}: {exc}")
                if line is not None:
                    self.warn(line)
                continue
            self.diag.on_processed(time.perf_counter() - t0)
