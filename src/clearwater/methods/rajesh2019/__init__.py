"""The thesis pipeline (V. Rajesh, "Image Enhancement for Underwater Mining
Applications", MSc thesis, ISEP / LSA, 2019) and its parts.

``rajesh2019``
    contrast stretch (Eq. 6.1) -> unsharp mask -> dark channel prior dehazing with a
    guided-filter transmission -> von Kries adaptation in LMS (Eq. 6.2) -> optional
    simple colour balance.
``rajesh2019-clahe``
    the same, with CLAHE on L* of L*a*b* as the colour correction instead (CLAHE with a
    continuous transfer function, :func:`~clearwater.ops.clahe.clahe_lab_continuous`,
    in both paths; its fast path is fast up to the CLAHE, which runs in numpy).
``colour-correction``
    the thesis' real-time step alone: von Kries adaptation in LMS (+ optional balance).

Global statistics (what a stream smooths): the per-channel stretch limits, the
atmospheric light A and the white of the adaptation. They are defined on the
*stretched* frame, before sharpening: A from its dark channel, the white from its
dehazed version (sharpening is local and leaves both global colours alone, and this
lets the fast path estimate them from a small grid without sharpening twice).

The white (the thesis does not say which it adapts from): gray world by default,
the mean of the dehazed frame's sRGB values (Buchsbaum 1980), decoded to linear light. It is robust to the
lamp hot spots of a robot's own lights, which make white patch and high percentiles
pick the lamp colour. ``white-patch``, ``percentile`` and ``shades-of-gray`` are
options. The adaptation keeps the luminance of the estimated white and maps its
chromaticity to D65 (:func:`~clearwater.ops.chromatic_adaptation.matrix_rgb_adaptation`).

A is taken on the dark-channel grid in both paths (:func:`grid_atmospheric_light`): the
brightest ``top_fraction`` of the dark channel of the frame min-pooled onto blocks of
``s_d`` pixels (:func:`dark_grid_factor`), the mean of those blocks' colours. A
full-resolution A cost the fast path four reads of the frame; on the grid it comes
from the one read that also gives the limits.

Two paths compute the same method:

- ``reference``: float64 at full resolution (A on the grid, as defined above), plain
  numpy/OpenCV calls of :mod:`clearwater.ops`;
- ``estimate`` + ``render``: the fast path. uint8 at full resolution; the dark
  channel on the ``s_d`` grid, the transmission and guided-filter coefficients on the
  coarser grid ``s`` (MIN-pooled dark channel, area-pooled to ``s``; fast guided
  filter, He and Sun 2015, with the guide's variance inside each cell kept); the colour
  chain sRGB -> linear -> XYZ -> LMS -> adaptation -> XYZ -> linear -> sRGB folded
  into one 3x3 on linear light, applied with the recovery in one fused pass
  (:mod:`clearwater.ops.grid_dehaze`). Tested to >= 40 dB PSNR against ``reference``.

The modules: :mod:`.params` (parameters, constants, citation), :mod:`.white` (the white
the adaptation starts from), :mod:`.reference`, :mod:`.fast` (``estimate`` and
``render``: the thesis' stretch and unsharp mask in front of the grid dehazing of
:mod:`clearwater.ops.grid_dehaze`) and :mod:`.schedule` (``process``: one image on two
threads).
"""

from __future__ import annotations

from ...ops.grid_dehaze import dark_grid_factor, grid_atmospheric_light, grid_factor, grid_patch
from ..registry import Method
from .fast import WHITE_GRID, _estimate, _estimate_cc, _estimate_clahe, _render, _render_cc, _render_clahe
from .params import (
    CITATION,
    MIN_LIGHT,
    MIN_WHITE,
    P_BALANCE,
    P_CLAHE,
    P_DCP,
    P_SHARPEN,
    P_STRETCH,
    P_WHITE,
    THESIS_CLAHE_CLIP,
    THESIS_CLAHE_CLIP_OPENCV,
)
from .reference import _reference, _reference_cc, _reference_clahe
from .schedule import _process

__all__ = [
    "CITATION",
    "METHODS",
    "MIN_LIGHT",
    "MIN_WHITE",
    "P_BALANCE",
    "P_CLAHE",
    "P_DCP",
    "P_SHARPEN",
    "P_STRETCH",
    "P_WHITE",
    "THESIS_CLAHE_CLIP",
    "THESIS_CLAHE_CLIP_OPENCV",
    "WHITE_GRID",
    "dark_grid_factor",
    "grid_atmospheric_light",
    "grid_factor",
    "grid_patch",
]

METHODS = {
    "rajesh2019": Method(
        name="rajesh2019",
        summary=(
            "Thesis pipeline: stretch -> unsharp mask -> dark channel prior -> von Kries in LMS -> optional balance."
        ),
        citation=CITATION,
        params=P_STRETCH + P_SHARPEN + P_DCP + P_WHITE + P_BALANCE,
        render=_render,
        estimate=_estimate,
        reference=_reference,
        process=_process,
        family="thesis",
    ),
    "rajesh2019-clahe": Method(
        name="rajesh2019-clahe",
        summary=(
            "Thesis pipeline with CLAHE on L* of L*a*b* as the colour correction (stretch -> sharpen -> DCP -> CLAHE)."
        ),
        citation=CITATION
        + "; K. Zuiderveld, 'Contrast limited adaptive histogram equalization', Graphics Gems IV, 1994",
        params=P_STRETCH + P_SHARPEN + P_DCP + P_CLAHE,
        render=_render_clahe,
        estimate=_estimate_clahe,
        reference=_reference_clahe,
        family="thesis",
    ),
    "colour-correction": Method(
        name="colour-correction",
        summary=(
            "The thesis' real-time step alone: von Kries adaptation in LMS from an estimated white (+ optional "
            "balance)."
        ),
        citation="V. Rajesh, MSc thesis, ISEP/LSA, 2019 (Eq. 6.2); J. von Kries 1902; G. Buchsbaum 1980",
        params=P_WHITE + P_BALANCE,
        render=_render_cc,
        estimate=_estimate_cc,
        reference=_reference_cc,
        family="thesis",
    ),
}
