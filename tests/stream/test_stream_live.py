"""The live path: one-slot buffers that drop instead of queueing, sources, the HTTP endpoints."""

from __future__ import annotations

import json
import logging
import shutil
import socket
import struct
import subprocess
import threading
import time
import urllib.error
import urllib.request
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np
import pytest

from clearwater.stream.live import LatestFrame, LiveEnhancer, SourceError, open_source, parse_address, serve_live


def _clip(path: Path, frames: int = 30, rate: int = 30, size=(96, 64)) -> None:
    w, h = size
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=rate)
        vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
        vs.codec_context.options = {"preset": "ultrafast"}
        for i in range(frames):
            rgb = np.full((h, w, 3), (20 + 5 * i) % 256, np.uint8)
            f = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            f.pts, f.time_base = i, Fraction(1, rate)
            out.mux(vs.encode(f))
        out.mux(vs.encode(None))


def test_latest_frame_keeps_only_the_newest_and_counts_drops():
    slot = LatestFrame()
    for i in range(5):
        slot.put(i)
    assert slot.take(timeout=0) == (5, 4)
    assert slot.dropped == 4
    assert slot.take(timeout=0.01) is None  # nothing newer
    slot.put("x")
    assert slot.take(timeout=0) == (6, "x")
    assert slot.dropped == 4


def test_latest_frame_peek_does_not_consume():
    slot = LatestFrame()
    slot.put("a")
    assert slot.take(after=0, timeout=0) == (1, "a")
    assert slot.take(after=1, timeout=0.01) is None
    assert slot.take(timeout=0) == (1, "a")  # still there for the consumer
    slot.put("b")
    assert slot.dropped == 0


def test_latest_frame_wakes_a_waiting_consumer_and_close_releases_it():
    slot = LatestFrame()
    got = []
    t = threading.Thread(target=lambda: got.append(slot.take(timeout=5)))
    t.start()
    time.sleep(0.05)
    slot.put("frame")
    t.join(timeout=5)
    assert got == [(1, "frame")]
    t = threading.Thread(target=lambda: got.append(slot.take(timeout=5)))
    t.start()
    slot.close()
    t.join(timeout=5)
    assert got[-1] is None and not t.is_alive()


def test_file_source_is_played_at_its_own_rate(tmp_path):
    clip = tmp_path / "c.mp4"
    _clip(clip, frames=15, rate=30)
    start = time.perf_counter()
    frames = list(open_source(str(clip), loop=False))
    elapsed = time.perf_counter() - start
    assert len(frames) == 15 and frames[0].shape == (64, 96, 3)
    assert elapsed >= 14 / 30 * 0.9


def test_bad_sources_are_named_in_the_error(tmp_path):
    with pytest.raises(SourceError, match="no such file"):
        open_source(str(tmp_path / "missing.mp4"))
    bad = tmp_path / "bad.mp4"
    bad.write_text("not a video")
    with pytest.raises(SourceError, match="bad.mp4"):
        open_source(str(bad))


@pytest.mark.parametrize(
    "text, expected",
    [
        ("127.0.0.1:8080", ("127.0.0.1", 8080)),
        (":9000", ("127.0.0.1", 9000)),
        ("8081", ("127.0.0.1", 8081)),
        ("0.0.0.0:80", ("0.0.0.0", 80)),
        ("[::1]:8080", ("::1", 8080)),
    ],
)
def test_parse_address(text, expected):
    assert parse_address(text) == expected


@pytest.mark.parametrize("text", ["", "host:", "a:b", "1.2.3.4:99999"])
def test_parse_address_rejects(text):
    with pytest.raises(ValueError, match="--serve"):
        parse_address(text)


