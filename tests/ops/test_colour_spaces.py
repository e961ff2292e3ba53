"""Colour spaces against colour-science and by round trips."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from clearwater.ops import colour_spaces as cs

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour


RNG = np.random.default_rng(7)


def test_srgb_curve_matches_colour_science():
    v = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(cs.srgb_to_linear(v), colour.models.eotf_sRGB(v), rtol=0, atol=1e-12)
    np.testing.assert_allclose(cs.linear_to_srgb(v), colour.models.eotf_inverse_sRGB(v), rtol=0, atol=1e-12)


def test_srgb_curve_round_trip():
    v = RNG.random((40, 30, 3))
    np.testing.assert_allclose(cs.linear_to_srgb(cs.srgb_to_linear(v)), v, atol=1e-12)


def test_rgb_to_xyz_matches_colour_science_srgb():
    # colour derives its matrix from the primaries (7 digits); IEC rounds it to 4: atol 2e-4.
    rgb = RNG.random((100, 3))
    ours = cs.rgb_to_xyz(rgb)
    ref = colour.RGB_to_XYZ(rgb, colour.RGB_COLOURSPACES["sRGB"], apply_cctf_decoding=False)
    np.testing.assert_allclose(ours, ref, atol=2e-4)


def test_xyz_rgb_round_trip_nd():
    rgb = RNG.random((5, 7, 3))
    np.testing.assert_allclose(cs.xyz_to_rgb(cs.rgb_to_xyz(rgb)), rgb, atol=1e-12)


def test_white_d65_is_known_value():
    np.testing.assert_allclose(cs.WHITE_D65_XYZ, [0.9505, 1.0000, 1.0890], atol=1e-4)


@pytest.mark.parametrize(
    "name, colour_name",
    # CIECAM97s adopted the Bradford coefficients (CIE 131-1998); colour-science prints its
    # CMCCAT97 transposed, so the CIECAM97s matrix is checked against its Bradford.
    [("hpe-d65", "Von Kries"), ("bradford", "Bradford"), ("cat02", "CAT02"), ("ciecam97s", "Bradford")],
)
def test_lms_matrices_match_colour_science(name, colour_name):
    np.testing.assert_allclose(
        cs.lms_matrix(name), colour.adaptation.CHROMATIC_ADAPTATION_TRANSFORMS[colour_name], atol=1e-4
    )


def test_thesis_matrix_is_equal_energy_hpe():
    # HPE normalised to illuminant E maps X = Y = Z = 1 to L = M = S = 1 (to the 4 digits printed).
    np.testing.assert_allclose(cs.LMS_VON_KRIES_RAJESH2019 @ np.ones(3), np.ones(3), atol=1e-3)


@pytest.mark.parametrize("cat", list(cs.LMS_MATRICES))
def test_lms_round_trip(cat):
    xyz = RNG.random((10, 3))
    np.testing.assert_allclose(cs.lms_to_xyz(cs.xyz_to_lms(xyz, cat=cat), cat=cat), xyz, atol=1e-12)


def test_unknown_cat_names_the_valid_ones():
    with pytest.raises(ValueError, match="cat must be one of rajesh2019"):
        cs.lms_matrix("vonkries")


def test_wrong_last_axis_raises():
    with pytest.raises(ValueError, match="xyz must have a last axis of length 3"):
        cs.xyz_to_rgb(np.zeros((4, 4)))


def test_lab_matches_colour_science():
    xyz = RNG.random((200, 3)) * [0.95, 1.0, 1.09]
    xyz[:5] *= 0.001  # the linear segment near black
    ref = colour.XYZ_to_Lab(xyz, colour.XYZ_to_xy(cs.WHITE_D65_XYZ))
    np.testing.assert_allclose(cs.xyz_to_lab(xyz), ref, atol=1e-9)


def test_lab_round_trip_and_known_white():
    rgb = RNG.random((6, 4, 3))
    np.testing.assert_allclose(cs.lab_to_srgb(cs.srgb_to_lab(rgb)), rgb, atol=1e-10)
    np.testing.assert_allclose(cs.srgb_to_lab(np.ones(3)), [100.0, 0.0, 0.0], atol=1e-10)
