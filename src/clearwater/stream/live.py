"""Live enhancement of a camera, a video file or a stream, served to a browser.

Three stages, each in its own thread, joined by one-slot buffers (never a queue that
can grow):

1. *capture* reads frames from the source as they come (a file is played at its
   own rate) and overwrites the slot; a frame overwritten before the processor took
   it is counted as dropped;
2. *process* always takes the newest frame, enhances it with a
   :class:`~clearwater.stream.enhancer.StreamEnhancer`, encodes the raw and the
   enhanced view as JPEG and publishes them;
3. the HTTP server (:class:`http.server.ThreadingHTTPServer`, one thread a client)
   streams the published JPEGs (``multipart/x-mixed-replace``, MJPEG) and the figures
   as JSON.

The server is meant for a trusted network but not defenceless on one: each connection
has a timeout (a client that sends nothing, or stops reading a stream, is closed
after it), the number of connections is bounded (beyond it a client gets ``503`` at
once, without a thread), the listen backlog is 128, and a request whose ``Host``
header is neither the bound address nor ``localhost`` (with the port), nor a host
allowed by name, gets ``403``, which closes the DNS-rebinding path to the feed. A
client that goes away is one debug line on the ``clearwater.stream.live`` logger.

So the latency a viewer sees is the processing time plus at most the wait for the
processor to finish the frame it was busy with: it never piles up.

Figures (``/stats.json``): input and output frames per second over the last two
seconds, the median latency from capture to published JPEGs, the median processing
time (enhancement and JPEG encoding), the median wait (latency minus processing),
the frames captured, published and dropped.
"""

from __future__ import annotations

import json
import logging
import re
import socket
import statistics
import threading
import time
from collections import deque
from collections.abc import Generator, Mapping, Sequence
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..api import DEFAULT_METHOD
from .enhancer import StreamEnhancer

__all__ = [
    "LatestFrame",
    "LiveEnhancer",
    "LiveServer",
    "open_source",
    "parse_address",
    "parse_allow_host",
    "serve_live",
]

#: Seconds of history behind the frames-per-second figures.
_RATE_WINDOW = 2.0
#: Frames of history behind the latency and processing medians.
_TIMING_WINDOW = 120
_BOUNDARY = b"clearwater-frame"
#: Seconds a connection may wait for the client (request, or room to send) before it is closed.
DEFAULT_TIMEOUT = 10.0
#: Connections served at once; beyond them a client gets 503.
DEFAULT_MAX_CONNECTIONS = 32
#: The listen backlog (the standard library's default of 5 refuses bursts of clients).
_BACKLOG = 128
#: Errors that mean the client went away (or stopped reading), not that the server failed.
_GONE = (BrokenPipeError, ConnectionResetError, ConnectionAbortedError, TimeoutError)

_log = logging.getLogger(__name__)


class SourceError(ValueError):
    """A live source that cannot be opened, with the source named."""


@dataclass
class Captured:
    """One frame from the source: RGB uint8 and the capture clock (``time.perf_counter``)."""

    rgb: np.ndarray
    captured: float