def test_server_endpoints_serve_page_frames_and_figures(tmp_path):
    clip = tmp_path / "c.mp4"
    _clip(clip, frames=30, rate=30)
    live = LiveEnhancer(str(clip), method="identity")
    server = serve_live(live, "127.0.0.1", 0)
    try:
        with urllib.request.urlopen(server.url, timeout=10) as r:
            page = r.read().decode()
        assert 'id="raw"' in page and 'id="enhanced"' in page and "stats.json" in page
        with urllib.request.urlopen(server.url + "enhanced.jpg", timeout=10) as r:
            assert r.headers["Content-Type"] == "image/jpeg"
            img = cv2.imdecode(np.frombuffer(r.read(), np.uint8), cv2.IMREAD_COLOR)
        assert img.shape == (64, 96, 3)
        with urllib.request.urlopen(server.url + "raw.mjpg", timeout=10) as r:
            assert r.headers["Content-Type"].startswith("multipart/x-mixed-replace")
            chunk = r.read(4096)
        assert b"--clearwater-frame" in chunk and b"Content-Type: image/jpeg" in chunk
        time.sleep(0.6)
        with urllib.request.urlopen(server.url + "stats.json", timeout=10) as r:
            stats = json.load(r)
        assert stats["method"] == "identity" and stats["size"] == [96, 64]
        assert stats["frames_out"] >= 1 and stats["input_fps"] > 10
        assert stats["latency_ms"] >= stats["processing_ms"] > 0
        with pytest.raises(urllib.error.HTTPError, match="404"):
            urllib.request.urlopen(server.url + "nothing", timeout=10)
    finally:
        server.close()
        live.stop()


def test_slow_processing_drops_frames_instead_of_queueing(tmp_path):
    from clearwater.methods.registry import Method

    def slow(image, stats):
        time.sleep(0.1)
        return image.copy()

    clip = tmp_path / "c.mp4"
    _clip(clip, frames=30, rate=30)
    live = LiveEnhancer(str(clip), method=Method("slow", "-", "-", (), slow), loop=False)
    start = time.monotonic()
    live.start()
    deadline = start + 20
    while not live.source_ended and time.monotonic() < deadline:
        time.sleep(0.02)
    elapsed = time.monotonic() - start
    time.sleep(0.3)
    stats = live.stats()
    live.stop()
    assert stats["frames_in"] == 30
    # at 0.1 s a frame the processor takes at most elapsed / 0.1 + 2 of them; the rest are dropped
    assert stats["frames_out"] <= elapsed / 0.1 + 2
    assert stats["dropped"] >= 30 - (elapsed / 0.1 + 2) and stats["dropped"] > 0
    assert stats["frames_out"] + stats["dropped"] == 30
    # no backlog: a frame waits at most for the one being processed
    lat, proc = live.timings()
    assert max(t - p for t, p in zip(lat, proc, strict=True)) <= max(proc) + 0.05


def _get(port: int, path: str, host: str | None, timeout: float = 10.0) -> tuple[int, bytes]:
    """A GET over a raw socket, with the Host header as given (None: no Host header)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        head = (
            f"GET {path} HTTP/1.1\r\n" + (f"Host: {host}\r\n" if host is not None else "") + "Connection: close\r\n\r\n"
        )
        s.sendall(head.encode())
        data = b""
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
    status = int(data.split(b" ", 2)[1])
    return status, data.split(b"\r\n\r\n", 1)[1]


@pytest.fixture
def live_server(tmp_path):
    clip = tmp_path / "c.mp4"
    _clip(clip, frames=30, rate=30)
    live = LiveEnhancer(str(clip), method="identity")
    servers = []

    def start(port: int = 0, **kw):
        server = serve_live(live, "127.0.0.1", port, **kw)
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.close()
    live.stop()


def _drop(port: int, path: str, *, read: bool, reset: bool) -> None:
    """A client that asks for ``path``, maybe reads a bit of the answer, and goes away."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    if read:
        got = b""
        while b"\r\n\r\n" not in got:
            got += s.recv(4096)
    if reset:  # as a closed browser tab or a killed curl: a reset instead of an orderly close
        s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    s.close()


