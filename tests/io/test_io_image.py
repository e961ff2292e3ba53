"""Image I/O: formats, bit depths, alpha, EXIF orientation, and every kind of bad input."""

from __future__ import annotations

import struct
import zlib

import cv2
import numpy as np
import pytest
from PIL import Image, ImageOps

from clearwater.io.image import (
    ImageReadError,
    ImageWriteError,
    apply_orientation,
    read_image,
    read_image_with_meta,
    write_image,
)


def _smooth_rgb(h: int = 48, w: int = 64) -> np.ndarray:
    """A smooth uint8 test picture (gradients), so lossy codecs stay close."""
    y, x = np.mgrid[0:h, 0:w]
    r = 255 * x / (w - 1)
    g = 255 * y / (h - 1)
    b = 128 + 100 * np.sin(x / 9.0) * np.cos(y / 7.0)
    return np.clip(np.dstack([r, g, b]), 0, 255).astype(np.uint8)


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float(10 * np.log10(255.0**2 / mse)) if mse > 0 else float("inf")


@pytest.mark.parametrize("suffix", [".png", ".tif", ".bmp"])
def test_lossless_formats_round_trip_exactly(tmp_path, suffix):
    img = _smooth_rgb()
    path = write_image(tmp_path / f"a{suffix}", img)
    back, meta = read_image_with_meta(path)
    assert back.dtype == np.uint8 and meta.bit_depth == 8 and not meta.gray and meta.alpha is None
    np.testing.assert_array_equal(back, img)


@pytest.mark.parametrize("suffix", [".jpg", ".jpeg", ".webp"])
def test_lossy_formats_round_trip_closely(tmp_path, suffix):
    img = _smooth_rgb()
    back = read_image(write_image(tmp_path / f"a{suffix}", img))
    assert back.shape == img.shape and back.dtype == np.uint8
    assert _psnr(back, img) > 35.0


def test_read_is_rgb_not_bgr_against_pillow(tmp_path):
    img = np.zeros((8, 8, 3), np.uint8)
    img[..., 0] = 200  # red only
    Image.fromarray(img).save(tmp_path / "red.png")
    back = read_image(tmp_path / "red.png")
    np.testing.assert_array_equal(back, np.asarray(Image.open(tmp_path / "red.png").convert("RGB")))
    assert back[0, 0, 0] == 200 and back[0, 0, 2] == 0


def test_16bit_png_reads_as_float32_and_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    raw16 = rng.integers(0, 65536, (20, 30, 3), dtype=np.uint16)
    cv2.imwrite(str(tmp_path / "deep.png"), raw16[:, :, ::-1])  # OpenCV wants BGR
    rgb, meta = read_image_with_meta(tmp_path / "deep.png")
    assert rgb.dtype == np.float32 and meta.bit_depth == 16
    np.testing.assert_allclose(rgb, raw16.astype(np.float64) / 65535.0, rtol=0, atol=1e-7)
    out = write_image(tmp_path / "out.png", rgb, meta=meta)
    again = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)[:, :, ::-1]
    assert again.dtype == np.uint16
    np.testing.assert_array_equal(again, raw16)


def test_16bit_gray_png_values_match_pillow(tmp_path):
    ramp = (np.arange(16 * 16, dtype=np.uint16).reshape(16, 16) * 257).astype(np.uint16)
    Image.fromarray(ramp).save(tmp_path / "g16.png")  # Pillow writes mode I;16
    rgb, meta = read_image_with_meta(tmp_path / "g16.png")
    assert meta.gray and meta.bit_depth == 16
    np.testing.assert_allclose(rgb[..., 1], ramp / 65535.0, rtol=0, atol=1e-7)


def test_grayscale_reads_as_three_equal_channels_and_writes_gray(tmp_path):
    gray = _smooth_rgb()[..., 1]
    cv2.imwrite(str(tmp_path / "g.png"), gray)
    rgb, meta = read_image_with_meta(tmp_path / "g.png")
    assert meta.gray and rgb.shape == gray.shape + (3,)
    for c in range(3):
        np.testing.assert_array_equal(rgb[..., c], gray)
    out = write_image(tmp_path / "g_out.png", rgb[..., 0], meta=meta)
    stored = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert stored.ndim == 2
    np.testing.assert_array_equal(stored, gray)


@pytest.mark.parametrize("suffix", [".png", ".tif", ".webp"])
def test_rgba_alpha_is_carried_through_untouched(tmp_path, suffix):
    rgb = _smooth_rgb()
    alpha = np.tile(np.arange(64, dtype=np.uint8) * 4, (48, 1))
    Image.fromarray(np.dstack([rgb, alpha]), "RGBA").save(tmp_path / f"in{suffix}", lossless=True, exact=True)
    back, meta = read_image_with_meta(tmp_path / f"in{suffix}")
    assert back.shape == (48, 64, 3)
    np.testing.assert_array_equal(meta.alpha, alpha)
    np.testing.assert_array_equal(back, rgb)
    out = write_image(tmp_path / f"out{suffix}", 255 - back, meta=meta, quality=100)
    with Image.open(out) as im:
        stored = np.asarray(im.convert("RGBA"))
    np.testing.assert_array_equal(stored[..., 3], alpha)


