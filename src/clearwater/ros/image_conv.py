"""``sensor_msgs/Image`` and ``sensor_msgs/CompressedImage`` <-> numpy, without cv_bridge.

One converter for the ROS 1 node (rospy messages, ``data`` is ``bytes``), the ROS 2
node (rclpy messages, ``data`` is an ``array.array``) and bags (rosbags messages,
``data`` is a uint8 ndarray): only the fields ``height``, ``width``, ``encoding``,
``is_bigendian``, ``step`` and ``data`` are read, through the buffer protocol.

Inside clearwater an image is RGB uint8 (see :mod:`clearwater._image`), so a frame is
decoded to RGB uint8 and the enhanced frame is encoded back in the input's encoding:

==================  ============================  =============================
input encoding      decoded as                    output encoding
==================  ============================  =============================
rgb8, bgr8          RGB                           same
rgba8, bgra8        RGB + alpha (kept)            same, alpha copied unchanged
mono8               RGB (gray replicated)         mono8 (BT.601 luma)
mono16              RGB, ``rint(v / 257)``        mono16 (``v8 * 257``)
rgb16, bgr16,       RGB, ``rint(v / 257)``        same, ``v8 * 257``
rgba16, bgra16
bayer_XXXX8/16      demosaiced (OpenCV bilinear)  rgb8 / rgb16
==================  ============================  =============================

The 16-bit reduction ``rint(v / 257)`` equals the library's ``to_uint8(v / 65535)``,
so a 16-bit frame is enhanced exactly as :func:`clearwater.enhance` would enhance
the same frame given as float 0..1; mono frames go through the same gray -> RGB ->
luma path as ``enhance`` on a 2-D image.

Encoding names and the Bayer naming follow ROS's ``sensor_msgs/image_encodings.h``.
OpenCV names a Bayer pattern by the second row's first two pixels, so ROS
``bayer_rggb8`` is OpenCV's ``BayerBG`` (the mapping cv_bridge uses).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from .._image import rgb_to_gray

__all__ = [
    "ENCODINGS",
    "MalformedImage",
    "DecodedImage",
    "EncodedImage",
    "decode_image",
    "encode_image",
    "decode_compressed",
    "encode_compressed",
]


class MalformedImage(ValueError):
    """An image message that cannot be converted (size, step, encoding or data).

    ``kind`` names the fault in a few words (``'short step'``, ``'wrong data size'``...),
    so that a node can throttle its warnings per kind.
    """

    def __init__(self, message: str, *, kind: str = "malformed") -> None:
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class _Layout:
    channels: int
    depth: int  # bytes per sample
    order: str  # 'rgb', 'bgr', 'rgba', 'bgra', 'mono' or 'bayer'
    bayer_code: int | None = None  # cv2 code to RGB


# ROS pattern name -> OpenCV Bayer code to RGB (OpenCV names the pattern one row down).
_BAYER_TO_RGB = {
    "rggb": cv2.COLOR_BayerBG2RGB,
    "bggr": cv2.COLOR_BayerRG2RGB,
    "gbrg": cv2.COLOR_BayerGR2RGB,
    "grbg": cv2.COLOR_BayerGB2RGB,
}

#: Every supported ``sensor_msgs/Image`` encoding and its memory layout.
ENCODINGS: dict[str, _Layout] = {
    "rgb8": _Layout(3, 1, "rgb"),
    "bgr8": _Layout(3, 1, "bgr"),
    "rgba8": _Layout(4, 1, "rgba"),
    "bgra8": _Layout(4, 1, "bgra"),
    "mono8": _Layout(1, 1, "mono"),
    "rgb16": _Layout(3, 2, "rgb"),
    "bgr16": _Layout(3, 2, "bgr"),
    "rgba16": _Layout(4, 2, "rgba"),
    "bgra16": _Layout(4, 2, "bgra"),
    "mono16": _Layout(1, 2, "mono"),
    **{
        f"bayer_{p}{bits}": _Layout(1, bits // 8, "bayer", code)
        for p, code in _BAYER_TO_RGB.items()
        for bits in (8, 16)
    },
}


@dataclass(frozen=True)
class DecodedImage:
    """A decoded frame: ``rgb`` (H, W, 3) uint8, and what is needed to encode it back."""

    rgb: np.ndarray
    encoding: str
    alpha: np.ndarray | None = None  # (H, W) in the input's depth, for rgba/bgra


@dataclass(frozen=True)
class EncodedImage:
    """The fields of an output ``sensor_msgs/Image`` (``data``: flat contiguous uint8)."""

    height: int
    width: int
    encoding: str
    is_bigendian: int
    step: int
    data: np.ndarray


def _reduce16(values: np.ndarray) -> np.ndarray:
    """16-bit -> 8-bit as ``rint(v / 257)`` (== ``to_uint8(v / 65535)``), in integers.

    ``v = 257 q + r`` rounds up exactly when ``r >= 129``, i.e. ``(v + 128) // 257``;
    there are no ties since ``r`` is an integer.
    """
    return ((values.astype(np.uint32) + 128) // 257).astype(np.uint8)


def decode_image(msg: Any) -> DecodedImage:
    """Decode a ``sensor_msgs/Image`` (ROS 1, ROS 2 or rosbags) to RGB uint8.

    Parameters
    ----------
    msg
        Any object with ``height``, ``width``, ``encoding``, ``is_bigendian``, ``step``
        and ``data`` (bytes, ``array.array`` or a uint8 ndarray).

    Returns
    -------
    DecodedImage
        ``rgb`` is a new C-contiguous (H, W, 3) uint8 array.

    Raises
    ------
    MalformedImage
        Unknown encoding, zero or inconsistent size, ``step`` shorter than a row, or
        ``data`` not ``step * height`` bytes; the message names the field and value.
    """
    missing = [f for f in ("height", "width", "encoding", "is_bigendian", "step", "data") if not hasattr(msg, f)]
    if missing:
        raise MalformedImage(f"image message has no field {', '.join(missing)}", kind="missing field")
    encoding = str(msg.encoding).strip().lower()
    layout = ENCODINGS.get(encoding)
    if layout is None:
        raise MalformedImage(
            f"image encoding {msg.encoding!r} is not supported; valid: {', '.join(ENCODINGS)}",
            kind="unsupported encoding",
        )
    try:
        height, width, step = int(msg.height), int(msg.width), int(msg.step)
    except (TypeError, ValueError) as exc:
        raise MalformedImage(
            f"image height {msg.height!r}, width {msg.width!r} and step {msg.step!r} must be integers",
            kind="field not a number",
        ) from exc
    if height <= 0 or width <= 0:
        raise MalformedImage(f"image size {width}x{height} is empty", kind="empty size")
    row = width * layout.channels * layout.depth
    if step < row:
        raise MalformedImage(
            f"image step {step} is shorter than a row of {width} {encoding} pixels ({row} bytes)", kind="short step"
        )
    try:
        buf = np.frombuffer(msg.data, dtype=np.uint8)
    except (TypeError, ValueError) as exc:
        raise MalformedImage(
            f"image data of type {type(msg.data).__name__} is not a byte buffer", kind="data not bytes"
        ) from exc
    if buf.size != step * height:
        raise MalformedImage(
            f"image data holds {buf.size} bytes; {width}x{height} {encoding} with step {step} needs {step * height}",
            kind="wrong data size",
        )
    rows = buf.reshape(height, step)[:, :row]
    samples: np.ndarray
    if layout.depth == 2:
        order = ">u2" if int(msg.is_bigendian) else "<u2"
        # native byte order from here on (OpenCV does not take big-endian arrays)
        samples = np.ascontiguousarray(rows).view(order).reshape(height, width, layout.channels).astype(np.uint16)
    else:
        samples = rows.reshape(height, width, layout.channels)
    alpha = None
    if layout.order == "bayer" and layout.bayer_code is not None:  # every Bayer layout has its code
        mosaic: np.ndarray = np.ascontiguousarray(samples[:, :, 0]).astype(
            np.uint16 if layout.depth == 2 else np.uint8, copy=False
        )
        rgb = cv2.cvtColor(mosaic, layout.bayer_code)
        if layout.depth == 2:
            rgb = _reduce16(rgb)
        return DecodedImage(np.ascontiguousarray(rgb), encoding)
    if layout.depth == 2 and layout.channels != 4:  # with alpha, the alpha keeps its depth
        samples = _reduce16(samples)
    # OpenCV for channel reordering: a strided numpy reversal costs ~50x more at 1080p
    if layout.order == "mono":
        rgb = cv2.cvtColor(np.ascontiguousarray(samples[:, :, 0]), cv2.COLOR_GRAY2RGB)
    elif layout.order in ("rgba", "bgra"):
        alpha = cv2.extractChannel(np.ascontiguousarray(samples), 3)
        color = samples if layout.depth == 1 else _reduce16(samples)
        rgb = cv2.cvtColor(
            np.ascontiguousarray(color), cv2.COLOR_RGBA2RGB if layout.order == "rgba" else cv2.COLOR_BGRA2RGB
        )
    elif layout.order == "rgb":
        rgb = np.array(samples, order="C")
    else:
        rgb = cv2.cvtColor(np.ascontiguousarray(samples), cv2.COLOR_BGR2RGB)
    return DecodedImage(np.ascontiguousarray(rgb), encoding, alpha)


def _expand16(values_u8: np.ndarray) -> np.ndarray:
    """8-bit -> 16-bit full range: ``v * 257`` (0 -> 0, 255 -> 65535)."""
    return values_u8.astype(np.uint16) * np.uint16(257)


def encode_image(rgb: np.ndarray, like: DecodedImage) -> EncodedImage:
    """Encode an RGB uint8 frame in the encoding the input ``like`` came in.

    Bayer inputs come out as ``rgb8`` / ``rgb16`` (a mosaic is not re-made); see the
    module table. The output is little-endian with ``step = width * channels * depth``.
    """
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb must be (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    layout = ENCODINGS[like.encoding]
    encoding = like.encoding
    if layout.order == "bayer":
        encoding = "rgb16" if layout.depth == 2 else "rgb8"
        layout = ENCODINGS[encoding]
    if layout.order == "mono":
        out = rgb_to_gray(rgb)[:, :, None]
    elif layout.order == "rgb":
        out = rgb
    elif layout.order == "bgr":
        out = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    else:
        color = rgb if layout.order == "rgba" else cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
        if layout.depth == 2:
            color = _expand16(color)
        full = 255 if layout.depth == 1 else 65535
        alpha = like.alpha if like.alpha is not None else np.full(rgb.shape[:2], full, color.dtype)
        out = cv2.merge([*cv2.split(color), np.ascontiguousarray(alpha, dtype=color.dtype)])
    if layout.depth == 2 and out.dtype != np.uint16:
        out = _expand16(out)
    out = np.ascontiguousarray(out, dtype="<u2" if layout.depth == 2 else np.uint8)
    h, w = rgb.shape[:2]
    return EncodedImage(h, w, encoding, 0, w * layout.channels * layout.depth, out.reshape(-1).view(np.uint8))


def decode_compressed(msg: Any) -> np.ndarray:
    """Decode a ``sensor_msgs/CompressedImage`` (JPEG or PNG) to RGB uint8.

    Raises
    ------
    MalformedImage
        When the data does not decode (empty, truncated, unknown format).
    """
    try:
        buf = np.frombuffer(msg.data, dtype=np.uint8)
    except (TypeError, ValueError) as exc:
        raise MalformedImage(
            f"compressed image data of type {type(msg.data).__name__} is not a byte buffer", kind="data not bytes"
        ) from exc
    bgr = cv2.imdecode(buf, cv2.IMREAD_COLOR) if buf.size else None
    if bgr is None:
        raise MalformedImage(
            f"compressed image (format {msg.format!r}, {buf.size} bytes) does not decode",
            kind="compressed does not decode",
        )
    return np.ascontiguousarray(bgr[:, :, ::-1])


def encode_compressed(rgb: np.ndarray, *, fmt: str = "jpeg", jpeg_quality: int = 90) -> tuple[str, np.ndarray]:
    """Encode RGB uint8 as ``image_transport``'s compressed format.

    Returns ``(format, data)``: ``format`` as ``compressed_image_transport`` writes it
    (``"bgr8; jpeg compressed bgr8"``), ``data`` a uint8 ndarray.
    """
    kind = "png" if "png" in fmt.lower() else "jpeg"
    if not 1 <= int(jpeg_quality) <= 100:
        raise ValueError(f"jpeg_quality must lie in 1..100, got {jpeg_quality!r}")
    ext, flags = (".png", []) if kind == "png" else (".jpg", [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
    ok, data = cv2.imencode(ext, np.ascontiguousarray(rgb[:, :, ::-1]), flags)
    if not ok:
        raise ValueError(f"OpenCV could not encode a {rgb.shape} frame as {kind}")
    return f"bgr8; {kind} compressed bgr8", data.reshape(-1)
