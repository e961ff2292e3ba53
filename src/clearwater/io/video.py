"""Reading and writing video files with PyAV (FFmpeg): the only place that knows codecs.

:class:`VideoReader` demuxes and decodes in a background thread and hands out RGB
uint8 frames with their timestamps (``pts`` in the stream's ``time_base``) and the
audio packets, in file order. :class:`VideoWriter` encodes and muxes in another
thread, keeps the given timestamps, copies the audio packets unchanged (or re-encodes
them when the output container cannot hold the codec), and writes to a hidden
temporary file in the destination folder that is renamed onto the final name only
when everything succeeded: a failed run never leaves a playable partial file under
the name asked for. PyAV releases the GIL inside codec calls, so the two threads and
the caller's thread share the cores.
"""

from __future__ import annotations

import os
import queue
import tempfile
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

if TYPE_CHECKING:  # PyAV is imported on use (start-up time)
    import av

__all__ = ["VideoError", "VideoInfo", "VideoFrame", "VideoReader", "VideoWriter", "probe", "DEFAULT_CODEC"]

#: The default encoder: H.264 by libx264, playable everywhere.
DEFAULT_CODEC = "libx264"
#: Constant-rate-factor defaults per encoder (x264/x265 docs: 0 lossless .. 51; 18-23 is visually good).
_CRF_DEFAULT = {"libx264": 20, "libx265": 22, "libvpx": 31, "libvpx-vp9": 31, "libaom-av1": 30}
_CRF_RANGE = {"libx264": (0, 51), "libx265": (0, 51), "libvpx": (4, 63), "libvpx-vp9": (0, 63), "libaom-av1": (0, 63)}
_PRESET_CODECS = {"libx264", "libx265"}
#: x264/x265 speed presets, fastest first (x264 --fullhelp).
PRESETS = ("ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow", "placebo")

#: Audio codecs each output container can hold as they are (others are re-encoded).
_AUDIO_REMUX = {
    "mp4": {"aac", "mp3", "alac", "opus", "flac", "ac3", "eac3"},
    "mov": {"aac", "mp3", "alac", "pcm_s16le", "pcm_s24le", "ac3", "eac3", "opus", "flac"},
    "matroska": None,  # anything
    "webm": {"opus", "vorbis"},
    "avi": {"mp3", "ac3", "pcm_s16le", "aac"},
}
#: The audio encoder used when the input's audio cannot be copied into the container.
_AUDIO_REENCODE = {"webm": "libopus", "avi": "libmp3lame"}
_QUEUE = 8
_END = object()


class VideoError(ValueError):
    """A video file that cannot be read or written, with the path and the reason."""


@dataclass(frozen=True)
class VideoInfo:
    """What a video file's first video stream declares."""

    path: Path
    width: int
    height: int
    fps: Fraction
    time_base: Fraction
    frames: int
    duration: float
    codec: str
    audio: str | None


@dataclass
class VideoFrame:
    """One decoded frame: RGB uint8 ``(H, W, 3)``, ``pts`` in ``time_base``, ``time`` in seconds."""

    rgb: np.ndarray
    pts: int
    time: float


def _open_input(path: Path):
    import av

    if not path.exists():
        raise VideoError(f"{path}: no such file")
    if path.is_dir():
        raise VideoError(f"{path}: is a folder, not a video file")
    try:
        container = av.open(str(path), "r")
    except av.FFmpegError as exc:
        raise VideoError(f"{path}: not a readable video ({exc.strerror or exc})") from None
    if not container.streams.video:
        container.close()
        raise VideoError(f"{path}: holds no video stream")
    return container


def _info(path: Path, container) -> VideoInfo:
    vs = container.streams.video[0]
    rate = vs.average_rate or vs.guessed_rate or Fraction(30, 1)
    tb = vs.time_base or Fraction(1, 90000)
    if vs.duration is not None:
        duration = float(vs.duration * tb)
    elif container.duration is not None:
        duration = container.duration / 1_000_000
    else:
        duration = 0.0
    audio = container.streams.audio[0].codec_context.name if container.streams.audio else None
    return VideoInfo(
        path=path,
        width=vs.codec_context.width,
        height=vs.codec_context.height,
        fps=Fraction(rate),
        time_base=Fraction(tb),
        frames=int(vs.frames or 0),
        duration=duration,
        codec=vs.codec_context.name,
        audio=audio,
    )


def probe(path) -> VideoInfo:
    """Read a video file's header: size, frame rate, time base, frame count, audio codec."""
    path = Path(path)
    container = _open_input(path)
    try:
        return _info(path, container)
    finally:
        container.close()


