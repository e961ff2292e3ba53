"""Built-in scenes: shapes, determinism, and the colour chart's published patch values."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.synth.scenes import COLORCHECKER_SRGB, builtin_scenes, colour_chart, scene_distance_map, scene_names


def test_builtin_scenes_are_float32_rgb_in_range_and_deterministic():
    a = builtin_scenes((96, 64), seed=3)
    b = builtin_scenes((96, 64), seed=3)
    assert list(a) == scene_names() == ["mine-wall", "colour-chart", "tunnel"]
    for name, img in a.items():
        assert img.shape == (64, 96, 3) and img.dtype == np.float32
        assert 0.0 <= img.min() and img.max() <= 1.0
        np.testing.assert_array_equal(img, b[name])
        assert img.std() > 0.05, name  # textured, not flat
    assert not np.array_equal(a["mine-wall"], builtin_scenes((96, 64), seed=4)["mine-wall"])


def test_each_scene_has_a_positive_distance_map_of_its_size():
    for name in scene_names():
        d = scene_distance_map(name, (96, 64))
        assert d.shape == (64, 96) and d.min() > 0


def test_colour_chart_patch_centres_hold_the_published_values():
    w, h = 600, 400
    chart = colour_chart((w, h))
    gap, pw, ph = 0.06, (1 - 0.06 * 7) / 6, (1 - 0.06 * 5) / 4
    for i, (_, rgb) in enumerate(COLORCHECKER_SRGB):
        row, col = divmod(i, 6)
        x = int((gap + col * (pw + gap) + pw / 2) * w)
        y = int((gap + row * (ph + gap) + ph / 2) * h)
        np.testing.assert_allclose(chart[y, x], np.array(rgb) / 255.0, rtol=0, atol=1e-6)


def test_colour_chart_values_match_colour_science_measured_chart():
    """The 8-bit sRGB values agree with colour-science's measured ColorChecker24 (post-2014).

    Tolerance CIEDE2000 < 4: the published 8-bit values and the measured chart differ by
    batch-to-batch variation (about 1-3.5) and the clipping of out-of-gamut cyan.
    """
    colour = pytest.importorskip("colour")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cc = colour.CCS_COLOURCHECKERS["ColorChecker24 - After November 2014"]
        xyy = np.array(list(cc.data.values()))
        ref = colour.XYZ_to_sRGB(
            colour.xyY_to_XYZ(xyy), illuminant=cc.illuminant, chromatic_adaptation_transform="Bradford"
        )
        ours = np.array([v for _, v in COLORCHECKER_SRGB]) / 255.0
        lab_ours = colour.XYZ_to_Lab(colour.sRGB_to_XYZ(ours))
        lab_ref = colour.XYZ_to_Lab(colour.sRGB_to_XYZ(np.clip(ref, 0, 1)))
        de = colour.delta_E(lab_ours, lab_ref, method="CIE 2000")
    assert [n for n, _ in COLORCHECKER_SRGB] == [k.split(" (")[0] for k in cc.data]
    assert np.all(de < 4.0), de


def test_scene_errors_name_the_problem():
    with pytest.raises(ValueError, match=r"size must be at least 16x16, got \(8, 8\)"):
        builtin_scenes((8, 8))
    with pytest.raises(ValueError, match="unknown scene 'cave'; valid: mine-wall, colour-chart, tunnel"):
        scene_distance_map("cave")
