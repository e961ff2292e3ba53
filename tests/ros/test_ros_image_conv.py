"""sensor_msgs/Image <-> numpy: encodings, step padding, endianness, Bayer, errors."""

from __future__ import annotations

from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from clearwater._image import rgb_to_gray, to_uint8
from clearwater.ros.image_conv import (
    ENCODINGS,
    DecodedImage,
    MalformedImage,
    decode_compressed,
    decode_image,
    encode_compressed,
    encode_image,
)

RNG = np.random.default_rng(0)


def _msg(arr: np.ndarray, encoding: str, *, pad: int = 0, bigendian: bool = False, data_type=bytes):
    """A message-like object holding ``arr`` (H, W[, C]) with ``pad`` spare bytes per row."""
    h, w = arr.shape[:2]
    if arr.dtype == np.uint16:
        arr = arr.astype(">u2" if bigendian else "<u2")
    rows = np.ascontiguousarray(arr).reshape(h, -1).view(np.uint8)
    rows = np.concatenate([rows, np.full((h, pad), 0xAB, np.uint8)], axis=1)
    data = rows.tobytes() if data_type is bytes else rows.reshape(-1)
    return SimpleNamespace(
        height=h, width=w, encoding=encoding, is_bigendian=int(bigendian), step=rows.shape[1], data=data
    )


@pytest.mark.parametrize("pad", [0, 5])
@pytest.mark.parametrize("data_type", [bytes, np.ndarray])
def test_decode_bgr8_and_rgb8_honour_step_and_data_type(pad, data_type):
    rgb = RNG.integers(0, 256, (7, 9, 3), dtype=np.uint8)
    np.testing.assert_array_equal(decode_image(_msg(rgb, "rgb8", pad=pad, data_type=data_type)).rgb, rgb)
    np.testing.assert_array_equal(decode_image(_msg(rgb[:, :, ::-1], "bgr8", pad=pad, data_type=data_type)).rgb, rgb)


def test_decode_matches_opencv_for_bgra8_and_keeps_alpha():
    bgra = RNG.integers(0, 256, (6, 8, 4), dtype=np.uint8)
    dec = decode_image(_msg(bgra, "bgra8", pad=3))
    np.testing.assert_array_equal(dec.rgb, cv2.cvtColor(bgra, cv2.COLOR_BGRA2RGB))
    np.testing.assert_array_equal(dec.alpha, bgra[:, :, 3])
    out = encode_image(dec.rgb, dec)
    assert (out.encoding, out.step) == ("bgra8", 8 * 4)
    np.testing.assert_array_equal(out.data.reshape(6, 8, 4), bgra)


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8", "rgba8", "bgra8", "rgb16", "bgr16", "rgba16", "bgra16"])
def test_encode_then_decode_round_trips_colour_encodings(encoding):
    rgb = RNG.integers(0, 256, (5, 4, 3), dtype=np.uint8)
    like = DecodedImage(rgb, encoding, None)
    out = encode_image(rgb, like)
    assert out.encoding == encoding and out.data.dtype == np.uint8
    back = decode_image(
        SimpleNamespace(
            height=5,
            width=4,
            encoding=out.encoding,
            is_bigendian=out.is_bigendian,
            step=out.step,
            data=out.data.tobytes(),
        )
    )
    np.testing.assert_array_equal(back.rgb, rgb)


def test_16_bit_reduction_equals_library_to_uint8_for_every_value_both_endians():
    v = np.arange(65536, dtype=np.uint16).reshape(256, 256)
    expected = to_uint8(v.astype(np.float64) / 65535.0)
    for big in (False, True):
        dec = decode_image(_msg(v, "mono16", bigendian=big))
        np.testing.assert_array_equal(dec.rgb[:, :, 0], expected)


@pytest.mark.parametrize("encoding", ["rgb16", "bgra16", "rgba16", "bayer_grbg16"])
def test_16_bit_big_endian_decodes_like_little_endian(encoding):
    channels = ENCODINGS[encoding].channels
    v = RNG.integers(0, 65536, (6, 8, channels), dtype=np.uint16)
    v = v[:, :, 0] if channels == 1 else v
    little, big = decode_image(_msg(v, encoding)), decode_image(_msg(v, encoding, bigendian=True))
    np.testing.assert_array_equal(big.rgb, little.rgb)
    if channels == 4:
        np.testing.assert_array_equal(big.alpha, v[:, :, 3])


