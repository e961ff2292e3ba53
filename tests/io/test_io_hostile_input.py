"""Image reading of hostile input: bit flips, FIFOs, devices, sockets, oversized files,
float TIFFs and multi-frame files. Every bad file is built by the tests."""

from __future__ import annotations

import io
import os
import socket
import threading

import cv2
import numpy as np
import pytest
from badfiles import bit_flipped_jpeg, photo
from PIL import Image

import clearwater
from clearwater.io import image as image_io
from clearwater.io.image import ImageReadError, read_image, read_image_with_meta, write_image


@pytest.mark.parametrize("progressive", [False, True], ids=["baseline", "progressive"])
@pytest.mark.parametrize("seed", range(4))
def test_bit_flipped_jpeg_fails_with_its_name_and_the_decoders_reason(tmp_path, seed, progressive):
    path = tmp_path / f"flipped{seed}.jpg"
    path.write_bytes(bit_flipped_jpeg(seed, progressive=progressive))
    with pytest.raises(ImageReadError, match=rf"flipped{seed}\.jpg: corrupt JPEG data \(.+\)") as err:
        read_image(path)
    assert "\n" not in str(err.value) and str(err.value).endswith("; --allow-corrupt decodes it anyway")
    rgb = read_image(path, allow_corrupt=True)
    assert rgb.shape == (96, 128, 3) and rgb.dtype == np.uint8


def test_jpeg_with_a_broken_huffman_table_fails_even_with_allow_corrupt(tmp_path):
    data = bytearray(cv2.imencode(".jpg", photo())[1].tobytes())
    dht = data.index(b"\xff\xc4")
    data[dht + 4] = 0x7F  # table class 7: no such table (T.81, B.2.4.2)
    (tmp_path / "badtable.jpg").write_bytes(bytes(data))
    for allow in (False, True):
        with pytest.raises(ImageReadError, match=r"badtable\.jpg: corrupt JPEG \(.+\)$") as err:
            read_image(tmp_path / "badtable.jpg", allow_corrupt=allow)
        assert "--allow-corrupt" not in str(err.value)


def test_whole_jpeg_decodes_exactly_as_opencv(tmp_path):
    data = cv2.imencode(".jpg", photo())[1].tobytes()
    (tmp_path / "ok.jpg").write_bytes(data)
    expected = cv2.cvtColor(cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    np.testing.assert_array_equal(read_image(tmp_path / "ok.jpg"), expected)


def _read_in_thread(path, **kw):
    """read_image in a daemon thread; the result, or the exception, within 5 s (a hang fails)."""
    box: dict = {}

    def target():
        try:
            box["value"] = read_image(path, **kw)
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(5)
    assert not t.is_alive(), f"reading {path} hung"
    return box


def test_fifo_is_refused_without_hanging(tmp_path):
    fifo = tmp_path / "pipe.jpg"
    os.mkfifo(fifo)
    box = _read_in_thread(fifo)
    assert isinstance(box.get("error"), ImageReadError)
    assert str(box["error"]) == f"{fifo}: is a FIFO (named pipe), not a regular file"


def test_character_device_is_refused_without_reading_it():
    box = _read_in_thread("/dev/zero")
    assert isinstance(box.get("error"), ImageReadError)
    assert str(box["error"]) == "/dev/zero: is a character device, not a regular file"


def test_socket_is_refused(tmp_path):
    path = tmp_path / "s.png"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
        box = _read_in_thread(path)
    assert str(box["error"]) == f"{path}: is a socket, not a regular file"


def test_dangling_symlink_is_named(tmp_path):
    link = tmp_path / "gone.png"
    link.symlink_to(tmp_path / "missing.png")
    with pytest.raises(ImageReadError, match=r"gone\.png: is a symbolic link to a missing file"):
        read_image(link)


def test_file_larger_than_max_pixels_can_need_is_refused_before_reading(tmp_path):
    path = tmp_path / "big.png"
    with open(path, "wb") as fh:  # sparse: no disk used
        fh.write(b"\x89PNG\r\n\x1a\n")
        fh.truncate(image_io.max_file_bytes(1000) + 1)
    with pytest.raises(ImageReadError, match=r"big\.png: is [\d,]+ bytes, more than an image of 1,000 pixels"):
        read_image(path, max_pixels=1000)


def test_float32_tiff_in_0_1_reads_as_float32_and_round_trips(tmp_path):
    x = np.random.default_rng(1).random((10, 12, 3)).astype(np.float32)
    cv2.imwrite(str(tmp_path / "f.tif"), np.ascontiguousarray(x[:, :, ::-1]))
    rgb, meta = read_image_with_meta(tmp_path / "f.tif")
    assert rgb.dtype == np.float32 and meta.bit_depth == 32 and meta.format == "tiff"
    np.testing.assert_array_equal(rgb, x)
    write_image(tmp_path / "g.tif", rgb, meta=meta)
    back, meta2 = read_image_with_meta(tmp_path / "g.tif")
    assert meta2.bit_depth == 32
    np.testing.assert_array_equal(back, x)


def test_float32_gray_tiff_from_pillow_reads(tmp_path):
    x = np.random.default_rng(2).random((9, 7)).astype(np.float32)
    Image.fromarray(x, "F").save(tmp_path / "g.tif")
    rgb, meta = read_image_with_meta(tmp_path / "g.tif")
    assert meta.gray and meta.bit_depth == 32
    np.testing.assert_array_equal(rgb[:, :, 1], x)


def test_float_tiff_outside_0_1_is_refused_with_the_true_reason(tmp_path):
    x = np.full((6, 8, 3), 0.5, np.float32)
    x[0, 0, 0] = 3.25
    cv2.imwrite(str(tmp_path / "hdr.tif"), x)
    with pytest.raises(ImageReadError) as err:
        read_image(tmp_path / "hdr.tif")
    msg = str(err.value)
    assert msg.startswith(f"{tmp_path / 'hdr.tif'}: float32 TIFF samples span 0.5..3.25")
    assert "0x" not in msg and "object at" not in msg


def _frames(n: int) -> list[Image.Image]:
    return [Image.fromarray(np.full((8, 10, 3), 40 * i, np.uint8)) for i in range(n)]


@pytest.mark.parametrize(
    ("fmt", "suffix"),
    [("TIFF", ".tif"), ("PNG", ".png"), ("WEBP", ".webp")],
    ids=["multipage-tiff", "apng", "animated-webp"],
)
def test_multi_frame_file_reads_its_first_frame_and_says_how_many(tmp_path, fmt, suffix):
    frames = _frames(3)
    buf = io.BytesIO()
    frames[0].save(buf, fmt, save_all=True, append_images=frames[1:], **({"lossless": True} if fmt == "WEBP" else {}))
    (tmp_path / f"m{suffix}").write_bytes(buf.getvalue())
    rgb, meta = read_image_with_meta(tmp_path / f"m{suffix}")
    assert meta.frames == 3
    np.testing.assert_array_equal(rgb, np.zeros((8, 10, 3), np.uint8))
    _, single = read_image_with_meta(write_image(tmp_path / f"one{suffix}", rgb))
    assert single.frames == 1


@pytest.mark.parametrize("dtype", [np.int16, np.bool_, np.int32, np.uint16])
def test_enhance_refuses_other_dtypes_with_value_error(dtype):
    with pytest.raises(ValueError, match=f"got dtype {np.dtype(dtype)}"):
        clearwater.enhance(np.zeros((4, 4, 3), dtype), method="identity")