class LatestFrame:
    """A one-slot buffer: :meth:`put` overwrites, :meth:`take` waits for something newer.

    ``dropped`` counts the items overwritten before anyone took them.
    """

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._item: Any = None
        self._seq = 0
        self._taken = 0
        self._closed = False
        self.dropped = 0

    def put(self, item: Any) -> int:
        """Store ``item`` in place of the previous one; returns its sequence number (from 1)."""
        with self._cond:
            if self._seq > self._taken:
                self.dropped += 1
            self._seq += 1
            self._item = item
            self._cond.notify_all()
            return self._seq

    def take(self, *, after: int | None = None, timeout: float = 1.0) -> tuple[int, Any] | None:
        """The newest item with a sequence number above ``after`` (default: the last taken).

        Waits up to ``timeout`` seconds; None on timeout or once closed. Taking with
        the default ``after`` marks the item as consumed (it will not count as dropped).
        """
        with self._cond:
            consume = after is None
            floor = self._taken if after is None else after
            if not self._cond.wait_for(lambda: self._seq > floor or self._closed, timeout=timeout):
                return None
            if self._seq <= floor:
                return None
            if consume:
                self._taken = self._seq
            return self._seq, self._item

    def close(self) -> None:
        """Wake every waiter; later :meth:`take` calls return None when nothing newer is there."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()


def _is_camera(source: str) -> bool:
    return source.strip().isdigit()


def open_source(
    source: str | int, *, loop: bool = True, stop: threading.Event | None = None
) -> Generator[np.ndarray, None, None]:
    """Yield RGB uint8 frames from a camera index, a video file or a stream URL.

    A video file is played at its own rate (frames are held back to their
    timestamps) and, with ``loop``, starts again at its end. A camera or a stream
    delivers frames as they come. Files and URLs are read with PyAV (FFmpeg), cameras
    with OpenCV.
    """
    stop = stop or threading.Event()
    text = str(source)
    if _is_camera(text):
        cap = cv2.VideoCapture(int(text))
        if not cap.isOpened():
            raise SourceError(f"--source {text}: camera {text} cannot be opened")
        return _camera_frames(cap, stop)
    import av

    path = Path(text)
    is_file = path.exists()
    if not is_file and not re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*://", text):
        raise SourceError(
            f"--source {text!r}: no such file, and not a camera index (0, 1...) or a URL (rtsp://, http://...)"
        )
    try:
        container = av.open(text, "r", timeout=10.0)
    except av.FFmpegError as exc:
        raise SourceError(f"--source {text!r}: cannot be opened ({exc})") from None
    if not container.streams.video:
        container.close()
        raise SourceError(f"--source {text!r}: holds no video stream")
    return _av_frames(container, text, paced=is_file, loop=loop and is_file, stop=stop)


def _camera_frames(cap, stop: threading.Event) -> Generator[np.ndarray, None, None]:
    try:
        while not stop.is_set():
            ok, bgr = cap.read()
            if not ok:
                return
            yield cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    finally:
        cap.release()


def _av_frames(
    container, text: str, *, paced: bool, loop: bool, stop: threading.Event
) -> Generator[np.ndarray, None, None]:
    import av

    try:
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        while not stop.is_set():
            start = time.perf_counter()
            first = None
            count = 0
            for frame in container.decode(stream):
                if stop.is_set():
                    return
                if paced and frame.pts is not None:
                    t = float(frame.pts * frame.time_base)
                    first = t if first is None else first
                    delay = start + (t - first) - time.perf_counter()
                    if delay > 0:
                        stop.wait(delay)
                count += 1
                yield frame.to_ndarray(format="rgb24")
            if not loop or count == 0:
                return
            container.seek(0)
    except av.FFmpegError as exc:
        raise SourceError(f"--source {text!r}: reading failed ({exc})") from None
    finally:
        container.close()


class _Rate:
    """Events per second over a sliding window."""

    def __init__(self) -> None:
        self._times: deque[float] = deque()

    def tick(self, now: float) -> None:
        self._times.append(now)
        while self._times and now - self._times[0] > _RATE_WINDOW:
            self._times.popleft()

    def value(self, now: float) -> float:
        while self._times and now - self._times[0] > _RATE_WINDOW:
            self._times.popleft()
        if len(self._times) < 2:
            return 0.0
        span = max(now - self._times[0], self._times[-1] - self._times[0])
        return (len(self._times) - 1) / span if span > 0 else 0.0


@dataclass
class Published:
    """The latest output: both views as JPEG."""

    raw_jpeg: bytes
    enhanced_jpeg: bytes


class LiveEnhancer:
    """Capture, enhance and publish the newest frame of a live source (see the module docstring).

    Parameters
    ----------
    source : str or int
        Camera index, video file or stream URL (see :func:`open_source`).
    method, params
        Method name and parameters, as for :func:`clearwater.enhance`.
    smoothing, time_constant
        Temporal smoothing (see :class:`~clearwater.stream.enhancer.StreamEnhancer`).
    loop : bool
        Play a video file again when it ends.
    jpeg_quality : int
        Quality (1..100) of the published views.
    """

    def __init__(
        self,
        source: str | int,
        *,
        method: str = DEFAULT_METHOD,
        params: Mapping[str, Any] | None = None,
        smoothing: bool = True,
        time_constant: float = 1.0,
        loop: bool = True,
        jpeg_quality: int = 80,
    ) -> None:
        if not 1 <= int(jpeg_quality) <= 100:
            raise ValueError(f"jpeg_quality must lie in 1..100, got {jpeg_quality!r}")
        self.source = str(source)
        self.enhancer = StreamEnhancer(method, smoothing=smoothing, time_constant=time_constant, **dict(params or {}))
        self.jpeg_quality = int(jpeg_quality)
        self._stop = threading.Event()
        self._frames = open_source(self.source, loop=loop, stop=self._stop)
        self.input = LatestFrame()
        self.output = LatestFrame()
        self._in_rate = _Rate()
        self._out_rate = _Rate()
        self._lock = threading.Lock()
        self._latency: deque[float] = deque(maxlen=_TIMING_WINDOW)
        self._processing: deque[float] = deque(maxlen=_TIMING_WINDOW)
        self.captured = 0
        self.published = 0
        self.size: tuple[int, int] | None = None
        self.error: str | None = None
        self.source_ended = False
        self._threads: list[threading.Thread] = []

    # -- the two worker threads -------------------------------------------------
    def _capture(self) -> None:
        try:
            for rgb in self._frames:
                now = time.perf_counter()
                self.captured += 1
                with self._lock:
                    self._in_rate.tick(now)
                self.input.put(Captured(rgb, now))
                if self._stop.is_set():
                    break
        except Exception as exc:  # reported on the page and by the CLI
            self.error = str(exc)
        finally:
            self.source_ended = True

    def _process(self) -> None:
        params = [int(cv2.IMWRITE_JPEG_QUALITY), self.jpeg_quality]
        while not self._stop.is_set():
            got = self.input.take(timeout=0.2)
            if got is None:
                continue
            item: Captured = got[1]
            start = time.perf_counter()
            try:
                out = self.enhancer.process(item.rgb, timestamp=item.captured)
                ok1, raw = cv2.imencode(".jpg", cv2.cvtColor(item.rgb, cv2.COLOR_RGB2BGR), params)
                ok2, enh = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR), params)
            except Exception as exc:
                self.error = f"processing failed: {exc}"
                self._stop.set()
                break
            done = time.perf_counter()
            if not (ok1 and ok2):
                continue
            self.size = (item.rgb.shape[1], item.rgb.shape[0])
            with self._lock:
                self._latency.append(done - item.captured)
                self._processing.append(done - start)
                self._out_rate.tick(done)
            self.published += 1
            self.output.put(Published(raw.tobytes(), enh.tobytes()))
        self.output.close()

    # -- control ------------------------------------------------------------------
    def start(self) -> LiveEnhancer:
        """Start the capture and processing threads."""
        for target, name in ((self._capture, "clearwater-capture"), (self._process, "clearwater-process")):
            t = threading.Thread(target=target, name=name, daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def stop(self) -> None:
        """Stop both threads (the source is closed)."""
        self._stop.set()
        self.input.close()
        self.output.close()
        for t in self._threads:
            t.join(timeout=5)
        if not any(t.is_alive() for t in self._threads):
            self._frames.close()  # releases the camera or file even if capture never started

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def stats(self) -> dict[str, Any]:
        """The live figures (see the module docstring); times in milliseconds."""
        now = time.perf_counter()
        with self._lock:
            lat = list(self._latency)
            proc = list(self._processing)
            fps_in = self._in_rate.value(now)
            fps_out = self._out_rate.value(now)
        waits = [a - b for a, b in zip(lat, proc, strict=True)]
        med = lambda xs: round(statistics.median(xs) * 1e3, 2) if xs else None  # noqa: E731
        return {
            "source": self.source,
            "method": self.enhancer.method.name,
            "params": self.enhancer.params,
            "smoothing": self.enhancer.smoothing,
            "size": list(self.size) if self.size else None,
            "input_fps": round(fps_in, 2),
            "output_fps": round(fps_out, 2),
            "latency_ms": med(lat),
            "processing_ms": med(proc),
            "wait_ms": med(waits),
            "frames_in": self.captured,
            "frames_out": self.published,
            "dropped": self.input.dropped,
            "scene_cuts": self.enhancer.scene_cuts,
            "source_ended": self.source_ended,
            "error": self.error,
        }

    def clear_timings(self) -> None:
        """Forget the latency and processing history (e.g. after a warm-up)."""
        with self._lock:
            self._latency.clear()
            self._processing.clear()

    def timings(self) -> tuple[list[float], list[float]]:
        """Recent latencies and processing times in seconds (for benchmarks)."""
        with self._lock:
            return list(self._latency), list(self._processing)


def _page() -> bytes:
    return resources.files("clearwater.stream").joinpath("live.html").read_bytes()


class _Handler(BaseHTTPRequestHandler):
    server: LiveServer
    protocol_version = "HTTP/1.1"

    def setup(self) -> None:
        self.timeout = self.server.timeout  # applied to the socket by StreamRequestHandler.setup
        super().setup()

    def log_message(self, format: str, *args: Any) -> None:  # quiet: the CLI shows figures instead
        pass

    def _send(self, code: int, body: bytes, ctype: str) -> None:
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        refusal = self.server.refuse_host(self.headers.get("Host"))
        if refusal is not None:
            self.close_connection = True
            self._send(403, refusal.encode(), "text/plain; charset=utf-8")
            return
        live = self.server.live
        path = self.path.split("?", 1)[0]
        if path in ("/", "/index.html"):
            self._send(200, _page(), "text/html; charset=utf-8")
        elif path == "/stats.json":
            self._send(200, json.dumps(live.stats()).encode(), "application/json")
        elif path in ("/raw.mjpg", "/enhanced.mjpg"):
            self._stream(path.startswith("/raw"))
        elif path in ("/raw.jpg", "/enhanced.jpg"):
            got = live.output.take(after=0, timeout=5.0)
            if got is None:
                self._send(503, b"no frame yet", "text/plain")
            else:
                pub: Published = got[1]
                self._send(200, pub.raw_jpeg if path.startswith("/raw") else pub.enhanced_jpeg, "image/jpeg")
        elif path == "/favicon.ico":
            self.send_response(204)
            self.send_header("Content-Length", "0")
            self.end_headers()
        else:
            self._send(404, f"not found: {path}".encode(), "text/plain")

    def _stream(self, raw: bool) -> None:
        live = self.server.live
        self.close_connection = True
        self.send_response(200)
        self.send_header("Content-Type", f"multipart/x-mixed-replace; boundary={_BOUNDARY.decode()}")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        seen = 0
        while not live.stopped and not self.server.closing.is_set():
            got = live.output.take(after=seen, timeout=0.5)
            if got is None:
                continue
            seen, pub = got
            jpeg = pub.raw_jpeg if raw else pub.enhanced_jpeg
            head = b"--%s\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % (_BOUNDARY, len(jpeg))
            self.wfile.write(head + jpeg + b"\r\n")  # a client gone or not reading raises here
            self.wfile.flush()


class LiveServer(ThreadingHTTPServer):
    """The page, the two MJPEG views and the figures of a :class:`LiveEnhancer`.

    Routes: ``/`` (page), ``/raw.mjpg`` and ``/enhanced.mjpg`` (MJPEG streams),
    ``/raw.jpg`` and ``/enhanced.jpg`` (the latest frame), ``/stats.json``.

    Parameters
    ----------
    live : LiveEnhancer
        What to serve.
    host, port
        The address to listen on (port 0: any free port).
    allow_hosts : sequence of str
        ``Host`` header values accepted beside the bound address and ``localhost``:
        ``NAME`` (with this server's port) or ``NAME:PORT``.
    timeout : float
        Seconds a connection may wait on its client before it is closed.
    max_connections : int
        Connections served at once; more get ``503`` straight away.
    """

    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = _BACKLOG

    def __init__(
        self,
        live: LiveEnhancer,
        host: str = "127.0.0.1",
        port: int = 8080,
        *,
        allow_hosts: Sequence[str] = (),
        timeout: float = DEFAULT_TIMEOUT,
        max_connections: int = DEFAULT_MAX_CONNECTIONS,
    ) -> None:
        if not float(timeout) > 0:
            raise ValueError(f"timeout must be positive seconds, got {timeout!r}")
        if int(max_connections) < 1:
            raise ValueError(f"max_connections must be at least 1, got {max_connections!r}")
        self.live = live
        self.closing = threading.Event()
        self.timeout = float(timeout)
        self.max_connections = int(max_connections)
        self._active = 0
        self._active_lock = threading.Lock()
        if ":" in host:
            self.address_family = socket.AF_INET6
        super().__init__((host, port), _Handler)
        bound_port = self.server_address[1]
        names = [_host_header(host, bound_port), f"localhost:{bound_port}"]
        for extra in allow_hosts:
            names.append(parse_allow_host(extra, bound_port))
        self.allowed_hosts = tuple(dict.fromkeys(names))

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{_host_header(host, port)}/"

    def refuse_host(self, header: str | None) -> str | None:
        """None when ``header`` (a request's ``Host``) names this server, else why not."""
        allowed = ", ".join(self.allowed_hosts)
        if not header:
            return f"forbidden: the request has no Host header (allowed: {allowed})\n"
        value = header.strip().lower()
        port = self.server_address[1]
        if port == 80 and (value.endswith("]") or ":" not in value):
            value = f"{value}:80"  # a browser leaves out the default port
        if value in self.allowed_hosts:
            return None
        return (
            f"forbidden: Host {header.strip()!r} is not this server (allowed: {allowed}); "
            "start clearwater live with --allow-host NAME to accept another name\n"
        )

    # -- a bounded number of connection threads ---------------------------------------
    def process_request(self, request: socket.socket, client_address: Any) -> None:
        with self._active_lock:
            full = self._active >= self.max_connections
            if not full:
                self._active += 1
        if full:
            self._refuse(request)
            return
        try:
            super().process_request(request, client_address)
        except BaseException:
            with self._active_lock:
                self._active -= 1
            raise

    def process_request_thread(self, request: socket.socket, client_address: Any) -> None:
        try:
            super().process_request_thread(request, client_address)
        finally:
            with self._active_lock:
                self._active -= 1

    def _refuse(self, request: socket.socket) -> None:
        """Answer 503 from the accepting thread, without waiting on the client."""
        body = f"busy: {self.max_connections} connections are open; try again later\n".encode()
        head = (
            "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\n"
            f"Content-Length: {len(body)}\r\nRetry-After: 5\r\nConnection: close\r\n\r\n"
        ).encode()
        try:
            request.setblocking(False)
            try:
                request.recv(65536)  # what the client sent already, so closing does not reset the answer
            except BlockingIOError:
                pass
            request.settimeout(0.5)
            request.sendall(head + body)
        except OSError as exc:
            _log.debug("refused client went away: %s", exc)
        self.shutdown_request(request)

    def handle_error(self, request: Any, client_address: Any) -> None:
        """A client that went away is one debug line; anything else is logged with its traceback."""
        import sys

        exc = sys.exc_info()[1]
        if isinstance(exc, _GONE):
            _log.debug(
                "client %s disconnected: %s",
                client_address[0] if client_address else "?",
                f"{type(exc).__name__}: {exc}",
            )
        else:
            _log.error("error serving %s", client_address, exc_info=exc)

    def close(self) -> None:
        """Stop serving and release the port."""
        self.closing.set()
        self.shutdown()
        self.server_close()


def _host_header(host: str, port: int) -> str:
    """``host:port`` as a client writes it in ``Host`` (IPv6 in brackets), lower case."""
    host = host.lower()
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def parse_allow_host(text: str, port: int) -> str:
    """An ``--allow-host`` value as a ``Host`` header: ``NAME`` gets this server's port."""
    t = text.strip().lower()
    if not t or any(c.isspace() or c in "/@?#" for c in t):
        raise ValueError(f"--allow-host expects NAME or NAME:PORT (e.g. rov.local), got {text!r}")
    if t.startswith("["):
        return t if "]:" in t else f"{t}:{port}"
    if t.count(":") == 1:
        name, _, p = t.partition(":")
        if not name or not p.isdigit():
            raise ValueError(f"--allow-host expects NAME or NAME:PORT (e.g. rov.local), got {text!r}")
        return t
    if ":" in t:  # a bare IPv6 address
        return f"[{t}]:{port}"
    return f"{t}:{port}"


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT``, ``[IPv6]:PORT``, ``:PORT`` or ``PORT`` (host 127.0.0.1); ValueError names the option."""
    t = (text or "").strip()
    host, port = "", ""
    if t.startswith("["):
        inner, sep, rest = t[1:].partition("]")
        if sep and rest.startswith(":"):
            host, port = inner, rest[1:]
    elif t.isdigit():
        port = t
    else:
        host, _, port = t.rpartition(":")
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ValueError(f"--serve expects HOST:PORT with a port in 0..65535 (e.g. 127.0.0.1:8080), got {text!r}")
    return host or "127.0.0.1", int(port)


def serve_live(
    live: LiveEnhancer,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    allow_hosts: Sequence[str] = (),
    timeout: float = DEFAULT_TIMEOUT,
    max_connections: int = DEFAULT_MAX_CONNECTIONS,
) -> LiveServer:
    """Start ``live`` and a :class:`LiveServer` for it in a background thread; returns the server.

    ``allow_hosts``, ``timeout`` and ``max_connections`` are those of :class:`LiveServer`.
    """
    server = LiveServer(live, host, port, allow_hosts=allow_hosts, timeout=timeout, max_connections=max_connections)
    live.start()
    threading.Thread(
        target=server.serve_forever, kwargs={"poll_interval": 0.2}, name="clearwater-http", daemon=True
    ).start()
    return server
