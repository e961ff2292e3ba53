"""The live page in headless Chromium against a video-file source.

Chromium is driven through the DevTools protocol with a small WebSocket client written
here (stdlib only). The page must load, show both views as images, update its figures
and log no console error. A screenshot is saved (``CLEARWATER_SCREENSHOT=path`` keeps
a copy to look at).
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import socket
import struct
import subprocess
import time
import urllib.request
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np
import pytest

from clearwater.methods.registry import Method
from clearwater.stream.live import LiveEnhancer, serve_live

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.browser, pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")]


class DevTools:
    """The least of RFC 6455 needed to talk to one DevTools target: text frames, client-masked."""

    def __init__(self, ws_url: str, timeout: float = 10.0) -> None:
        rest = ws_url.split("://", 1)[1]
        hostport, path = rest.split("/", 1)
        host, port = hostport.rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("DevTools closed during the handshake")
            head += chunk
        status = head.split(b"\r\n", 1)[0]
        if b" 101 " not in status:
            raise ConnectionError(f"DevTools handshake refused: {status!r}")
        self._buf = head.split(b"\r\n\r\n", 1)[1]
        self._id = 0
        self.events: list[dict] = []

    def _read(self, n: int) -> bytes:
        while len(self._buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("DevTools connection closed")
            self._buf += chunk
        data, self._buf = self._buf[:n], self._buf[n:]
        return data

    def _send(self, text: str) -> None:
        payload = text.encode()
        mask = os.urandom(4)
        n = len(payload)
        if n < 126:
            header = struct.pack("!BB", 0x81, 0x80 | n)
        elif n < 65536:
            header = struct.pack("!BBH", 0x81, 0x80 | 126, n)
        else:
            header = struct.pack("!BBQ", 0x81, 0x80 | 127, n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def _message(self) -> dict:
        parts = []
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            mask = self._read(4) if b1 & 0x80 else None
            data = self._read(n)
            if mask:
                data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
            opcode = b0 & 0x0F
            if opcode == 8:
                raise ConnectionError("DevTools sent close")
            if opcode in (0, 1, 2):
                parts.append(data)
                if b0 & 0x80:
                    return json.loads(b"".join(parts))

    def call(self, method: str, **params) -> dict:
        self._id += 1
        self._send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = self._message()
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def close(self) -> None:
        self.sock.close()

    def evaluate(self, expression: str):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        return result["result"].get("value")

    def pump(self, seconds: float) -> None:
        """Collect events for a while (by evaluating a cheap expression now and then)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.evaluate("1")
            time.sleep(0.1)

    def errors(self) -> list[str]:
        out = []
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(json.dumps(p.get("args")))
            elif e.get("method") == "Runtime.exceptionThrown":
                out.append(json.dumps(p.get("exceptionDetails", {}).get("text")))
            elif e.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append(p["entry"].get("text", "") + " " + p["entry"].get("url", ""))
        return out


def _stretch_render(image, stats):
    lo, hi = stats["low"], np.maximum(stats["high"], stats["low"] + 1)
    return np.clip((image.astype(np.float32) - lo) * (255.0 / (hi - lo)), 0, 255).astype(np.uint8)


#: A visible, cheap enhancement for the page (test only).
STRETCH = Method(
    name="page-stretch",
    summary="min-max stretch (test only)",
    citation="-",
    params=(),
    render=_stretch_render,
    estimate=lambda image: {
        "low": image.reshape(-1, 3).min(0).astype(float),
        "high": image.reshape(-1, 3).max(0).astype(float),
    },
)