def test_client_disconnects_log_one_debug_line_and_no_traceback(live_server, capfd, caplog):
    caplog.set_level(logging.DEBUG, logger="clearwater.stream.live")
    server = live_server()
    port = server.server_address[1]
    with urllib.request.urlopen(server.url + "enhanced.jpg", timeout=10):  # frames are flowing
        pass
    drops = [
        (path, read, reset)
        for path in ("/enhanced.mjpg", "/raw.jpg", "/", "/stats.json")
        for read in (False, True)
        for reset in (True, False)
    ]
    for path, read, reset in drops:
        _drop(port, path, read=read, reset=reset)
        time.sleep(0.1)
    time.sleep(1.0)  # the MJPEG handlers notice at their next frame
    with urllib.request.urlopen(server.url + "stats.json", timeout=10) as r:  # still serving
        assert json.load(r)["frames_out"] >= 1
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Exception occurred" not in err, err[:2000]
    lines = [r for r in caplog.records if "disconnected" in r.getMessage()]
    assert lines, "no disconnect was noticed at all"
    assert all(r.levelno == logging.DEBUG and "\n" not in r.getMessage() and r.exc_info is None for r in lines)


@pytest.mark.parametrize("host", ["evil.example:{port}", "127.0.0.1:1", "localhost.evil.example:{port}", None])
def test_a_wrong_host_header_is_refused(live_server, host):
    server = live_server()
    port = server.server_address[1]
    status, body = _get(port, "/stats.json", None if host is None else host.format(port=port))
    assert status == 403 and b"Host" in body


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LOCALHOST:{port}"])
def test_the_bound_address_and_localhost_are_accepted(live_server, host):
    server = live_server()
    port = server.server_address[1]
    status, body = _get(port, "/stats.json", host.format(port=port))
    assert status == 200 and json.loads(body)["method"] == "identity"


def test_allow_host_names_more_hosts(live_server):
    server = live_server(allow_hosts=["rov.local", "10.0.0.5:8080"])
    port = server.server_address[1]
    assert _get(port, "/stats.json", f"rov.local:{port}")[0] == 200
    assert _get(port, "/stats.json", "10.0.0.5:8080")[0] == 200
    assert _get(port, "/stats.json", f"10.0.0.5:{port}")[0] == 403
    assert _get(port, "/stats.json", f"other.local:{port}")[0] == 403


def test_listen_backlog_is_at_least_64(live_server):
    server = live_server()
    port = server.server_address[1]
    if shutil.which("ss") is None:
        pytest.skip("no ss to read the backlog of the listening socket")
    run = subprocess.run(["ss", "-ltnH", f"sport = :{port}"], capture_output=True, text=True, timeout=10)
    rows = [line.split() for line in run.stdout.splitlines() if line.strip()]
    assert rows, run.stdout + run.stderr
    assert int(rows[0][2]) >= 64  # Send-Q of a listening socket is its backlog


def test_half_open_clients_are_closed_after_the_timeout_and_threads_stay_bounded(live_server):
    server = live_server(timeout=1.0, max_connections=8)
    port = server.server_address[1]
    peak, sampling = [0], threading.Event()

    def sample():
        while not sampling.is_set():
            peak[0] = max(peak[0], threading.active_count())
            time.sleep(0.005)

    sampler = threading.Thread(target=sample)
    sampler.start()
    before = threading.active_count()
    idle = [socket.create_connection(("127.0.0.1", port), timeout=10) for _ in range(40)]  # send nothing
    try:
        time.sleep(0.3)
        status, body = _get(port, "/stats.json", f"127.0.0.1:{port}")
        assert status == 503 and b"8 connections" in body
        start = time.monotonic()
        answers = [s.recv(4096) for s in idle]
        assert time.monotonic() - start < 5
        assert all(a == b"" or a.startswith(b"HTTP/1.1 503 ") for a in answers)
        assert sum(a == b"" for a in answers) >= 8  # held until the timeout, then closed by the server
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and threading.active_count() > before:
            time.sleep(0.05)
        assert threading.active_count() <= before
        assert _get(port, "/stats.json", f"127.0.0.1:{port}")[0] == 200  # room again
    finally:
        sampling.set()
        sampler.join()
        for s in idle:
            s.close()
    assert peak[0] <= before + 8


def test_on_port_80_a_host_without_port_is_the_same_host(live_server):
    try:
        live_server(port=80)
    except OSError as exc:  # taken, or not allowed to bind below 1024
        pytest.skip(f"cannot listen on 127.0.0.1:80: {exc}")
    assert _get(80, "/stats.json", "localhost")[0] == 200
    assert _get(80, "/stats.json", "127.0.0.1")[0] == 200
    assert _get(80, "/stats.json", "evil.example")[0] == 403