def test_gray_plus_alpha_png_is_gray_with_its_alpha(tmp_path):
    la = np.zeros((6, 8, 2), np.uint8)
    la[..., 0] = np.arange(8) * 30
    la[..., 1] = np.arange(6)[:, None] * 40
    Image.fromarray(la, "LA").save(tmp_path / "la.png")
    rgb, meta = read_image_with_meta(tmp_path / "la.png")
    assert meta.gray
    np.testing.assert_array_equal(rgb[..., 2], la[..., 0])
    np.testing.assert_array_equal(meta.alpha, la[..., 1])


def test_palette_png_reads_like_pillow(tmp_path):
    img = np.random.default_rng(0).integers(0, 255, (8, 8, 3), np.uint8)
    Image.fromarray(img).convert("P").save(tmp_path / "pal.png")
    with Image.open(tmp_path / "pal.png") as im:
        expected = np.asarray(im.convert("RGB"))
    np.testing.assert_array_equal(read_image(tmp_path / "pal.png"), expected)


def test_16bit_rgba_alpha_kept_at_16_bits(tmp_path):
    rgba = np.random.default_rng(2).integers(0, 65536, (10, 12, 4), dtype=np.uint16)
    cv2.imwrite(str(tmp_path / "a16.png"), rgba[:, :, [2, 1, 0, 3]])
    rgb, meta = read_image_with_meta(tmp_path / "a16.png")
    assert meta.alpha.dtype == np.uint16
    np.testing.assert_array_equal(meta.alpha, rgba[..., 3])
    out = write_image(tmp_path / "b16.png", rgb, meta=meta)
    stored = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(stored[..., 3], rgba[..., 3])
    np.testing.assert_array_equal(stored[..., [2, 1, 0]], rgba[..., :3])


@pytest.mark.parametrize("orientation", range(1, 9))
def test_exif_orientation_applied_like_pillow_exif_transpose(tmp_path, orientation):
    rng = np.random.default_rng(orientation)
    img = rng.integers(0, 256, (6, 10, 3), dtype=np.uint8)
    exif = Image.Exif()
    exif[0x0112] = orientation
    path = tmp_path / f"o{orientation}.png"
    Image.fromarray(img).save(path, exif=exif)
    back, meta = read_image_with_meta(path)
    with Image.open(path) as im:
        expected = np.asarray(ImageOps.exif_transpose(im).convert("RGB"))
    assert meta.orientation == orientation
    np.testing.assert_array_equal(back, expected)
    assert (meta.width, meta.height) == (expected.shape[1], expected.shape[0])


def test_exif_orientation_on_a_jpeg(tmp_path):
    img = _smooth_rgb()
    exif = Image.Exif()
    exif[0x0112] = 6
    Image.fromarray(img).save(tmp_path / "r.jpg", exif=exif, quality=98)
    back = read_image(tmp_path / "r.jpg")
    assert back.shape == (64, 48, 3)
    with Image.open(tmp_path / "r.jpg") as im:
        expected = np.asarray(ImageOps.exif_transpose(im))
    assert _psnr(back, expected) > 40.0


def test_apply_orientation_rejects_unknown_value():
    with pytest.raises(ValueError, match="orientation must be an EXIF value 1..8, got 9"):
        apply_orientation(np.zeros((2, 2)), 9)


def test_one_by_one_image_works(tmp_path):
    path = write_image(tmp_path / "px.png", np.array([[[1, 2, 3]]], np.uint8))
    np.testing.assert_array_equal(read_image(path), [[[1, 2, 3]]])


# ------------------------------------------------------------------- bad input


def test_missing_file_is_named(tmp_path):
    with pytest.raises(ImageReadError, match=r"nope\.png: no such file"):
        read_image(tmp_path / "nope.png")


def test_folder_is_not_an_image(tmp_path):
    with pytest.raises(ImageReadError, match="is a folder"):
        read_image(tmp_path)


def test_zero_byte_file_is_named(tmp_path):
    (tmp_path / "empty.jpg").write_bytes(b"")
    with pytest.raises(ImageReadError, match=r"empty\.jpg: is empty \(0 bytes\)"):
        read_image(tmp_path / "empty.jpg")


def test_non_image_file_is_named(tmp_path):
    (tmp_path / "notes.jpg").write_text("not a picture at all\n")
    with pytest.raises(ImageReadError, match=r"notes\.jpg: not a recognised image"):
        read_image(tmp_path / "notes.jpg")


