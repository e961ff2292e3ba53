"""The image formation model: attenuation on both lamp paths, inverse square, backscatter, noise."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.synth._srgb import linear_to_srgb, srgb_to_linear
from clearwater.synth.geometry import camera_rays, distance_map
from clearwater.synth.render import (
    AMBIENT_DEPTH_M,
    FULL_WELL_E,
    LIGHTS,
    READ_NOISE_E,
    VEIL_ALBEDO,
    render_underwater,
)
from clearwater.synth.water import WATER_TYPES

SIZE = (33, 25)  # odd: the centre pixel's ray is the optical axis
CY, CX = 12, 16


def _flat(value: float, size=SIZE) -> np.ndarray:
    return np.full((size[1], size[0], 3), value, np.float32)


def _lin(img: np.ndarray) -> np.ndarray:
    return srgb_to_linear(img.astype(np.float64))


def _render(value, depth, **kw):
    kw.setdefault("noise", 0.0)
    kw.setdefault("exposure", 1.0)
    kw.setdefault("fov_deg", 40.0)
    return render_underwater(_flat(value), depth, **kw)


def test_srgb_transfer_round_trips_and_matches_colour_science():
    v = np.linspace(0, 1, 101)
    np.testing.assert_allclose(linear_to_srgb(srgb_to_linear(v)), v, atol=1e-12)
    colour = pytest.importorskip("colour")
    np.testing.assert_allclose(srgb_to_linear(v), colour.models.eotf_sRGB(v), atol=1e-12)


def test_direct_signal_is_attenuated_on_lamp_and_camera_paths():
    """Doubling turbidity divides the direct signal by exp(-c (d + L)): both paths count."""
    depth = distance_map("wall", SIZE, distance=1.0, tilt_deg=0.0, fov_deg=40.0)
    water = "coastal-5C"

    def direct(turb):
        return _lin(_render(0.6, depth, water=water, turbidity=turb)) - _lin(
            _render(0.0, depth, water=water, turbidity=turb)
        )

    lamp = LIGHTS["lamp"][0]
    d = 1.0
    lamp_path = np.linalg.norm(np.array([0.0, 0.0, d]) - np.array(lamp.position))
    c = WATER_TYPES[water].c
    expected = np.exp(-c * (d + lamp_path))  # turbidity 2 vs 1: extra c on each path
    np.testing.assert_allclose(direct(2.0)[CY, CX] / direct(1.0)[CY, CX], expected, rtol=2e-3)


def test_lamp_light_falls_off_with_the_inverse_square_and_the_beam():
    lamp = LIGHTS["lamp"][0]
    pos, axis = np.array(lamp.position), np.array(lamp.axis)

    def expected_irradiance(d):
        p = np.array([0.0, 0.0, d])
        v = p - pos
        dist = np.linalg.norm(v)
        theta = np.arccos(np.clip(v @ axis / dist, -1.0, 1.0))
        beam = np.exp(-np.log(2) * (theta / np.radians(lamp.half_angle_deg)) ** 2)
        cos_i = (-v / dist) @ np.array([0.0, 0.0, -1.0])
        return beam * cos_i / dist**2

    got = []
    for d in (1.0, 2.0):
        depth = distance_map("wall", SIZE, distance=d, tilt_deg=0.0, fov_deg=40.0)
        kw = {"water": "ocean-I", "turbidity": 1e-6}
        got.append(_lin(_render(0.5, depth, **kw))[CY, CX] - _lin(_render(0.0, depth, **kw))[CY, CX])
    ratio = got[0] / got[1]
    np.testing.assert_allclose(ratio, expected_irradiance(1.0) / expected_irradiance(2.0), rtol=2e-3)
    # and the absolute level: J / pi * E
    reflectance = srgb_to_linear(np.float64(0.5))  # the clean image is sRGB-encoded
    np.testing.assert_allclose(
        got[1],
        reflectance * expected_irradiance(2.0) / np.pi * (camera_rays(SIZE, fov_deg=40.0)[CY, CX, 2] ** 4),
        rtol=2e-3,
    )


def test_backscatter_veils_a_black_scene_and_grows_with_turbidity():
    depth = distance_map("wall", SIZE, distance=2.0, tilt_deg=0.0, fov_deg=40.0)
    low = _lin(_render(0.0, depth, water="coastal-1C", turbidity=0.5))
    high = _lin(_render(0.0, depth, water="coastal-1C", turbidity=1.0))
    assert np.all(low > 0)
    assert np.all(high[CY, CX] > low[CY, CX])


def test_ambient_veiling_light_matches_b_inf_times_one_minus_transmission():
    depth = distance_map("wall", SIZE, distance=3.0, tilt_deg=0.0, fov_deg=40.0)
    w = WATER_TYPES["coastal-3C"]
    got = _lin(_render(0.0, depth, water="coastal-3C", light="none"))
    vignette = camera_rays(SIZE, fov_deg=40.0)[..., 2] ** 4
    b_inf = np.exp(-w.c * AMBIENT_DEPTH_M) * VEIL_ALBEDO * w.b / w.c
    expected = b_inf * (1 - np.exp(-w.c * depth[..., None].astype(np.float64))) * vignette[..., None]
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-6)


def test_clear_water_without_lamps_shows_only_natural_vignetting():
    depth = distance_map("wall", SIZE, distance=1.0, tilt_deg=0.0, fov_deg=60.0)
    got = _lin(
        render_underwater(
            _flat(1.0), depth, water="ocean-I", light="none", turbidity=1e-9, noise=0.0, exposure=1.0, fov_deg=60.0
        )
    )
    cos4 = camera_rays(SIZE, fov_deg=60.0)[..., 2] ** 4
    np.testing.assert_allclose(got, np.repeat(cos4[..., None], 3, axis=2), rtol=1e-4)


def test_sensor_noise_has_the_shot_plus_read_variance():
    size = (160, 120)
    depth = distance_map("wall", size, distance=1.0, tilt_deg=0.0, fov_deg=20.0)
    kw = {"water": "ocean-I", "light": "none", "turbidity": 1e-9, "exposure": 1.0, "fov_deg": 20.0}
    clean = _lin(render_underwater(_flat(0.35, size), depth, noise=0.0, **kw))
    noisy = _lin(render_underwater(_flat(0.35, size), depth, noise=1.0, seed=5, **kw))
    sigma = np.sqrt(clean / FULL_WELL_E + (READ_NOISE_E / FULL_WELL_E) ** 2)
    z = (noisy - clean) / sigma
    assert abs(float(z.std()) - 1.0) < 0.03
    assert abs(float(z.mean())) < 0.03


def test_rendering_is_deterministic_by_seed():
    depth = distance_map("wall", (64, 48), distance=1.5)
    clean = _flat(0.4, (64, 48))
    a = render_underwater(clean, depth, particles=2.0, seed=1)
    b = render_underwater(clean, depth, particles=2.0, seed=1)
    c = render_underwater(clean, depth, particles=2.0, seed=2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.dtype == np.float32 and a.shape == (48, 64, 3) and 0 <= a.min() and a.max() <= 1


def test_particles_add_bright_spots():
    depth = distance_map("wall", (96, 72), distance=2.0, fov_deg=40.0)
    kw = {"noise": 0.0, "exposure": 1.0, "fov_deg": 40.0, "water": "coastal-3C"}
    none = _lin(render_underwater(_flat(0.3, (96, 72)), depth, particles=0.0, **kw))
    many = _lin(render_underwater(_flat(0.3, (96, 72)), depth, particles=5.0, seed=3, **kw))
    diff = many - none
    assert diff.min() >= 0 and diff.max() > 0.1 * none.max()
    assert 0.001 < np.mean(diff.max(axis=2) > 1e-3) < 0.5  # spots, not a veil


def test_bad_arguments_are_named():
    depth = distance_map("wall", SIZE)
    clean = _flat(0.5)
    with pytest.raises(ValueError, match="unknown water type 'lake'"):
        render_underwater(clean, depth, water="lake")
    with pytest.raises(ValueError, match="light must be one of none, lamp, two-lamps, got 'sun'"):
        render_underwater(clean, depth, light="sun")
    with pytest.raises(ValueError, match=r"turbidity must be in \(0.0, 20.0\], got 0"):
        render_underwater(clean, depth, turbidity=0)
    with pytest.raises(ValueError, match=r"particles must be in \[0.0, 10.0\], got -1"):
        render_underwater(clean, depth, particles=-1)
    with pytest.raises(ValueError, match=r"depth_m has shape \(3, 3\), expected \(25, 33\)"):
        render_underwater(clean, np.ones((3, 3)))
    with pytest.raises(ValueError, match="finite and positive"):
        render_underwater(clean, depth * 0)
    with pytest.raises(ValueError, match="seed must be an integer"):
        render_underwater(clean, depth, seed=1.5)


@pytest.mark.parametrize(("water", "dist"), [("coastal-3C", 2.0), ("mine-brown", 1.5), ("ocean-II", 4.0)])
def test_backscatter_integral_matches_adaptive_quadrature(water, dist):
    """The 16-sample backscatter sum against scipy's quad of the same integrand (centre ray)."""
    from scipy.integrate import quad

    from clearwater.synth.render import BACKSCATTER_PHASE

    depth = distance_map("wall", SIZE, distance=dist, tilt_deg=0.0, fov_deg=40.0)
    got = _lin(_render(0.0, depth, water=water))[CY, CX]
    lamp = LIGHTS["lamp"][0]
    pos, axis = np.array(lamp.position), np.array(lamp.axis)
    w = WATER_TYPES[water]

    def integrand(s, ch):
        v = np.array([0.0, 0.0, s]) - pos
        dist_l = np.linalg.norm(v)
        theta = np.arccos(np.clip(v @ axis / dist_l, -1.0, 1.0))
        beam = np.exp(-np.log(2) * (theta / np.radians(lamp.half_angle_deg)) ** 2)
        return w.b[ch] * BACKSCATTER_PHASE * beam / dist_l**2 * np.exp(-w.c[ch] * (dist_l + s))

    expected = [quad(integrand, 0.0, dist, args=(ch,), limit=200)[0] for ch in range(3)]
    np.testing.assert_allclose(got, expected, rtol=2e-3)
