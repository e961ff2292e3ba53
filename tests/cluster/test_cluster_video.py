"""A video in segments on a real Dask cluster, joined: frames, timestamps and audio as a local run."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import av
import numpy as np
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.cluster.video import enhance_video_on_cluster
from clearwater.io.video import VideoFrame, VideoReader, probe
from clearwater.io.video_segments import keyframes
from clearwater.stream.transcode import enhance_video

RATE = 30


def _clip(path: Path, seconds: int, size=(160, 96)) -> None:
    """Light that drifts and jumps (a cut at 3.5 s), a keyframe a second, and a 440 Hz tone."""
    w, h = size
    rng = np.random.default_rng(3)
    texture = rng.integers(0, 60, (h, w, 3)).astype(np.int16)
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=RATE)
        vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
        vs.codec_context.options = {"preset": "ultrafast", "crf": "12"}
        vs.codec_context.gop_size = RATE
        a = out.add_stream("aac", rate=16000)
        for i in range(seconds * RATE):
            t = i / RATE
            tint = (
                np.array([40 + 25 * np.sin(t), 90 + 30 * np.sin(0.7 * t), 120]) if t < 3.5 else np.array([120, 60, 30])
            )
            rgb = np.clip(texture + tint + 20 * np.sin(t * 3), 0, 255).astype(np.uint8)
            f = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            f.pts, f.time_base = i, Fraction(1, RATE)
            out.mux(vs.encode(f))
        out.mux(vs.encode(None))
        n = 16000 * seconds
        tone = (0.3 * np.sin(2 * np.pi * 440 * np.arange(n) / 16000)).astype(np.float32)[None, :]
        for s in range(0, n - 1024 + 1, 1024):
            af = av.AudioFrame.from_ndarray(np.ascontiguousarray(tone[:, s : s + 1024]), format="flt", layout="mono")
            af.sample_rate, af.pts = 16000, s
            out.mux(a.encode(af))
        out.mux(a.encode(None))


def _contents(path: Path):
    frames, audio = [], []
    with VideoReader(path) as reader:
        for item in reader:
            (frames if isinstance(item, VideoFrame) else audio).append(item)
    return frames, [bytes(p) for p in audio]


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(255.0**2 / mse)


def test_segments_joined_across_boundaries_match_the_single_run(tmp_path, dask_client):
    src = tmp_path / "clip.mp4"
    _clip(src, seconds=8)
    assert len(keyframes(src)) == 8
    local = enhance_video(src, tmp_path / "local.mp4", method="clearwater", crf=0)
    joined = enhance_video_on_cluster(
        dask_client, src, tmp_path / "cluster.mp4", method="clearwater", crf=0, segment_seconds=2
    )
    assert (
        (joined.frames, joined.audio, joined.scene_cuts)
        == (local.frames, local.audio, local.scene_cuts)
        == (240, "copied", 1)
    )
    assert abs(joined.flicker - local.flicker) < 0.02 * local.flicker
    ours, theirs = _contents(tmp_path / "cluster.mp4"), _contents(tmp_path / "local.mp4")
    assert [f.pts for f in ours[0]] == [f.pts for f in theirs[0]]
    assert [f.time for f in ours[0]] == [f.time for f in theirs[0]]
    worst = min(_psnr(a.rgb, b.rgb) for a, b in zip(ours[0], theirs[0], strict=True))
    assert worst >= 40.0, f"a frame is {worst:.1f} dB from the single run"
    assert ours[1] == theirs[1] and len(ours[1]) > 100  # the audio packets, unchanged
    assert len(keyframes(tmp_path / "cluster.mp4")) >= 4  # four segments joined without re-encoding
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no parts or partial files left


def test_video_command_on_local_cluster_keeps_frames_and_audio(tmp_path):
    src, dst = tmp_path / "clip.mp4", tmp_path / "out.mp4"
    _clip(src, seconds=2)
    result = CliRunner().invoke(app, ["video", str(src), "-o", str(dst), "--scheduler", "local:2"])
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())
    assert "60 frames" in text and "audio copied" in text and "2 worker(s)" in text
    info = probe(dst)
    assert (info.frames, info.fps, info.audio) == (60, RATE, "aac")


def test_broken_video_fails_with_one_line_and_leaves_nothing(tmp_path, dask_client):
    src = tmp_path / "clip.mp4"
    _clip(src, seconds=4)
    data = src.read_bytes()
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(data[: len(data) // 2])
    result = CliRunner().invoke(app, ["video", str(cut), "-o", str(tmp_path / "out.mp4"), "--scheduler", "local:1"])
    assert result.exit_code == 2, result.output
    assert str(cut) in result.output
    assert not (tmp_path / "out.mp4").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