def _clip(path: Path, frames: int = 45, rate: int = 15, size=(320, 240)) -> None:
    w, h = size
    yy, xx = np.mgrid[0:h, 0:w]
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=rate)
        vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
        vs.codec_context.options = {"preset": "ultrafast"}
        for i in range(frames):
            rgb = np.stack([40 + (xx // 4 + i) % 60, 80 + yy // 6, 90 + (xx + yy) // 10], axis=2).astype(np.uint8)
            f = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            f.pts, f.time_base = i, Fraction(1, rate)
            out.mux(vs.encode(f))
        out.mux(vs.encode(None))


def _devtools_url(proc: subprocess.Popen, deadline: float) -> str:
    while time.monotonic() < deadline:
        line = proc.stderr.readline().decode(errors="replace")
        if "DevTools listening on" in line:
            return line.split("DevTools listening on", 1)[1].strip()
        if not line and proc.poll() is not None:
            break
    raise RuntimeError("chromium did not report its DevTools address")


def _chromium(tmp_path: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--disable-extensions",
            f"--user-data-dir={tmp_path / 'profile'}",
            "--remote-debugging-port=0",
            "--window-size=1200,800",
            *args,
            "about:blank",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _page_devtools(proc: subprocess.Popen) -> DevTools:
    """DevTools on the browser's page, with the Runtime, Log and Page domains on."""
    browser_ws = _devtools_url(proc, time.monotonic() + 30)
    port = browser_ws.split("://", 1)[1].split("/", 1)[0]
    with urllib.request.urlopen(f"http://{port}/json/list", timeout=10) as response:
        targets = json.load(response)
    page = next(t for t in targets if t["type"] == "page")
    dt = DevTools(page["webSocketDebuggerUrl"])
    for domain in ("Runtime", "Log", "Page"):
        dt.call(f"{domain}.enable")
    return dt


@contextlib.contextmanager
def _live_in_chromium(tmp_path: Path, frames: int, *chromium_args: str):
    """A live server on a clip of ``frames`` frames and a headless Chromium: ``(server, devtools)``."""
    clip = tmp_path / "clip.mp4"
    _clip(clip, frames=frames)
    live = LiveEnhancer(str(clip), method=STRETCH, loop=True)
    server = serve_live(live, "127.0.0.1", 0)
    proc = _chromium(tmp_path, *chromium_args)
    dt = None
    try:
        dt = _page_devtools(proc)
        yield server, dt
    finally:
        if dt is not None:
            dt.close()
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
        proc.stderr.close()
        server.close()
        live.stop()


def test_live_page_refuses_a_rebound_name(tmp_path):
    """A page that rebinds its own name to 127.0.0.1 (DNS rebinding) gets 403, not the feed."""
    with _live_in_chromium(tmp_path, 15, "--host-resolver-rules=MAP rebind.test 127.0.0.1") as (server, dt):
        port = server.server_address[1]
        dt.call("Page.navigate", url=f"http://rebind.test:{port}/")
        text = ""
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and "forbidden" not in text:
            dt.pump(0.3)
            text = dt.evaluate("document.body ? document.body.innerText : ''") or ""
        assert "forbidden: Host 'rebind.test:" in text
        assert dt.evaluate("document.images.length") == 0  # no view was served
        dt.call("Page.navigate", url=server.url)  # the bound address still works in the same browser
        while time.monotonic() < deadline and not dt.evaluate("!!document.getElementById('enhanced')"):
            dt.pump(0.3)
        assert dt.evaluate("!!document.getElementById('enhanced')")


def test_live_page_shows_both_views_and_updating_figures(tmp_path):
    with _live_in_chromium(tmp_path, 45) as (server, dt):
        dt.call("Page.navigate", url=server.url)
        images_js = "JSON.stringify([...document.images].map(i => ({id: i.id, w: i.naturalWidth, h: i.naturalHeight})))"
        views = {}
        deadline = time.monotonic() + 30  # generous: CI machines are shared
        while time.monotonic() < deadline:
            views = {im["id"]: (im["w"], im["h"]) for im in json.loads(dt.evaluate(images_js) or "[]")}
            if views and all(w > 0 for w, _ in views.values()):
                break
            dt.pump(0.3)
        assert views == {"raw": (320, 240), "enhanced": (320, 240)}
        figure = "document.getElementById('{}').textContent".format
        while time.monotonic() < deadline and dt.evaluate(figure("latency_ms")) == "-":
            dt.pump(0.3)
        first = dt.evaluate(figure("frames"))
        second = first
        while time.monotonic() < deadline and second == first:
            dt.pump(0.5)
            second = dt.evaluate(figure("frames"))
        assert first != second, "the figures did not update"
        fps = float(dt.evaluate(figure("output_fps")))
        latency = float(dt.evaluate(figure("latency_ms")))
        assert fps > 1.0 and latency > 0.0
        assert dt.evaluate("document.getElementById('error').textContent") == ""
        shot = base64.b64decode(dt.call("Page.captureScreenshot", format="png")["data"])
        (tmp_path / "live_page.png").write_bytes(shot)
        if os.environ.get("CLEARWATER_SCREENSHOT"):
            Path(os.environ["CLEARWATER_SCREENSHOT"]).write_bytes(shot)
        png = cv2.imdecode(np.frombuffer(shot, np.uint8), cv2.IMREAD_COLOR)
        assert png is not None and png.shape[0] > 300 and png.std() > 10
        assert dt.errors() == []