class VideoReader:
    """Iterate over a video file's frames (and audio packets), decoded in a background thread.

    Iterating yields :class:`VideoFrame` objects and, when ``audio`` is true, the
    input's audio packets (``av.Packet``) in file order, for :meth:`VideoWriter.write_audio`.

    Parameters
    ----------
    path : path-like
        The video file.
    audio : bool
        Also yield the first audio stream's packets.
    check_complete : bool
        Raise :class:`VideoError` at the end if fewer frames decoded than the
        container declares (a truncated or corrupt file).
    """

    def __init__(self, path, *, audio: bool = True, check_complete: bool = True) -> None:
        self.path = Path(path)
        self._container = _open_input(self.path)
        self.info = _info(self.path, self._container)
        self._vstream = self._container.streams.video[0]
        self._vstream.thread_type = "AUTO"
        self._astream = self._container.streams.audio[0] if (audio and self._container.streams.audio) else None
        self.audio_stream = self._astream
        self.check_complete = check_complete
        self.decoded = 0
        self._queue: queue.Queue = queue.Queue(maxsize=_QUEUE)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def _put(self, item) -> bool:
        while not self._stop.is_set():
            try:
                self._queue.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def _run(self) -> None:
        import av

        streams = [self._vstream] + ([self._astream] if self._astream is not None else [])
        tb = self.info.time_base
        last_pts = -1
        try:
            for packet in self._container.demux(*streams):
                if self._stop.is_set():
                    return
                if packet.stream is self._astream:
                    if packet.dts is not None and not self._put(packet):
                        return
                    continue
                for frame in packet.decode():
                    pts = frame.pts if frame.pts is not None else last_pts + 1
                    last_pts = pts
                    item = VideoFrame(frame.to_ndarray(format="rgb24"), int(pts), float(pts * tb))
                    self.decoded += 1
                    if not self._put(item):
                        return
            declared = self.info.frames
            if self.check_complete and declared and self.decoded < declared - 1:
                raise VideoError(
                    f"{self.path}: decoding ended after {self.decoded} of {declared} frames (truncated or corrupt file)"
                )
            if self.decoded == 0:
                raise VideoError(f"{self.path}: no frame could be decoded")
        except VideoError as exc:
            self._put(exc)
        except (av.FFmpegError, ValueError, OSError) as exc:
            self._put(VideoError(f"{self.path}: decoding failed after {self.decoded} frames ({exc})"))
        finally:
            self._put(_END)

    def __iter__(self) -> Iterator[Any]:
        if self._thread is not None:
            raise RuntimeError(f"{self.path}: a VideoReader can be iterated once")
        self._thread = threading.Thread(target=self._run, name="clearwater-decode", daemon=True)
        self._thread.start()
        while True:
            item = self._queue.get()
            if item is _END:
                return
            if isinstance(item, BaseException):
                raise item
            yield item

    def close(self) -> None:
        """Stop the decoding thread and close the file."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self._container.close()

    def __enter__(self) -> VideoReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _container_kind(format_name: str) -> str:
    names = format_name.split(",")
    for kind in ("mp4", "mov", "webm", "matroska", "avi"):
        if kind in names:
            return kind
    return names[0]


class VideoWriter:
    """Encode RGB uint8 frames into a video file, atomically, in a background thread.

    Parameters
    ----------
    path : path-like
        Destination; its suffix picks the container (``.mp4``, ``.mkv``, ``.webm``...).
    width, height : int
        Frame size (even numbers for 4:2:0 codecs).
    fps : Fraction
        Nominal frame rate (written to the header).
    time_base : Fraction
        Unit of the ``pts`` given to :meth:`write` (the input's, to keep its timestamps).
    codec : str
        An FFmpeg encoder name (``libx264``, ``libx265``, ``libvpx-vp9``, ``mpeg4``...).
    crf : int or None
        Constant rate factor for encoders that have one; None picks the encoder's default here.
    preset : str
        x264/x265 speed preset.
    audio_template : av stream or None
        The input's audio stream: its packets given to :meth:`write_audio` are copied
        (or re-encoded when the container cannot hold that codec).
    overwrite : bool
        Replace an existing file at ``path``; otherwise :class:`FileExistsError`.
    """

    def __init__(
        self,
        path,
        *,
        width: int,
        height: int,
        fps: Fraction,
        time_base: Fraction,
        codec: str = DEFAULT_CODEC,
        crf: int | None = None,
        preset: str = "ultrafast",
        audio_template=None,
        overwrite: bool = False,
    ) -> None:
        import av

        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise FileExistsError(f"{self.path}: already exists (pass overwrite=True / --overwrite to replace it)")
        if self.path.is_dir():
            raise VideoError(f"{self.path}: is a folder")
        try:
            encoder = av.codec.Codec(codec, "w")
        except (av.FFmpegError, ValueError):
            raise VideoError(f"codec {codec!r}: no such encoder in this FFmpeg build") from None
        if encoder.type != "video":
            raise VideoError(f"codec {codec!r}: not a video encoder (it encodes {encoder.type})")
        options: dict[str, str] = {}
        if codec in _CRF_DEFAULT:
            value = _CRF_DEFAULT[codec] if crf is None else int(crf)
            lo, hi = _CRF_RANGE[codec]
            if not lo <= value <= hi:
                raise VideoError(f"crf {value} is out of range for {codec} (valid: {lo}..{hi})")
            options["crf"] = str(value)
            if codec.startswith("libvpx"):
                options["b"] = "0"
        elif crf is not None:
            raise VideoError(f"codec {codec!r} has no crf; valid codecs for --crf: {', '.join(sorted(_CRF_DEFAULT))}")
        if codec in _PRESET_CODECS:
            if preset not in PRESETS:
                raise VideoError(f"preset {preset!r} is not an x264/x265 preset; valid: {', '.join(PRESETS)}")
            options["preset"] = preset
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp: Path | None = None
        try:
            fd, tmp = tempfile.mkstemp(
                dir=self.path.parent, prefix=f".{self.path.stem}.", suffix=f".partial{self.path.suffix}"
            )
            self._tmp = Path(tmp)
            from .image import replacement_mode

            os.fchmod(fd, replacement_mode(self.path))  # mkstemp makes 0600; outputs are shared files
            os.close(fd)
            self._container = av.open(str(self._tmp), "w", format=self._guess_format(av))
            vs = self._container.add_stream(codec, rate=fps)
            if not isinstance(vs, av.VideoStream):  # not reached: the codec was checked above
                raise VideoError(f"codec {codec!r}: not a video encoder")
            vs.width = int(width)
            vs.height = int(height)
            formats = [f.name for f in (av.codec.Codec(codec, "w").video_formats or [])]
            vs.pix_fmt = "yuv420p" if (not formats or "yuv420p" in formats) else formats[0]
            vs.codec_context.time_base = time_base
            vs.time_base = time_base
            vs.codec_context.options = options
            vs.thread_type = "AUTO"
            self._vstream = vs
            self._time_base = time_base
            self._astream: av.AudioStream | None = None
            self._adecoder: av.AudioCodecContext | None = None
            if audio_template is not None:
                self._add_audio(av, audio_template)
            self.frames = 0
            self._aborting = False
            self._closed = False
            self._queue: queue.Queue = queue.Queue(maxsize=_QUEUE)
            self._error: BaseException | None = None
            self._thread = threading.Thread(target=self._run, name="clearwater-encode", daemon=True)
            self._thread.start()
        except (av.FFmpegError, ValueError) as exc:
            self._discard()
            if isinstance(exc, VideoError):
                raise
            raise VideoError(f"{self.path}: cannot create ({exc})") from None
        except BaseException:
            self._discard()
            raise

    def _guess_format(self, av) -> str | None:
        suffix = self.path.suffix.lower().lstrip(".")
        aliases = {"mkv": "matroska", "m4v": "mp4", "ts": "mpegts", "qt": "mov"}
        name = aliases.get(suffix, suffix)
        if not name:
            raise VideoError(f"{self.path}: no file suffix to choose a container from (e.g. .mp4, .mkv)")
        try:
            av.format.ContainerFormat(name, "w")
        except (ValueError, av.FFmpegError):
            raise VideoError(f"{self.path}: unknown container {suffix!r} (try .mp4, .mkv, .mov, .webm)") from None
        return name

    @staticmethod
    def _audio_stream(stream: Any) -> av.AudioStream:
        import av

        if not isinstance(stream, av.AudioStream):  # not reached: made from an audio codec
            raise VideoError(f"expected an audio stream, got {type(stream).__name__}")
        return stream

    def _add_audio(self, av, template) -> None:
        kind = _container_kind(self._container.format.name)
        allowed = _AUDIO_REMUX.get(kind, set())
        name = template.codec_context.name
        if allowed is None or name in allowed:
            self._astream = self._audio_stream(self._container.add_stream_from_template(template))
            return
        encoder = _AUDIO_REENCODE.get(kind, "aac")
        rate = template.codec_context.sample_rate
        rates = sorted(av.codec.Codec(encoder, "w").audio_rates or [])
        if rates and rate not in rates:  # e.g. Opus takes 8, 12, 16, 24 or 48 kHz
            rate = next((r for r in rates if r >= rate), rates[-1])
        astream = self._audio_stream(self._container.add_stream(encoder, rate=rate))
        astream.layout = template.codec_context.layout
        self._astream = astream
        adecoder = av.codec.CodecContext.create(template.codec_context.name, "r")
        if not isinstance(adecoder, av.AudioCodecContext):
            raise VideoError(f"{template.codec_context.name!r}: not an audio decoder")
        self._adecoder = adecoder
        if template.codec_context.extradata:
            self._adecoder.extradata = template.codec_context.extradata
        self._adecoder.sample_rate = template.codec_context.sample_rate
        self._adecoder.layout = template.codec_context.layout

    @property
    def reencodes_audio(self) -> bool:
        """True when the audio is decoded and encoded again (the container cannot hold it as it is)."""
        return self._adecoder is not None

    def _run(self) -> None:
        import av

        try:
            while True:
                item = self._queue.get()
                if self._aborting:
                    return
                if item is _END:
                    break
                kind, payload, pts = item
                if kind == "video":
                    if self._vstream.pix_fmt == "yuv420p":
                        # OpenCV's BT.601 I420 conversion matches swscale's default here
                        # (mean 0.06 levels apart) at a quarter of the time.
                        frame = av.VideoFrame.from_ndarray(
                            cv2.cvtColor(payload, cv2.COLOR_RGB2YUV_I420), format="yuv420p"
                        )
                    else:
                        frame = av.VideoFrame.from_ndarray(payload, format="rgb24")
                    frame.pts = pts
                    frame.time_base = self._time_base
                    self._container.mux(self._vstream.encode(frame))
                elif self._adecoder is None or self._astream is None:  # remuxed (a decoder comes with a stream)
                    payload.stream = self._astream
                    self._container.mux(payload)
                else:
                    for aframe in self._adecoder.decode(payload):
                        aframe.pts = None
                        self._container.mux(self._astream.encode(aframe))
            self._container.mux(self._vstream.encode(None))
            if self._adecoder is not None and self._astream is not None:
                self._container.mux(self._astream.encode(None))
        except BaseException as exc:  # reported to the caller's thread
            self._error = exc
            while True:  # drain so the producer never blocks
                try:
                    if self._queue.get(timeout=0.5) is _END:
                        break
                except queue.Empty:
                    break

    def _send(self, item) -> None:
        while True:
            if self._error is not None:
                raise VideoError(f"{self.path}: encoding failed ({self._error})") from self._error
            if not self._thread.is_alive():
                raise VideoError(f"{self.path}: the encoder stopped")
            try:
                self._queue.put(item, timeout=0.2)
                return
            except queue.Full:
                continue

    def write(self, rgb: np.ndarray, pts: int) -> None:
        """Queue one RGB uint8 frame with its ``pts`` (in ``time_base``) for encoding.

        The array must not be modified afterwards (it is encoded in another thread).
        """
        if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
            raise ValueError(f"frame must be RGB uint8 (H, W, 3), got {rgb.dtype} {rgb.shape}")
        if rgb.shape[:2] != (self._vstream.height, self._vstream.width):
            raise ValueError(
                f"frame is {rgb.shape[1]}x{rgb.shape[0]}, the writer was opened for "
                f"{self._vstream.width}x{self._vstream.height}"
            )
        self._send(("video", np.ascontiguousarray(rgb), int(pts)))
        self.frames += 1

    def write_audio(self, packet) -> None:
        """Queue one audio packet of ``audio_template`` (ignored when the writer has no audio)."""
        if self._astream is not None:
            self._send(("audio", packet, None))

    def close(self) -> Path:
        """Flush the encoder, close the file and rename it onto the final name."""
        if self._closed:
            return self.path
        self._closed = True
        try:
            self._send(_END)
            self._thread.join()
            if self._error is not None:
                raise VideoError(f"{self.path}: encoding failed ({self._error})") from self._error
            if self.frames == 0:
                raise VideoError(f"{self.path}: no frame was written")
            self._container.close()
        except BaseException:
            self._discard()
            raise
        if self._tmp is None:  # not reached: __init__ made it
            raise VideoError(f"{self.path}: the writer has no temporary file")
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Stop and remove the temporary file; the final name is left untouched."""
        if self._closed:
            return
        self._closed = True
        self._aborting = True
        while True:
            try:
                self._queue.get_nowait()
            except queue.Empty:
                break
        self._queue.put(_END)
        self._thread.join(timeout=10)
        self._discard()

    def _discard(self) -> None:
        thread = getattr(self, "_thread", None)
        if thread is not None and thread.is_alive():  # interrupted right after it started
            self._aborting = True
            try:
                self._queue.put_nowait(_END)
            except queue.Full:
                pass
            thread.join(timeout=10)
        container = getattr(self, "_container", None)
        if container is not None:
            try:
                container.close()
            except Exception:  # closing a half-written file may fail; it is removed anyway
                pass
        if self._tmp is not None:
            self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
