"""Bad files for the tests, built from scratch: bit-flipped JPEGs, PNGs whose header
claims a size their data does not hold."""

from __future__ import annotations

import struct
import zlib

import cv2
import numpy as np


def photo(h: int = 96, w: int = 128) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    base = np.stack([2 * xx, 2 * yy, xx + yy], axis=-1).astype(float)
    return np.clip(base + np.random.default_rng(0).normal(0, 12, base.shape), 0, 255).astype(np.uint8)


def _scan_ranges(data: bytes) -> list[tuple[int, int]]:
    """``[start, end)`` of the entropy-coded data of every scan (after each SOS header,
    up to the next marker that is neither a stuffed 0x00 nor RSTn)."""
    ranges, pos = [], 0
    while (sos := data.find(b"\xff\xda", pos)) != -1:
        start = sos + 2 + int.from_bytes(data[sos + 2 : sos + 4], "big")
        end = start
        while not (data[end] == 0xFF and data[end + 1] not in (0, *range(0xD0, 0xD8))):
            end += 1
        ranges.append((start, end))
        pos = end
    return ranges


def bit_flipped_jpeg(seed: int, flips: int = 6, *, progressive: bool = False) -> bytes:
    """A JPEG with ``flips`` single-bit errors in the entropy-coded data of its scans,
    each away from 0xFF bytes so that the marker structure stays whole: what a bad
    sector or a flaky link does to a photo. (A flip can also decode to other valid
    Huffman codes, which no decoder can notice: of 100 seeds with six flips, libjpeg
    reported 88 baseline and 95 progressive files as corrupt.)"""
    params = [cv2.IMWRITE_JPEG_PROGRESSIVE, 1] if progressive else []
    data = bytearray(cv2.imencode(".jpg", photo(), params)[1].tobytes())
    offsets = np.concatenate([np.arange(a + 1, b - 1) for a, b in _scan_ranges(bytes(data))])
    rng = np.random.default_rng(seed)
    done = 0
    while done < flips:
        i = int(rng.choice(offsets))
        flipped = data[i] ^ (1 << int(rng.integers(0, 8)))
        if data[i] == 0xFF or data[i - 1] == 0xFF or flipped == 0xFF:
            continue
        data[i] = flipped
        done += 1
    return bytes(data)


def png_claiming(width: int, height: int) -> bytes:
    """A PNG whose IHDR claims ``width x height`` over a tiny IDAT (never decoded)."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 4)) + chunk(b"IEND", b"")
    )
