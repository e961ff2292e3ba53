"""Reading and writing still images: the only place that knows formats, BGR, bit depths and alpha.

Inside the library an image is RGB ``(H, W, 3)``: uint8 for 8-bit files, float32 in
0..1 for 16-bit files. What the file had besides (its format, bit depth, whether it
was grayscale, its alpha channel, the EXIF orientation that was applied) is returned
in an :class:`ImageMeta` by :func:`read_image_with_meta`, and :func:`write_image`
uses it to write the result back the way the input was.

Notes
-----
=================  ===================================  =================================
file               read as                              written back (with its meta)
=================  ===================================  =================================
8-bit gray/RGB     uint8 RGB (gray replicated)           8-bit, gray if given (H, W)
16-bit gray/RGB    float32 RGB 0..1 (``x / 65535``)      16-bit, ``rint(x * 65535)``
RGBA / gray+alpha  RGB + ``meta.alpha`` (file's dtype)   alpha re-attached untouched
EXIF orientation   applied (image upright)              written upright, tag not written
=================  ===================================  =================================

A file that is not whole is never passed off as an image: libjpeg fills the missing
part of a truncated JPEG with grey without failing, so the JPEG marker structure is
walked first (the entropy-coded data after the last SOS must end in an EOI marker);
PNG chunks are walked with their CRCs up to IEND; BMP and WebP sizes are compared with
the size their headers declare. The pixel count is read from the header and checked
against ``max_pixels`` before anything is decoded.
"""

from __future__ import annotations

import io
import os
import re
import stat
import struct
import tempfile
import threading
import warnings
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .._image import check_image, to_uint8
from .errors import ImageReadError, ImageWriteError

__all__ = [
    "DEFAULT_MAX_PIXELS",
    "IMAGE_SUFFIXES",
    "ImageMeta",
    "ImageReadError",
    "ImageWriteError",
    "file_kind",
    "format_from_suffix",
    "max_file_bytes",
    "read_image",
    "read_image_with_meta",
    "write_image",
]

#: Largest image read by default: 100 megapixels, so a hostile header cannot exhaust
#: memory. Checked from the file header, before decoding.
DEFAULT_MAX_PIXELS = 100_000_000

#: File suffixes (lower case) and the format each one names.
IMAGE_SUFFIXES: dict[str, str] = {
    ".jpg": "jpeg",
    ".jpeg": "jpeg",
    ".png": "png",
    ".tif": "tiff",
    ".tiff": "tiff",
    ".bmp": "bmp",
    ".webp": "webp",
}

#: Formats that can hold 16 bits per sample (as OpenCV writes them).
_SIXTEEN_BIT_FORMATS = ("png", "tiff")
#: Formats that can hold an alpha channel (as OpenCV writes them).
_ALPHA_FORMATS = ("png", "tiff", "webp", "bmp")
#: Default quality for the lossy encoders (JPEG, WebP), 1..100.
DEFAULT_QUALITY = 95
#: EXIF tag number of Orientation (EXIF 2.32, CIPA DC-008, tag 0x0112).
_EXIF_ORIENTATION = 0x0112
#: 8-bit <-> 16-bit scale: 65535 / 255 = 257 exactly.
_U8_TO_U16 = 257

#: The most bytes one pixel takes in any layout read: four channels of 32-bit float.
_MAX_BYTES_PER_PIXEL = 16
#: Room for what a file holds besides its pixels (EXIF, ICC profile, XMP, thumbnails).
_METADATA_BYTES = 16 * 1024 * 1024

_PIL_LOCK = threading.Lock()


def max_file_bytes(max_pixels: int) -> int:
    """The largest file read for an image of at most ``max_pixels`` pixels: stored
    uncompressed in the widest layout read (16 bytes a pixel), plus 16 MiB of metadata."""
    return _MAX_BYTES_PER_PIXEL * int(max_pixels) + _METADATA_BYTES


@dataclass(frozen=True)
class ImageMeta:
    """What a file held besides its RGB pixels.

    Attributes
    ----------
    path : Path
        The file read.
    format : str
        ``jpeg``, ``png``, ``tiff``, ``bmp`` or ``webp`` (from the file's signature).
    bit_depth : int
        8 or 16 bits per integer sample; 32 for a float32 TIFF.
    gray : bool
        The file had one colour channel (the RGB array repeats it three times).
    alpha : ndarray or None
        The alpha channel ``(H, W)`` exactly as stored (uint8 or uint16), upright.
    orientation : int
        The EXIF orientation (1..8) that was applied; 1 when there was none.
    width, height : int
        Size of the upright image.
    frames : int
        How many frames the file holds (pages of a TIFF, frames of an APNG); only
        the first is read.
    """

    path: Path
    format: str
    bit_depth: int
    gray: bool
    alpha: np.ndarray | None
    orientation: int
    width: int
    height: int
    frames: int = 1


