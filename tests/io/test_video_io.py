"""Video reading and writing with PyAV: timestamps, frame rate and audio kept; atomic output."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest

from clearwater.io.video import VideoError, VideoFrame, VideoReader, VideoWriter, probe


def make_video(
    path: Path, *, frames: int = 24, size=(64, 48), rate: int = 15, audio: bool = True, pts=None
) -> list[np.ndarray]:
    """Write a small test clip with plain PyAV (independent of the code under test)."""
    w, h = size
    out = av.open(str(path), "w")
    vs = out.add_stream("libx264", rate=rate)
    vs.width, vs.height, vs.pix_fmt = w, h, "yuv420p"
    vs.codec_context.time_base = Fraction(1, rate * 10)
    vs.codec_context.options = {"crf": "0", "preset": "ultrafast"}
    as_ = out.add_stream("aac", rate=22050) if audio else None
    if as_ is not None:
        as_.layout = "mono"
    yy, xx = np.mgrid[0:h, 0:w]
    images = []
    for i in range(frames):
        rgb = np.stack([(xx * 4 + i * 5) % 256, (yy * 5 + 40) % 256, np.full_like(xx, 60 + i * 3)], axis=2).astype(
            np.uint8
        )
        images.append(rgb)
        frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
        frame.pts = pts[i] if pts is not None else i * 10
        frame.time_base = Fraction(1, rate * 10)
        out.mux(vs.encode(frame))
    out.mux(vs.encode(None))
    if as_ is not None:
        n = int(22050 * frames / rate)
        t = np.arange(n) / 22050
        samples = (0.3 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)[None, :]
        for start in range(0, n, 1024):
            af = av.AudioFrame.from_ndarray(
                np.ascontiguousarray(samples[:, start : start + 1024]), format="flt", layout="mono"
            )
            af.sample_rate = 22050
            af.pts = start
            out.mux(as_.encode(af))
        out.mux(as_.encode(None))
    out.close()
    return images


def _timestamps(path: Path) -> tuple[list[float], Fraction, int, str | None]:
    with av.open(str(path)) as c:
        vs = c.streams.video[0]
        times = [float(f.pts * f.time_base) for f in c.decode(video=0)]
        audio = c.streams.audio[0].codec_context.name if c.streams.audio else None
        rate = vs.average_rate
    with av.open(str(path)) as c:
        packets = sum(1 for p in c.demux(audio=0) if p.size) if audio else 0
    return times, rate, packets, audio


def _copy(src: Path, dst: Path, **kw) -> VideoReader:
    with VideoReader(src) as reader:
        info = reader.info
        with VideoWriter(
            dst,
            width=info.width,
            height=info.height,
            fps=info.fps,
            time_base=info.time_base,
            audio_template=reader.audio_stream,
            **kw,
        ) as writer:
            for item in reader:
                if isinstance(item, VideoFrame):
                    writer.write(item.rgb, item.pts)
                else:
                    writer.write_audio(item)
    return reader


def test_reader_yields_rgb_frames_with_timestamps(tmp_path):
    src = tmp_path / "in.mp4"
    images = make_video(src)
    with VideoReader(src, audio=False) as reader:
        frames = list(reader)
    assert reader.info.width == 64 and reader.info.height == 48 and reader.info.frames == 24
    assert reader.info.fps == 15
    assert all(isinstance(f, VideoFrame) and f.rgb.shape == (48, 64, 3) and f.rgb.dtype == np.uint8 for f in frames)
    np.testing.assert_allclose([f.time for f in frames], np.arange(24) / 15, atol=1e-9)
    # lossless H.264 in 4:2:0: the luma survives, chroma is subsampled
    err = np.abs(frames[5].rgb.astype(int) - images[5].astype(int)).mean()
    assert err < 4.0


def test_copy_keeps_timestamps_rate_and_audio_packets(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_video(src)
    _copy(src, dst)
    t_in, rate_in, packets_in, audio_in = _timestamps(src)
    t_out, rate_out, packets_out, audio_out = _timestamps(dst)
    assert rate_out == rate_in
    np.testing.assert_allclose(t_out, t_in, atol=1e-9)
    assert audio_out == audio_in == "aac"
    assert packets_out == packets_in > 0


def test_variable_frame_rate_timestamps_are_kept(tmp_path):
    src, dst = tmp_path / "vfr.mkv", tmp_path / "out.mkv"
    pts = [0, 10, 30, 35, 60, 100, 110, 150]
    make_video(src, frames=len(pts), pts=pts, audio=False)
    _copy(src, dst)
    t_out, *_ = _timestamps(dst)
    np.testing.assert_allclose(t_out, np.array(pts) / 150, atol=1e-3)


def test_webm_reencodes_aac_audio_to_opus(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.webm"
    make_video(src)
    with VideoReader(src) as reader:
        info = reader.info
        with VideoWriter(
            dst,
            width=info.width,
            height=info.height,
            fps=info.fps,
            time_base=info.time_base,
            codec="libvpx-vp9",
            audio_template=reader.audio_stream,
        ) as writer:
            assert writer.reencodes_audio
            for item in reader:
                writer.write(item.rgb, item.pts) if isinstance(item, VideoFrame) else writer.write_audio(item)
    times, _, packets, audio = _timestamps(dst)
    assert audio == "opus" and packets > 0
    assert len(times) == 24


def test_refuses_to_overwrite_unless_asked(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_video(src, audio=False)
    dst.write_bytes(b"keep me")
    with pytest.raises(FileExistsError, match="out.mp4"):
        _copy(src, dst)
    assert dst.read_bytes() == b"keep me"
    _copy(src, dst, overwrite=True)
    assert probe(dst).frames == 24


def test_failure_leaves_neither_final_nor_temporary_file(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_video(src, audio=False)
    with pytest.raises(RuntimeError, match="boom"):
        with VideoReader(src) as reader:
            info = reader.info
            with VideoWriter(
                dst, width=info.width, height=info.height, fps=info.fps, time_base=info.time_base
            ) as writer:
                for i, item in enumerate(reader):
                    writer.write(item.rgb, item.pts)
                    if i == 10:
                        raise RuntimeError("boom")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mp4"]


def test_output_appears_only_when_closed(tmp_path):
    src, dst = tmp_path / "in.mp4", tmp_path / "out.mp4"
    make_video(src, audio=False)
    with VideoReader(src) as reader:
        info = reader.info
        writer = VideoWriter(dst, width=info.width, height=info.height, fps=info.fps, time_base=info.time_base)
        for item in reader:
            writer.write(item.rgb, item.pts)
        assert not dst.exists()
        writer.close()
    assert dst.exists() and probe(dst).frames == 24


@pytest.mark.parametrize("content", [b"", b"this is not a video\n" * 50])
def test_unreadable_input_raises_video_error_naming_the_file(tmp_path, content):
    bad = tmp_path / "bad.mp4"
    bad.write_bytes(content)
    with pytest.raises(VideoError, match="bad.mp4"):
        VideoReader(bad)
    with pytest.raises(VideoError, match="no such file"):
        probe(tmp_path / "missing.mp4")


def _faststart(src: Path, dst: Path) -> None:
    """Remux with the frame index at the front, so a cut file still opens."""
    with av.open(str(src)) as i, av.open(str(dst), "w", options={"movflags": "faststart"}) as o:
        s = o.add_stream_from_template(i.streams.video[0])
        for p in i.demux(video=0):
            if p.dts is not None:
                p.stream = s
                o.mux(p)


@pytest.mark.parametrize("index_first", [False, True])
def test_truncated_input_raises_video_error(tmp_path, index_first):
    src = tmp_path / "whole.mp4"
    make_video(src, frames=60, audio=False, size=(160, 120))
    if index_first:
        _faststart(src, tmp_path / "fs.mp4")
        src = tmp_path / "fs.mp4"
    raw = src.read_bytes()
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(VideoError, match="cut.mp4"):
        with VideoReader(cut) as reader:
            list(reader)


def test_writer_validates_codec_crf_and_frames(tmp_path):
    common = dict(width=64, height=48, fps=Fraction(15), time_base=Fraction(1, 150))
    with pytest.raises(VideoError, match="no such encoder"):
        VideoWriter(tmp_path / "a.mp4", codec="nope264", **common)
    with pytest.raises(VideoError, match="has no crf"):
        VideoWriter(tmp_path / "a.mp4", codec="mpeg4", crf=10, **common)
    with pytest.raises(VideoError, match="'aac': not a video encoder"):
        VideoWriter(tmp_path / "a.mp4", codec="aac", **common)
    with pytest.raises(VideoError, match="out of range"):
        VideoWriter(tmp_path / "a.mp4", crf=99, **common)
    with pytest.raises(VideoError, match="not an x264/x265 preset"):
        VideoWriter(tmp_path / "a.mp4", preset="warp", **common)
    with pytest.raises(VideoError, match="unknown container"):
        VideoWriter(tmp_path / "a.notaformat", **common)
    w = VideoWriter(tmp_path / "a.mp4", **common)
    with pytest.raises(ValueError, match="opened for 64x48"):
        w.write(np.zeros((10, 10, 3), np.uint8), 0)
    w.abort()
    assert list(tmp_path.iterdir()) == []


def test_written_video_gets_normal_file_permissions(tmp_path):
    import os
    import stat
    from fractions import Fraction

    import numpy as np

    from clearwater.io.video import VideoWriter

    out = tmp_path / "perm.mp4"
    old = os.umask(0o022)
    try:
        with VideoWriter(out, width=64, height=48, fps=Fraction(10), time_base=Fraction(1, 10)) as w:
            for k in range(3):
                w.write(np.full((48, 64, 3), 40 * k, np.uint8), k)
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644