def _jpeg_bytes(img: np.ndarray, **kw) -> bytes:
    import io

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, "JPEG", quality=90, **kw)
    return buf.getvalue()


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9, 0.999])
@pytest.mark.parametrize("progressive", [False, True])
def test_truncated_jpeg_is_detected(tmp_path, fraction, progressive):
    data = _jpeg_bytes(_smooth_rgb(96, 128), progressive=progressive)
    path = tmp_path / "cut.jpg"
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(ImageReadError, match=r"cut\.jpg: truncated JPEG"):
        read_image(path)


def test_jpeg_with_embedded_thumbnail_in_app1(tmp_path):
    """A complete JPEG inside an APP1 segment (as EXIF thumbnails are) must not fool the walk."""
    thumb = _jpeg_bytes(_smooth_rgb(8, 8))
    main = _jpeg_bytes(_smooth_rgb(96, 128))
    payload = b"Exif\x00\x00" + thumb
    app1 = b"\xff\xe1" + struct.pack(">H", len(payload) + 2) + payload
    whole = main[:2] + app1 + main[2:]
    (tmp_path / "thumb.jpg").write_bytes(whole)
    assert read_image(tmp_path / "thumb.jpg").shape == (96, 128, 3)
    (tmp_path / "thumb_cut.jpg").write_bytes(whole[: len(whole) - 200])
    with pytest.raises(ImageReadError, match="truncated JPEG"):
        read_image(tmp_path / "thumb_cut.jpg")


def test_jpeg_with_trailing_bytes_after_eoi_reads(tmp_path):
    (tmp_path / "tail.jpg").write_bytes(_jpeg_bytes(_smooth_rgb()) + b"\x00" * 10)
    assert read_image(tmp_path / "tail.jpg").shape == (48, 64, 3)