def test_mono16_output_is_16_bit_full_range():
    like = decode_image(_msg(np.array([[0, 65535]], np.uint16), "mono16"))
    out = encode_image(like.rgb, like)
    assert out.encoding == "mono16" and out.step == 4
    np.testing.assert_array_equal(out.data.view("<u2"), [0, 65535])


def test_mono8_decodes_gray_and_encodes_bt601_luma():
    g = RNG.integers(0, 256, (4, 6), dtype=np.uint8)
    dec = decode_image(_msg(g, "mono8", pad=2))
    np.testing.assert_array_equal(dec.rgb, np.repeat(g[:, :, None], 3, axis=2))
    colour = RNG.integers(0, 256, (4, 6, 3), dtype=np.uint8)
    out = encode_image(colour, dec)
    assert out.encoding == "mono8"
    np.testing.assert_array_equal(out.data.reshape(4, 6), rgb_to_gray(colour))


def _mosaic(rgb: np.ndarray, pattern: str) -> np.ndarray:
    """Sample an RGB image through a Bayer filter named as ROS names it (row-major 2x2)."""
    idx = {"r": 0, "g": 1, "b": 2}
    h, w = rgb.shape[:2]
    out = np.zeros((h, w), rgb.dtype)
    for k, ch in enumerate(pattern):
        dy, dx = divmod(k, 2)
        out[dy::2, dx::2] = rgb[dy::2, dx::2, idx[ch]]
    return out


@pytest.mark.parametrize("pattern", ["rggb", "bggr", "gbrg", "grbg"])
@pytest.mark.parametrize("bits", [8, 16])
def test_bayer_patterns_demosaic_a_flat_colour_exactly(pattern, bits):
    colour = np.array([200, 120, 40], np.uint16 if bits == 16 else np.uint8)
    if bits == 16:
        colour = colour * 257
    flat = np.broadcast_to(colour, (16, 20, 3)).copy()
    dec = decode_image(_msg(_mosaic(flat, pattern), f"bayer_{pattern}{bits}"))
    inner = dec.rgb[2:-2, 2:-2]
    np.testing.assert_array_equal(inner, np.broadcast_to([200, 120, 40], inner.shape))
    out = encode_image(dec.rgb, dec)
    assert out.encoding == ("rgb16" if bits == 16 else "rgb8")


def test_every_encoding_in_the_table_decodes():
    for name, layout in ENCODINGS.items():
        arr = RNG.integers(0, 256, (4, 6, layout.channels), dtype=np.uint8)
        if layout.depth == 2:
            arr = arr.astype(np.uint16) * 257
        dec = decode_image(_msg(arr[:, :, 0] if layout.channels == 1 else arr, name))
        assert dec.rgb.shape == (4, 6, 3) and dec.rgb.dtype == np.uint8, name


@pytest.mark.parametrize(
    "change, match",
    [
        ({"encoding": "yuv422_weird"}, "encoding 'yuv422_weird' is not supported"),
        ({"step": 5}, "step 5 is shorter"),
        ({"height": 0}, "empty"),
        ({"data": b"\x00" * 10}, "holds 10 bytes"),
        ({"data": 12345}, "not a byte buffer"),
    ],
)
def test_malformed_messages_raise_naming_the_field(change, match):
    msg = _msg(np.zeros((3, 4, 3), np.uint8), "rgb8")
    for k, v in change.items():
        setattr(msg, k, v)
    with pytest.raises(MalformedImage, match=match):
        decode_image(msg)


def test_compressed_png_round_trip_is_exact_and_jpeg_is_close():
    rgb = RNG.integers(0, 256, (16, 16, 3), dtype=np.uint8)
    fmt, data = encode_compressed(rgb, fmt="png")
    assert fmt == "bgr8; png compressed bgr8"
    np.testing.assert_array_equal(decode_compressed(SimpleNamespace(format=fmt, data=data)), rgb)
    smooth = np.broadcast_to(np.array([30, 140, 200], np.uint8), (32, 32, 3)).copy()
    fmt, data = encode_compressed(smooth, jpeg_quality=95)
    assert "jpeg" in fmt
    np.testing.assert_allclose(decode_compressed(SimpleNamespace(format=fmt, data=data)), smooth, atol=3)
    with pytest.raises(MalformedImage, match="does not decode"):
        decode_compressed(SimpleNamespace(format="jpeg", data=b"not a jpeg"))
    with pytest.raises(ValueError, match="jpeg_quality"):
        encode_compressed(smooth, jpeg_quality=0)
