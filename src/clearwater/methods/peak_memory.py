"""Peak memory of each method, per pixel: what ``clearwater enhance --max-memory`` checks
before decoding an image.

Measured by ``benchmarks/bench_peak_memory.py``: each method in a fresh process, warmed
up on a 64x64 frame, then the growth of the peak resident set while it enhances a 9
megapixel uint8 frame (fast path) or a 4 megapixel float32 frame (reference path, which
16-bit and float files take), divided by the pixels. The input frame is included. Memory
grows with the pixel count in every method (their grids and pyramids are fractions of
the frame), so bytes per pixel times pixels is the estimate; rounded up to whole bytes.
Measured on the project's 2-core x86-64 Linux machine with numba's threads at their
default; fusion2018's 127 bytes a pixel agrees with the 12.3 GB that a 100-megapixel
image was seen to take.
"""

from __future__ import annotations

__all__ = ["PEAK_BYTES_PER_PIXEL", "peak_bytes"]

#: method name -> (fast path, reference path) peak bytes per pixel, measured as above.
PEAK_BYTES_PER_PIXEL: dict[str, tuple[int, int]] = {
    "clearwater": (10, 190),
    "rajesh2019": (8, 220),
    "rajesh2019-clahe": (170, 284),
    "colour-correction": (6, 159),
    "dcp": (8, 172),
    "identity": (8, 73),
    "gray-world": (8, 85),
    "white-patch": (8, 85),
    "shades-of-gray": (51, 85),
    "simplest-color-balance": (12, 73),
    "histogram-equalization": (11, 37),
    "clahe-rgb": (8, 37),
    "clahe-lab": (10, 37),
    "clahe-mix": (71, 83),
    "icm": (64, 164),
    "ucm": (64, 165),
    "lab-gray-world": (55, 141),
    "rghs": (55, 68),
    "msrcr": (76, 204),
    "retinex-fu2014": (55, 196),
    "zhang2017": (68, 181),
    "fusion2012": (133, 287),
    "fusion2018": (127, 263),
    "udcp": (65, 149),
    "red-channel-prior": (113, 132),
    "ibla": (95, 221),
    "ulap": (85, 101),
}

#: For a method not measured yet: the largest of the measured factors.
_UNMEASURED = (max(v[0] for v in PEAK_BYTES_PER_PIXEL.values()), max(v[1] for v in PEAK_BYTES_PER_PIXEL.values()))


def peak_bytes(method: str, pixels: int, *, reference: bool = False) -> int:
    """Estimated peak memory (bytes) of enhancing an image of ``pixels`` pixels with
    ``method``, on the fast path or (``reference=True``) the float64 reference path."""
    fast, ref = PEAK_BYTES_PER_PIXEL.get(method, _UNMEASURED)
    return int(pixels) * (ref if reference else fast)