@pytest.mark.parametrize("fraction", [0.05, 0.5, 0.97])
def test_truncated_png_is_detected(tmp_path, fraction):
    write_image(tmp_path / "whole.png", _smooth_rgb())
    data = (tmp_path / "whole.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: max(9, int(len(data) * fraction))])
    with pytest.raises(ImageReadError, match=r"cut\.png: truncated PNG"):
        read_image(tmp_path / "cut.png")


def test_png_with_flipped_byte_fails_its_crc(tmp_path):
    write_image(tmp_path / "whole.png", _smooth_rgb())
    data = bytearray((tmp_path / "whole.png").read_bytes())
    data[len(data) // 2] ^= 0x40
    (tmp_path / "bad.png").write_bytes(bytes(data))
    with pytest.raises(ImageReadError, match="CRC mismatch"):
        read_image(tmp_path / "bad.png")


@pytest.mark.parametrize("suffix", [".bmp", ".webp"])
def test_truncated_bmp_and_webp_are_detected(tmp_path, suffix):
    write_image(tmp_path / f"whole{suffix}", _smooth_rgb())
    data = (tmp_path / f"whole{suffix}").read_bytes()
    (tmp_path / f"cut{suffix}").write_bytes(data[: len(data) - 40])
    with pytest.raises(ImageReadError, match="truncated"):
        read_image(tmp_path / f"cut{suffix}")


def test_truncated_tiff_is_not_passed_off_as_whole(tmp_path):
    write_image(tmp_path / "whole.tif", _smooth_rgb())
    data = (tmp_path / "whole.tif").read_bytes()
    (tmp_path / "cut.tif").write_bytes(data[: len(data) // 2])
    with pytest.raises(ImageReadError, match=r"cut\.tif"):
        read_image(tmp_path / "cut.tif")


def _png_claiming(width: int, height: int) -> bytes:
    """A PNG whose IHDR claims ``width x height`` but holds one tiny IDAT (never decoded)."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 4)) + chunk(b"IEND", b"")
    )


def test_image_over_default_pixel_limit_is_refused_from_the_header(tmp_path):
    (tmp_path / "huge.png").write_bytes(_png_claiming(20000, 10000))  # 200 Mpx, a few bytes
    with pytest.raises(
        ImageReadError, match=r"huge\.png: 20000x10000 = 200,000,000 pixels is over the limit of 100,000,000"
    ):
        read_image(tmp_path / "huge.png")


def test_max_pixels_can_be_lowered(tmp_path):
    path = write_image(tmp_path / "a.jpg", _smooth_rgb())
    with pytest.raises(ImageReadError, match="over the limit of 1,000"):
        read_image(path, max_pixels=1000)
    assert read_image(path, max_pixels=48 * 64).shape == (48, 64, 3)


def test_max_pixels_must_be_positive(tmp_path):
    with pytest.raises(ValueError, match="max_pixels must be a positive integer, got 0"):
        read_image(tmp_path / "x.png", max_pixels=0)


# ------------------------------------------------------------------- writing


def test_write_is_atomic_and_leaves_no_temporary_files(tmp_path):
    img = _smooth_rgb()
    write_image(tmp_path / "sub" / "a.png", img)
    write_image(tmp_path / "sub" / "a.png", 255 - img)  # replaces
    assert sorted(p.name for p in (tmp_path / "sub").iterdir()) == ["a.png"]
    np.testing.assert_array_equal(read_image(tmp_path / "sub" / "a.png"), 255 - img)


def test_written_file_has_the_mode_of_a_plainly_created_file(tmp_path):
    # mkstemp creates 0600 files; an enhanced image must be readable like any file the
    # user creates (umask applies), e.g. by a web server or a teammate on a shared disk.
    plain = tmp_path / "plain.bin"
    plain.write_bytes(b"x")
    expected = plain.stat().st_mode & 0o777
    for name in ("a.png", "a.jpg"):
        written = write_image(tmp_path / name, _smooth_rgb())
        assert written.stat().st_mode & 0o777 == expected, name


def test_overwriting_keeps_the_mode_of_the_file_replaced(tmp_path):
    target = write_image(tmp_path / "a.png", _smooth_rgb())
    target.chmod(0o640)
    write_image(target, 255 - _smooth_rgb())
    assert target.stat().st_mode & 0o777 == 0o640


def test_failed_encode_keeps_the_old_file(tmp_path):
    img = _smooth_rgb()
    write_image(tmp_path / "a.jpg", img)
    before = (tmp_path / "a.jpg").read_bytes()
    with pytest.raises(ImageWriteError, match=r"a\.jpg: JPEG cannot hold 16 bits"):
        write_image(tmp_path / "a.jpg", img, bit_depth=16)
    assert (tmp_path / "a.jpg").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["a.jpg"]


def test_float_image_to_png_defaults_to_16_bit(tmp_path):
    img = np.linspace(0, 1, 5 * 7 * 3, dtype=np.float32).reshape(5, 7, 3)
    stored = cv2.imread(str(write_image(tmp_path / "f.png", img)), cv2.IMREAD_UNCHANGED)
    assert stored.dtype == np.uint16
    np.testing.assert_array_equal(stored[..., ::-1], np.rint(img * 65535).astype(np.uint16))
    stored8 = cv2.imread(str(write_image(tmp_path / "f8.png", img, bit_depth=8)), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(stored8[..., ::-1], np.rint(img * 255).astype(np.uint8))


def test_write_errors_name_file_and_reason(tmp_path):
    img = _smooth_rgb()
    with pytest.raises(ImageWriteError, match=r"a\.gif: unknown image suffix '\.gif'; valid:"):
        write_image(tmp_path / "a.gif", img)
    with pytest.raises(ImageWriteError, match="JPEG cannot hold an alpha channel"):
        write_image(tmp_path / "a.jpg", img, alpha=np.zeros((48, 64), np.uint8))
    with pytest.raises(ImageWriteError, match=r"alpha shape \(2, 2\) does not match"):
        write_image(tmp_path / "a.png", img, alpha=np.zeros((2, 2), np.uint8))
    with pytest.raises(ImageWriteError, match="quality must be an integer 1..100, got 0"):
        write_image(tmp_path / "a.jpg", img, quality=0)
    with pytest.raises(ValueError, match="float but spans"):
        write_image(tmp_path / "a.png", np.full((2, 2, 3), 2.0))


def test_real_dataset_images_read_like_opencv(datasets):
    folder = datasets / "uieb_challenging60" / "raw"
    files = sorted(folder.iterdir())[:3]
    for f in files:
        ours = read_image(f)
        theirs = cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        np.testing.assert_array_equal(ours, theirs)


def test_real_underwater_jpeg_truncated_anywhere_is_detected(datasets, tmp_path):
    jpegs = sorted((datasets / "uieb_challenging60" / "raw").glob("*.jpg")) or sorted(datasets.rglob("*.jpg"))
    data = jpegs[0].read_bytes()
    assert read_image(jpegs[0]).ndim == 3
    for fraction in (0.1, 0.5, 0.95):
        cut = tmp_path / f"cut_{fraction}.jpg"
        cut.write_bytes(data[: int(len(data) * fraction)])
        with pytest.raises(ImageReadError, match=rf"cut_{fraction}\.jpg: truncated JPEG"):
            read_image(cut)
    # only the final EOI missing: still truncated
    (tmp_path / "no_eoi.jpg").write_bytes(data[: data.rindex(b"\xff\xd9")])
    with pytest.raises(ImageReadError, match="truncated JPEG"):
        read_image(tmp_path / "no_eoi.jpg")
