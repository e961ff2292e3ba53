"""enhance_video: the whole file pipeline on small clips made here."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest

from clearwater.io.video import VideoError, probe
from clearwater.stream.transcode import enhance_video


def make_clip(path: Path, *, frames: int = 20, size=(64, 48), rate: int = 10, audio: bool = True) -> None:
    """A small clip with a brightness that jitters frame to frame, written with plain PyAV."""
    w, h = size
    rng = np.random.default_rng(1)
    with av.open(str(path), "w") as out:
        vs = out.add_stream("libx264", rate=rate)
        vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
        vs.codec_context.options = {"crf": "10", "preset": "ultrafast"}
        a = out.add_stream("aac", rate=16000) if audio else None
        yy, xx = np.mgrid[0:h, 0:w]
        for i in range(frames):
            level = 50 + int(rng.integers(-6, 6))
            rgb = np.stack([xx + level, yy + level, (xx + yy) // 2 + level], axis=2).clip(0, 255).astype(np.uint8)
            f = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            f.pts = i
            f.time_base = Fraction(1, rate)
            out.mux(vs.encode(f))
        out.mux(vs.encode(None))
        if a is not None:
            n = 16000 * frames // rate
            samples = (0.2 * np.sin(np.arange(n) * 0.05)).astype(np.float32)[None]
            for s in range(0, n, 1024):
                af = av.AudioFrame.from_ndarray(
                    np.ascontiguousarray(samples[:, s : s + 1024]), format="flt", layout="mono"
                )
                af.sample_rate, af.pts = 16000, s
                out.mux(a.encode(af))
            out.mux(a.encode(None))


def test_enhance_video_writes_every_frame_with_audio(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_clip(src)
    seen = []
    result = enhance_video(src, dst, method="identity", progress=lambda d, t: seen.append((d, t)))
    assert result.frames == 20 and result.audio == "copied"
    np.testing.assert_allclose(result.duration, 2.0, atol=1e-9)
    assert seen[-1] == (20, 20)
    info = probe(dst)
    assert (info.width, info.height, info.frames, info.fps, info.audio) == (64, 48, 20, 10, "aac")
    np.testing.assert_allclose(result.flicker, 0.0, atol=0.05)  # identity: the fit is out = in


def test_side_by_side_doubles_the_width(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "sbs.mkv"
    make_clip(src, audio=False)
    result = enhance_video(src, dst, method="identity", side_by_side=True)
    assert result.audio == "none"
    assert (probe(dst).width, probe(dst).height) == (128, 48)


def test_existing_output_is_refused_before_any_work(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_clip(src, audio=False)
    dst.write_bytes(b"old")
    with pytest.raises(FileExistsError, match="--overwrite"):
        enhance_video(src, dst, method="identity")
    assert dst.read_bytes() == b"old"
    enhance_video(src, dst, method="identity", overwrite=True)
    assert probe(dst).frames == 20


def test_broken_input_leaves_no_output(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_clip(src, frames=40, size=(160, 120), audio=False)
    with av.open(str(src)) as i, av.open(str(tmp_path / "fs.mp4"), "w", options={"movflags": "faststart"}) as o:
        s = o.add_stream_from_template(i.streams.video[0])
        for p in i.demux(video=0):
            if p.dts is not None:
                p.stream = s
                o.mux(p)
    raw = (tmp_path / "fs.mp4").read_bytes()
    src.write_bytes(raw[: len(raw) * 2 // 3])
    (tmp_path / "fs.mp4").unlink()
    with pytest.raises(VideoError, match="truncated or corrupt"):
        enhance_video(src, dst, method="identity")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mp4"]


def test_unknown_parameter_fails_before_output_is_created(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_clip(src, audio=False)
    with pytest.raises(ValueError, match="no parameter"):
        enhance_video(src, dst, method="identity", params={"strength": 2})
    with pytest.raises(VideoError, match="replace the input"):
        enhance_video(src, src, method="identity", overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mp4"]