def format_from_suffix(path: str | Path) -> str:
    """The format a file name's suffix names; ValueError lists the valid suffixes."""
    suffix = Path(path).suffix.lower()
    if suffix not in IMAGE_SUFFIXES:
        valid = ", ".join(sorted(IMAGE_SUFFIXES))
        raise ValueError(f"{path}: unknown image suffix {suffix or '(none)'!r}; valid: {valid}")
    return IMAGE_SUFFIXES[suffix]


# ----------------------------------------------------------------------------- reading


def read_image(path: str | Path, *, max_pixels: int = DEFAULT_MAX_PIXELS, allow_corrupt: bool = False) -> np.ndarray:
    """Read an image file as RGB ``(H, W, 3)``: uint8, or float32 0..1 for 16-bit and float files.

    Raises
    ------
    ImageReadError
        Missing, not a regular file, empty, not an image, truncated or corrupt, or over
        ``max_pixels``; the message names the file and the reason.
    """
    return read_image_with_meta(path, max_pixels=max_pixels, allow_corrupt=allow_corrupt)[0]


def read_image_with_meta(
    path: str | Path,
    *,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    allow_corrupt: bool = False,
    check_size: Callable[[int, int], None] | None = None,
) -> tuple[np.ndarray, ImageMeta]:
    """Read an image file as RGB, with what else the file held (see :class:`ImageMeta`).

    Parameters
    ----------
    path : str or Path
        A JPEG, PNG, TIFF, BMP or WebP file (recognised by its signature, not its name).
        Only regular files are read: a FIFO, device or socket is refused without being
        opened, and so is a file larger than :func:`max_file_bytes` of ``max_pixels``.
    max_pixels : int
        Refuse images with more pixels than this, read from the header before decoding.
    allow_corrupt : bool
        Decode a JPEG whose entropy-coded data libjpeg reports as corrupt (it fills
        what it cannot decode) instead of refusing it.
    check_size : callable, optional
        ``check_size(width, height)`` is called with the header's size before decoding;
        a ``ValueError`` it raises becomes the ``ImageReadError`` (its text the reason).

    Returns
    -------
    rgb : ndarray
        ``(H, W, 3)`` uint8 (8-bit file) or float32 in 0..1 (16-bit or float file), upright.
    meta : ImageMeta

    Raises
    ------
    ImageReadError
        One line naming the file and the reason.
    """
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, (int, np.integer)) or max_pixels < 1:
        raise ValueError(f"max_pixels must be a positive integer, got {max_pixels!r}")
    path = Path(path)
    data = _read_regular_file(path, max_file_bytes(max_pixels), max_pixels)
    if not data:
        raise ImageReadError(path, "is empty (0 bytes)")

    fmt = _sniff_format(data)
    if fmt is None:
        raise ImageReadError(path, "not a recognised image (expected JPEG, PNG, TIFF, BMP or WebP)")
    width, height = _check_structure(path, fmt, data)
    if width < 1 or height < 1:
        raise ImageReadError(path, f"{fmt.upper()} header gives an empty size {width}x{height}")
    if width * height > max_pixels:
        raise ImageReadError(
            path, f"{width}x{height} = {width * height:,} pixels is over the limit of {max_pixels:,} (--max-pixels)"
        )
    if check_size is not None:
        try:
            check_size(width, height)
        except ValueError as exc:
            raise ImageReadError(path, str(exc)) from None

    decoded = None
    if fmt == "tiff":
        decoded = _tiff_rgba8(path, data)
    elif fmt == "jpeg":
        decoded = _decode_jpeg(path, data, allow_corrupt=allow_corrupt)
    if decoded is None:
        decoded = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if decoded is None:
        raise ImageReadError(path, f"{fmt.upper()} data could not be decoded (corrupt or unsupported)")
    if decoded.shape[0] != height or decoded.shape[1] != width:
        raise ImageReadError(
            path, f"decoded size {decoded.shape[1]}x{decoded.shape[0]} differs from the header's {width}x{height}"
        )
    rgb, alpha, gray, bit_depth = _split_channels(path, decoded)
    if fmt == "png" and data[25] in (0, 4):  # IHDR colour type: gray, gray + alpha
        gray = True

    orientation = _exif_orientation(data) if _may_have_exif(fmt, data) else 1
    if orientation != 1:
        rgb = np.ascontiguousarray(apply_orientation(rgb, orientation))
        if alpha is not None:
            alpha = np.ascontiguousarray(apply_orientation(alpha, orientation))
    meta = ImageMeta(
        path=path,
        format=fmt,
        bit_depth=bit_depth,
        gray=gray,
        alpha=alpha,
        orientation=orientation,
        width=int(rgb.shape[1]),
        height=int(rgb.shape[0]),
        frames=_frame_count(fmt, data),
    )
    return rgb, meta


