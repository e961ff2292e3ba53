"""`clearwater video` and `clearwater live` run once on small clips made here."""

from __future__ import annotations

import json
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from fractions import Fraction
from pathlib import Path

import av
import numpy as np
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io.video import probe

runner = CliRunner()


def _text(result) -> str:
    """The output with rich's line wrapping undone."""
    return " ".join(result.output.split())


def _clip(path: Path, frames: int = 12, rate: int = 12, size=(64, 48), audio: bool = True) -> None:
    w, h = size
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=rate)
        vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
        vs.codec_context.options = {"preset": "ultrafast"}
        a = out.add_stream("aac", rate=16000) if audio else None
        for i in range(frames):
            rgb = np.full((h, w, 3), (30 + 7 * i, 90, 120), np.uint8)
            f = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            f.pts, f.time_base = i, Fraction(1, rate)
            out.mux(vs.encode(f))
        out.mux(vs.encode(None))
        if a is not None:
            n = 16000 * frames // rate
            samples = np.zeros((1, n), np.float32)
            for s in range(0, n, 1024):
                af = av.AudioFrame.from_ndarray(
                    np.ascontiguousarray(samples[:, s : s + 1024]), format="flt", layout="mono"
                )
                af.sample_rate, af.pts = 16000, s
                out.mux(a.encode(af))
            out.mux(a.encode(None))


def test_video_command_writes_output_and_prints_flicker(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    _clip(src)
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity", "--crf", "18"])
    assert result.exit_code == 0, result.output
    assert re.search(r"flicker: 0\.00\d levels", _text(result))  # identity: a fixed map
    assert "audio copied" in _text(result) and "12 frames" in _text(result)
    info = probe(dst)
    assert (info.frames, info.fps, info.audio) == (12, 12, "aac")


def test_video_command_side_by_side_and_no_smoothing(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mkv"
    _clip(src, audio=False)
    result = runner.invoke(
        app, ["video", str(src), "-o", str(dst), "--method", "identity", "--side-by-side", "--no-smoothing"]
    )
    assert result.exit_code == 0, result.output
    assert "smoothing off" in _text(result)
    assert probe(dst).width == 128


def test_video_command_refuses_to_overwrite(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    _clip(src, audio=False)
    dst.write_bytes(b"old")
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity"])
    assert result.exit_code == 2
    assert "--overwrite" in _text(result)
    assert dst.read_bytes() == b"old"
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity", "--overwrite"])
    assert result.exit_code == 0, result.output
    assert probe(dst).frames == 12


def test_video_command_reports_broken_input_and_leaves_nothing(tmp_path):
    src, dst = tmp_path / "broken.mp4", tmp_path / "out.mp4"
    src.write_bytes(b"\x00\x00\x00\x18ftypmp42" + b"garbage" * 100)
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity"])
    assert result.exit_code == 2
    assert "broken.mp4" in _text(result) and "error" in _text(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.mp4"]


def test_video_command_rejects_unknown_method_parameter_and_codec(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    _clip(src, audio=False)
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "no-such"])
    assert result.exit_code == 2 and "unknown method" in _text(result)
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity", "--set", "gain=2"])
    assert result.exit_code == 2 and "no parameter 'gain'" in _text(result)
    result = runner.invoke(app, ["video", str(src), "-o", str(dst), "--method", "identity", "--codec", "nope264"])
    assert result.exit_code == 2 and "nope264" in _text(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mp4"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_live(src, port: int, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "clearwater",
            "live",
            "--source",
            str(src),
            "--serve",
            f"127.0.0.1:{port}",
            "--method",
            "identity",
            *args,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_live_command_serves_figures_until_the_file_ends(tmp_path):
    src = tmp_path / "in.mp4"
    _clip(src, frames=36, audio=False)
    port = _free_port()
    proc = _start_live(src, port, "--no-loop")
    try:
        stats = None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and stats is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/stats.json", timeout=2) as r:
                    stats = json.load(r)
            except OSError:
                time.sleep(0.2)
        assert stats is not None and stats["method"] == "identity"
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "frames in 36" in out
    assert f"127.0.0.1:{port}" in err


def test_live_command_allow_host_accepts_the_names_given_and_refuses_others(tmp_path):
    src = tmp_path / "in.mp4"
    _clip(src, frames=36, audio=False)
    port = _free_port()
    proc = _start_live(src, port, "--allow-host", "rov.local", "--allow-host", "10.1.2.3:8080", "--duration", "20")

    def status(host: str) -> int:
        req = urllib.request.Request(f"http://127.0.0.1:{port}/stats.json", headers={"Host": host})
        try:
            with urllib.request.urlopen(req, timeout=2) as r:
                return r.status
        except urllib.error.HTTPError as exc:
            return exc.code

    try:
        deadline = time.monotonic() + 30
        first = None
        while time.monotonic() < deadline and first is None:
            try:
                first = status(f"localhost:{port}")
            except OSError:
                time.sleep(0.2)
        assert first == 200
        assert status(f"rov.local:{port}") == 200 and status("10.1.2.3:8080") == 200
        assert status(f"evil.example:{port}") == 403 and status(f"10.1.2.3:{port}") == 403
    finally:
        proc.terminate()
        proc.communicate(timeout=30)
    result = runner.invoke(app, ["live", "--source", str(src), "--allow-host", "a/b", "--method", "identity"])
    assert result.exit_code == 2 and "--allow-host" in _text(result) and "a/b" in _text(result)


def test_live_command_names_a_bad_source(tmp_path):
    result = runner.invoke(app, ["live", "--source", str(tmp_path / "nothing.mp4"), "--method", "identity"])
    assert result.exit_code == 2 and "no such file" in _text(result)
    result = runner.invoke(app, ["live", "--source", "0", "--serve", "nope", "--method", "identity"])
    assert result.exit_code == 2 and "--serve" in _text(result)


def test_video_command_killed_midway_leaves_no_file(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    _clip(src, frames=400, rate=25, size=(320, 240), audio=False)
    proc = subprocess.Popen(
        [sys.executable, "-m", "clearwater", "video", str(src), "-o", str(dst), "--method", "identity"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not any(".partial" in p.name for p in tmp_path.iterdir()):
            if proc.poll() is not None:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "finished before it could be interrupted"
        proc.terminate()
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert "interrupted" in " ".join(err.split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mp4"]