#: What ``stat`` calls each kind of file that is not a regular file, for the message.
_FILE_KINDS = (
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISDIR, "a folder"),
)


def file_kind(mode: int) -> str | None:
    """What a file that is not a regular file is, from its ``st_mode`` (``"a FIFO (named
    pipe)"``, ``"a character device"`` ...); None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    return next((name for test, name in _FILE_KINDS if test(mode)), "not a regular file")


def _read_regular_file(path: Path, max_bytes: int, max_pixels: int) -> bytes:
    """The bytes of a regular file, at most ``max_bytes``; anything else is refused.

    The kind is checked with ``stat`` before opening (opening a FIFO blocks until a
    writer comes, a device may be endless), then again on the open descriptor, which is
    opened non-blocking so that a file swapped for a FIFO in between cannot hang us.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise ImageReadError(path, f"is a symbolic link to a missing file ({os.readlink(path)})") from None
        raise ImageReadError(path, "no such file") from None
    except OSError as exc:
        raise ImageReadError(path, f"cannot be read ({exc.strerror or exc})") from None
    kind = file_kind(st.st_mode)
    if kind == "a folder":
        raise ImageReadError(path, "is a folder, not an image file")
    if kind is not None:
        raise ImageReadError(path, f"is {kind}, not a regular file")
    too_big = f"more than an image of {max_pixels:,} pixels can take ({max_bytes:,}; --max-pixels)"
    if st.st_size > max_bytes:
        raise ImageReadError(path, f"is {st.st_size:,} bytes, {too_big}")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ImageReadError(path, f"cannot be read ({exc.strerror or exc})") from None
    try:
        kind = file_kind(os.fstat(fd).st_mode)
        if kind is not None:
            raise ImageReadError(path, f"is {kind}, not a regular file")
        chunks = []
        left = max_bytes + 1  # one more than allowed: a file that grew is seen as too big
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 24))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    except OSError as exc:
        raise ImageReadError(path, f"cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > max_bytes:
        raise ImageReadError(path, f"is over {max_bytes:,} bytes, {too_big}")
    return data


def _decode_jpeg(path: Path, data: bytes, *, allow_corrupt: bool) -> np.ndarray | None:
    """JPEG decoded by libjpeg-turbo (simplejpeg) as BGR or gray; None for CMYK/YCCK,
    which OpenCV converts (after the same strict check here).

    libjpeg treats damaged entropy-coded data (a bit flip desynchronises the Huffman
    codes) as a warning: it fills what it cannot decode and prints "Corrupt JPEG data"
    to stderr, which OpenCV passes over. simplejpeg's ``strict`` mode turns those
    warnings into a ValueError with libjpeg's text, the reason named here. Its pixels
    equal OpenCV's (both are libjpeg-turbo with the same DCT and upsampling).
    """
    import simplejpeg

    def decode(strict: bool) -> np.ndarray | None:
        colorspace = simplejpeg.decode_jpeg_header(data)[2]
        if colorspace in ("CMYK", "YCCK"):
            simplejpeg.decode_jpeg(data, colorspace="CMYK", strict=strict)
            return None
        return simplejpeg.decode_jpeg(data, colorspace="GRAY" if colorspace == "Gray" else "BGR", strict=strict)

    def why(exc: ValueError) -> str:
        return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__

    try:
        return decode(strict=not allow_corrupt)
    except ValueError as exc:
        reason = why(exc)
    if not allow_corrupt:
        try:  # a warning (damaged data, filled in) or a fatal error (no image at all)?
            decode(strict=False)
        except ValueError as exc:
            reason = why(exc)
        else:
            raise ImageReadError(path, f"corrupt JPEG data ({reason}); --allow-corrupt decodes it anyway")
    raise ImageReadError(path, f"corrupt JPEG ({reason})")


def _webp_frames(data: bytes) -> int:
    """ANMF (animation frame) chunks among the RIFF chunks of a WebP file."""
    count, pos = 0, 12
    while pos + 8 <= len(data):
        (size,) = struct.unpack("<I", data[pos + 4 : pos + 8])
        count += data[pos : pos + 4] == b"ANMF"
        pos += 8 + size + (size & 1)  # chunks are padded to an even size
    return count


def _frame_count(fmt: str, data: bytes) -> int:
    """Frames in the file: an APNG's acTL count, a TIFF's pages, an animated WebP's
    ANMF chunks; 1 for everything else."""
    if fmt == "webp":
        return max(1, _webp_frames(data))
    if fmt == "png":
        idat = data.find(b"IDAT", 8)
        at = data.find(b"acTL", 8, len(data) if idat == -1 else idat)  # acTL comes before the first IDAT
        if at != -1 and len(data) >= at + 8:
            return max(1, struct.unpack(">I", data[at + 4 : at + 8])[0])
        return 1
    if fmt == "tiff":
        try:
            return int(_with_pillow(data, lambda im: getattr(im, "n_frames", 1)))
        except Exception:  # noqa: BLE001 - a page count we cannot read: the first page was read
            return 1
    return 1


def _sniff_format(data: bytes) -> str | None:
    """The format from the file signature, or None."""
    if data[:3] == b"\xff\xd8\xff":
        return "jpeg"
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return "png"
    if data[:4] in (b"II*\x00", b"MM\x00*"):
        return "tiff"
    if data[:2] == b"BM":
        return "bmp"
    if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        return "webp"
    return None


def _check_structure(path: Path, fmt: str, data: bytes) -> tuple[int, int]:
    """Walk the container, raise on truncation, return ``(width, height)`` from the header."""
    if fmt == "jpeg":
        return _jpeg_structure(path, data)
    if fmt == "png":
        return _png_structure(path, data)
    if fmt == "bmp":
        return _bmp_structure(path, data)
    if fmt == "webp":
        return _webp_structure(path, data)
    return _tiff_size(path, data)


#: A marker inside entropy-coded JPEG data: 0xFF followed by neither a stuffed 0x00
#: nor a restart marker RST0..RST7 (ITU-T T.81, B.1.1.5 and F.1.2.3).
_JPEG_MARKER_IN_SCAN = re.compile(rb"\xff[^\x00\xd0-\xd7]")
#: Start-of-frame markers SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC) (T.81, Table B.1).
_JPEG_SOF = frozenset(range(0xC0, 0xD0)) - {0xC4, 0xC8, 0xCC}


def _jpeg_structure(path: Path, data: bytes) -> tuple[int, int]:
    """Walk JPEG markers (ITU-T T.81 Annex B) from SOI to EOI.

    Length-delimited segments (APPn, with any embedded EXIF thumbnail, DQT, DHT, SOFn)
    are skipped by their lengths; after each SOS the entropy-coded data runs to the next
    marker. A file that ends before EOI is truncated: libjpeg would fill the rest grey.
    """
    n = len(data)
    pos = 2
    size: tuple[int, int] | None = None
    while True:
        if pos >= n:
            raise ImageReadError(path, "truncated JPEG (the data ends before the EOI marker)")
        if data[pos] != 0xFF:
            raise ImageReadError(path, f"corrupt JPEG (no marker at byte {pos})")
        marker = data[pos + 1] if pos + 1 < n else None
        if marker is None:
            raise ImageReadError(path, "truncated JPEG (the data ends inside a marker)")
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        if marker == 0xD9:  # EOI
            break
        if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:  # TEM, SOI, RSTn: no length
            pos += 2
            continue
        if pos + 4 > n:
            raise ImageReadError(path, "truncated JPEG (the data ends inside a segment header)")
        (length,) = struct.unpack(">H", data[pos + 2 : pos + 4])
        end = pos + 2 + length
        if length < 2 or end > n:
            raise ImageReadError(path, f"truncated JPEG (segment 0xFF{marker:02X} runs past the end of the file)")
        if marker in _JPEG_SOF and size is None and length >= 7:
            height, width = struct.unpack(">HH", data[pos + 5 : pos + 9])
            size = (width, height)
        pos = end
        if marker == 0xDA:  # SOS: entropy-coded data follows, up to the next marker
            found = _JPEG_MARKER_IN_SCAN.search(data, pos)
            if found is None:
                raise ImageReadError(path, "truncated JPEG (the image data ends without an EOI marker)")
            pos = found.start()
    if size is None:
        raise ImageReadError(path, "corrupt JPEG (no start-of-frame header)")
    return size


def _png_structure(path: Path, data: bytes) -> tuple[int, int]:
    """Walk PNG chunks (ISO/IEC 15948, 5.3) checking each CRC, up to IEND."""
    n = len(data)
    view = memoryview(data)
    pos = 8
    size: tuple[int, int] | None = None
    while True:
        if pos + 8 > n:
            raise ImageReadError(path, "truncated PNG (the data ends before the IEND chunk)")
        length, ctype = struct.unpack(">I4s", data[pos : pos + 8])
        end = pos + 12 + length
        if end > n:
            raise ImageReadError(
                path, f"truncated PNG (chunk {ctype.decode('latin-1')!r} runs past the end of the file)"
            )
        (crc,) = struct.unpack(">I", data[pos + 8 + length : end])
        if zlib.crc32(view[pos + 4 : pos + 8 + length]) != crc:
            raise ImageReadError(path, f"corrupt PNG (CRC mismatch in chunk {ctype.decode('latin-1')!r})")
        if ctype == b"IHDR" and length >= 8:
            size = struct.unpack(">II", data[pos + 8 : pos + 16])
        if ctype == b"IEND":
            break
        pos = end
    if size is None:
        raise ImageReadError(path, "corrupt PNG (no IHDR chunk)")
    return size


def _bmp_structure(path: Path, data: bytes) -> tuple[int, int]:
    """BMP: file size declared in BITMAPFILEHEADER against the real size; size from the DIB header."""
    if len(data) < 26:
        raise ImageReadError(path, "truncated BMP (shorter than its headers)")
    (declared,) = struct.unpack("<I", data[2:6])
    if declared and len(data) < declared:
        raise ImageReadError(path, f"truncated BMP ({len(data)} bytes of the {declared} its header declares)")
    (dib,) = struct.unpack("<I", data[14:18])
    if dib == 12:  # BITMAPCOREHEADER
        width, height = struct.unpack("<HH", data[18:22])
    else:
        width, height = struct.unpack("<ii", data[18:26])
    return abs(int(width)), abs(int(height))


def _webp_structure(path: Path, data: bytes) -> tuple[int, int]:
    """WebP: RIFF size against the real size; canvas size from VP8 / VP8L / VP8X."""
    (riff,) = struct.unpack("<I", data[4:8])
    if len(data) < riff + 8 or len(data) < 30:
        raise ImageReadError(path, f"truncated WebP ({len(data)} bytes of the {riff + 8} its header declares)")
    chunk = data[12:16]
    if chunk == b"VP8 ":
        width, height = struct.unpack("<HH", data[26:30])
        return width & 0x3FFF, height & 0x3FFF
    if chunk == b"VP8L":
        (bits,) = struct.unpack("<I", data[21:25])
        return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
    if chunk == b"VP8X":
        width = int.from_bytes(data[24:27], "little") + 1
        height = int.from_bytes(data[27:30], "little") + 1
        return width, height
    raise ImageReadError(path, f"corrupt WebP (unknown first chunk {chunk!r})")


def _with_pillow(data: bytes, fn):
    """Run ``fn(pil_image)`` on the file opened by Pillow (lazily: header first).

    Pillow's warnings (a corrupt EXIF or TIFF directory) are raised as errors here so
    that the caller can name the file; its decompression-bomb warning is silenced
    because our own ``max_pixels`` check replaces it. The warnings filter is changed only
    inside a lock, so threads of this module do not race on it.
    """
    from PIL import Image

    with _PIL_LOCK, warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        with Image.open(io.BytesIO(data)) as im:
            return fn(im)


def _tiff_size(path: Path, data: bytes) -> tuple[int, int]:
    """TIFF: size from the first IFD, read by Pillow (header only), or from the IFD's
    ImageWidth / ImageLength tags where Pillow does not know the layout (float RGB)."""
    from PIL import Image, UnidentifiedImageError

    try:
        return _with_pillow(data, lambda im: im.size)
    except Image.DecompressionBombError as exc:
        raise ImageReadError(path, f"over Pillow's decompression-bomb limit ({exc})") from None
    except UnidentifiedImageError:
        size = _tiff_ifd_size(data)
        if size is None:
            raise ImageReadError(path, "corrupt TIFF header (no ImageWidth and ImageLength in its first IFD)") from None
        return size
    except (OSError, SyntaxError, ValueError, Warning) as exc:
        raise ImageReadError(path, f"corrupt TIFF header ({exc})") from None


#: TIFF 6.0 tags ImageWidth and ImageLength, and the field types SHORT and LONG.
_TIFF_WIDTH, _TIFF_LENGTH = 256, 257
_TIFF_SHORT, _TIFF_LONG = 3, 4


def _tiff_ifd_size(data: bytes) -> tuple[int, int] | None:
    """``(width, height)`` from the first IFD of a TIFF (TIFF 6.0, section 2), or None."""
    order = "<" if data[:2] == b"II" else ">"
    try:
        (ifd,) = struct.unpack(order + "I", data[4:8])
        (count,) = struct.unpack(order + "H", data[ifd : ifd + 2])
        found: dict[int, int] = {}
        for i in range(count):
            entry = data[ifd + 2 + 12 * i : ifd + 14 + 12 * i]
            tag, kind = struct.unpack(order + "HH", entry[:4])
            if tag in (_TIFF_WIDTH, _TIFF_LENGTH) and kind in (_TIFF_SHORT, _TIFF_LONG):
                found[tag] = struct.unpack(
                    order + ("H" if kind == _TIFF_SHORT else "I"), entry[8 : 10 if kind == _TIFF_SHORT else 12]
                )[0]
    except struct.error:
        return None
    if len(found) != 2:
        return None
    return found[_TIFF_WIDTH], found[_TIFF_LENGTH]


def _tiff_rgba8(path: Path, data: bytes) -> np.ndarray | None:
    """8-bit RGBA TIFF decoded by Pillow, as BGRA; None for every other TIFF.

    OpenCV reads RGBA TIFFs through libtiff's RGBA interface, which premultiplies the
    colour by an unassociated alpha (ExtraSamples = 2, as Pillow and most tools write
    it): the colour would not come back as stored. Pillow returns the stored samples.
    """
    from PIL import UnidentifiedImageError

    try:
        rgba = _with_pillow(data, lambda im: np.asarray(im.convert("RGBA")) if im.mode == "RGBA" else None)
    except UnidentifiedImageError:  # a layout Pillow does not read (float RGB): OpenCV's
        return None
    except (OSError, SyntaxError, ValueError, Warning) as exc:
        raise ImageReadError(path, f"TIFF data could not be decoded ({exc})") from None
    return None if rgba is None else np.ascontiguousarray(rgba[:, :, [2, 1, 0, 3]])


#: Where each format keeps EXIF: the marker to look for before asking Pillow (which, for
#: PNG and WebP, decodes the whole image to find a late eXIf chunk).
_EXIF_MARKERS = {"jpeg": b"Exif\x00\x00", "png": b"eXIf", "webp": b"EXIF"}


def _may_have_exif(fmt: str, data: bytes) -> bool:
    if fmt == "tiff":
        return True
    marker = _EXIF_MARKERS.get(fmt)
    return marker is not None and marker in data


def _exif_orientation(data: bytes) -> int:
    """The EXIF Orientation tag (1..8), 1 when absent or unreadable."""
    try:
        value = _with_pillow(data, lambda im: im.getexif().get(_EXIF_ORIENTATION, 1))
    except Exception:  # noqa: BLE001 - EXIF is optional; a broken EXIF block means "upright"
        return 1
    return int(value) if value in range(1, 9) else 1


def apply_orientation(image: np.ndarray, orientation: int) -> np.ndarray:
    """Turn an image stored with EXIF ``orientation`` upright (a view where possible).

    The eight values of EXIF 2.32 tag 0x0112: 1 upright, 2 mirrored left-right, 3 turned
    180 degrees, 4 mirrored top-bottom, 5 transposed, 6 needs 90 degrees clockwise, 7
    transverse, 8 needs 90 degrees counter-clockwise.
    """
    if orientation == 1:
        return image
    if orientation == 2:
        return image[:, ::-1]
    if orientation == 3:
        return image[::-1, ::-1]
    if orientation == 4:
        return image[::-1]
    if orientation == 5:
        return np.swapaxes(image, 0, 1)
    if orientation == 6:
        return np.rot90(image, k=-1)
    if orientation == 7:
        return np.rot90(image, k=-1)[::-1]
    if orientation == 8:
        return np.rot90(image, k=1)
    raise ValueError(f"orientation must be an EXIF value 1..8, got {orientation!r}")


def _split_channels(path: Path, decoded: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, bool, int]:
    """OpenCV's BGR(A)/gray uint8/uint16/float -> (RGB in the contract, alpha, gray, bit depth).

    Float samples (a float32 or float64 TIFF) are read as float32 when they lie in 0..1,
    the contract's float range; anything else (HDR values, NaN) is refused, not clipped.
    """
    if decoded.dtype == np.uint8:
        bit_depth = 8
    elif decoded.dtype == np.uint16:
        bit_depth = 16
    elif decoded.dtype in (np.float32, np.float64):
        bit_depth = 32
        name = f"{decoded.dtype}"
        decoded = decoded.astype(np.float32, copy=False)
        if not np.isfinite(decoded).all():
            raise ImageReadError(path, f"{name} TIFF holds NaN or infinite samples; float images are read within 0..1")
        lo, hi = float(decoded.min()), float(decoded.max())
        if lo < 0.0 or hi > 1.0:
            raise ImageReadError(
                path, f"{name} TIFF samples span {lo:.4g}..{hi:.4g}; float images are read only within 0..1"
            )
    else:
        raise ImageReadError(
            path, f"unsupported sample type {decoded.dtype} (8- and 16-bit integer and 0..1 float images are read)"
        )
    alpha = None
    gray = False
    if decoded.ndim == 2:
        gray = True
        rgb = np.repeat(decoded[:, :, None], 3, axis=2)
    elif decoded.shape[2] == 1:
        gray = True
        rgb = np.repeat(decoded, 3, axis=2)
    elif decoded.shape[2] == 3:
        rgb = cv2.cvtColor(decoded, cv2.COLOR_BGR2RGB)
    elif decoded.shape[2] == 4:
        alpha = np.ascontiguousarray(decoded[:, :, 3])
        rgb = cv2.cvtColor(decoded, cv2.COLOR_BGRA2RGB)
    else:
        raise ImageReadError(path, f"unsupported channel count {decoded.shape[2]}")
    if bit_depth == 16:
        rgb = rgb.astype(np.float32) * np.float32(1.0 / 65535.0)
    return rgb, alpha, gray, bit_depth


# ----------------------------------------------------------------------------- writing


def write_image(
    path: str | Path,
    image: np.ndarray,
    *,
    meta: ImageMeta | None = None,
    bit_depth: int | None = None,
    alpha: np.ndarray | None = None,
    quality: int | None = None,
) -> Path:
    """Write an RGB ``(H, W, 3)`` or gray ``(H, W)`` image atomically.

    The format comes from the suffix of ``path``. The file is written to a temporary
    file in the same folder and renamed over ``path`` (``os.replace``), so a reader never
    sees half a file.

    Parameters
    ----------
    path : str or Path
        Destination; its folder is created. Suffix ``.jpg .jpeg .png .tif .tiff .bmp .webp``.
    image : ndarray
        uint8 0..255 or float 0..1, ``(H, W, 3)`` RGB or ``(H, W)`` gray.
    meta : ImageMeta, optional
        From :func:`read_image_with_meta`: its bit depth and alpha are used unless given here.
    bit_depth : {8, 16, 32}, optional
        Bits per sample, 32 being float32 samples (TIFF only). Default: ``meta.bit_depth``;
        without meta, 16 for a float image going to PNG/TIFF (so a 16-bit source survives
        a round trip), else 8.
    alpha : ndarray, optional
        ``(H, W)`` alpha (uint8, uint16 or float 0..1), written as stored at the output
        bit depth. Default: ``meta.alpha``.
    quality : int, optional
        JPEG / WebP quality 1..100 (default 95).

    Returns
    -------
    Path

    Raises
    ------
    ImageWriteError
        Unknown suffix, a bit depth or alpha the format cannot hold, or the encoder failed.
    """
    path = Path(path)
    try:
        fmt = format_from_suffix(path)
    except ValueError as exc:
        raise ImageWriteError(path, str(exc).split(": ", 1)[1]) from None
    check_image(image, name=f"image for {path.name}")

    if bit_depth is None:
        if meta is not None:
            bit_depth = meta.bit_depth
        else:
            bit_depth = 16 if image.dtype != np.uint8 and fmt in _SIXTEEN_BIT_FORMATS else 8
    if bit_depth not in (8, 16, 32):
        raise ImageWriteError(path, f"bit_depth must be 8, 16 or 32 (float, TIFF only), got {bit_depth!r}")
    if bit_depth == 32 and fmt != "tiff":
        raise ImageWriteError(path, f"{fmt.upper()} cannot hold float samples; use .tif, or bit_depth=8 or 16")
    if bit_depth == 16 and fmt not in _SIXTEEN_BIT_FORMATS:
        raise ImageWriteError(path, f"{fmt.upper()} cannot hold 16 bits per sample; use .png or .tif, or bit_depth=8")
    if alpha is None and meta is not None:
        alpha = meta.alpha
    if alpha is not None:
        if fmt not in _ALPHA_FORMATS:
            raise ImageWriteError(path, f"{fmt.upper()} cannot hold an alpha channel; use .png, .tif or .webp")
        if alpha.shape != image.shape[:2]:
            raise ImageWriteError(path, f"alpha shape {alpha.shape} does not match the image's {image.shape[:2]}")

    pixels = _to_depth(image, bit_depth)
    if pixels.ndim == 3:
        code = cv2.COLOR_RGB2BGR
        if alpha is not None:
            pixels = np.dstack([pixels, _to_depth(alpha, bit_depth)])
            code = cv2.COLOR_RGBA2BGRA
        pixels = cv2.cvtColor(np.ascontiguousarray(pixels), code)
    elif alpha is not None:
        pixels = cv2.cvtColor(np.dstack([pixels, pixels, pixels, _to_depth(alpha, bit_depth)]), cv2.COLOR_RGBA2BGRA)

    q = DEFAULT_QUALITY if quality is None else quality
    if isinstance(q, bool) or not isinstance(q, (int, np.integer)) or not 1 <= q <= 100:
        raise ImageWriteError(path, f"quality must be an integer 1..100, got {quality!r}")
    params: list[int] = []
    if fmt == "jpeg":
        params = [cv2.IMWRITE_JPEG_QUALITY, int(q)]
    elif fmt == "webp":
        params = [cv2.IMWRITE_WEBP_QUALITY, int(q)]
    try:
        ok, buf = cv2.imencode(path.suffix.lower(), np.ascontiguousarray(pixels), params)
    except cv2.error as exc:
        raise ImageWriteError(path, f"{fmt.upper()} encoder failed ({str(exc).strip().splitlines()[-1]})") from None
    if not ok:
        raise ImageWriteError(path, f"{fmt.upper()} encoder failed")

    path.parent.mkdir(parents=True, exist_ok=True)
    mode = replacement_mode(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(buf.tobytes())
            os.fchmod(fh.fileno(), mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


_UMASK_LOCK = threading.Lock()


def _current_umask() -> int:
    """The process umask, read without changing it where Linux exposes it."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _UMASK_LOCK:  # elsewhere: set and restore (process-wide, so serialised)
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def replacement_mode(path: Path) -> int:
    """Permission bits for a file written atomically over ``path``.

    ``tempfile.mkstemp`` creates its file with mode 0600, so a renamed temporary would
    leave every output readable by its owner only. An existing file keeps its mode; a new
    one gets what ``open()`` would give it: ``0o666 & ~umask``.
    """
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        return 0o666 & ~_current_umask()


def _to_depth(values: np.ndarray, bit_depth: int) -> np.ndarray:
    """uint8 / uint16 / float 0..1 samples -> uint8 or uint16 (``rint``, clipped), or
    float32 0..1 for ``bit_depth`` 32."""
    if bit_depth == 32:
        if values.dtype == np.uint8:
            return values.astype(np.float32) / np.float32(255.0)
        if values.dtype == np.uint16:
            return values.astype(np.float32) / np.float32(65535.0)
        return np.clip(values, 0.0, 1.0).astype(np.float32)
    if bit_depth == 8:
        if values.dtype == np.uint16:
            return np.rint(values / float(_U8_TO_U16)).astype(np.uint8)
        return to_uint8(values)
    if values.dtype == np.uint16:
        return values
    if values.dtype == np.uint8:
        return values.astype(np.uint16) * np.uint16(_U8_TO_U16)
    return np.clip(np.rint(values * 65535.0), 0, 65535).astype(np.uint16)
