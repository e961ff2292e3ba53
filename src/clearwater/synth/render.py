"""Physically based rendering of underwater (and mine-water) images with known ground truth.

Image formation (in linear light, per channel c), after McGlamery (1975) and Jaffe,
"Computer modeling and the design of optimal underwater imaging systems", IEEE J.
Oceanic Eng. 15(2), 1990, in the single-scattering form used by Akkaynak & Treibitz,
"A revised underwater image formation model", CVPR 2018:

    I_c = J_c E_c(P) / pi * exp(-c_c d)  +  B_c  (+ particles)  , then vignetting, noise

* ``J`` the scene reflectance (the clean image, sRGB-decoded), ``d`` the distance along
  the pixel's ray, ``c_c`` the attenuation coefficient (:mod:`clearwater.synth.water`).
* Artificial light (``lamp``, ``two-lamps``): each lamp at position ``L`` with axis
  ``a`` has the beam ``I(theta) = exp(-ln 2 (theta / theta_half)^2)`` (half power at
  ``theta_half``); the irradiance on the surface point ``P`` is
  ``E_c(P) = I(theta) cos(i) / |P - L|^2 * exp(-c_c |P - L|)``: inverse-square fall-off
  and attenuation on the lamp -> scene path, then ``exp(-c_c d)`` on the scene -> camera
  path. Backscatter is the light the lamps put into the water along the camera ray,
  scattered back: ``B_c = integral_0^d beta_c E_c(s r) exp(-c_c s) ds`` with
  ``beta_c = b_c * BACKSCATTER_PHASE`` (Jaffe 1990, Eq. 12 in single scattering),
  integrated with :data:`BACKSCATTER_SAMPLES` samples denser near the camera.
* Ambient light (``none``): daylight from above, attenuated down to
  :data:`AMBIENT_DEPTH_M`, ``E_c = pi exp(-c_c z)``; backscatter is the veiling light
  ``B_c = B_inf,c (1 - exp(-c_c d))`` with ``B_inf,c = exp(-c_c z) VEIL_ALBEDO b_c / c_c``.
* Camera: natural vignetting ``cos^4`` of the ray's angle to the optical axis; an
  automatic exposure maps the 99.5th percentile of the radiance to
  :data:`EXPOSURE_TARGET`; sensor noise is Poisson shot noise on
  :data:`FULL_WELL_E` electrons at full scale plus Gaussian read noise of
  :data:`READ_NOISE_E` electrons (EMVA 1288 linear camera model).
* Suspended particles: seeded bright blobs in the water in front of the scene, lit
  like the water around them and attenuated over their distance.

Notes
-----
=============  =========================  ===========================
argument       accepts                    returns
=============  =========================  ===========================
clean_rgb      (H, W, 3) float 0..1 sRGB  raw (H, W, 3) float32 0..1,
depth_m        (H, W) metres, > 0         sRGB-encoded
=============  =========================  ===========================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._image import check_image, to_float
from ._srgb import linear_to_srgb, srgb_to_linear
from .geometry import camera_rays, surface_normals
from .water import get_water

__all__ = ["render_underwater", "Lamp", "LIGHTS", "light_names"]

#: Half-power half angle of a robot lamp's beam (degrees): a typical LED flood light
#: with a 60 degree beam.
LAMP_HALF_ANGLE_DEG = 30.0
#: Effective volume scattering function into the camera for lamp light (sr^-1), as a
#: fraction of b: chosen so that backscatter is a visible veil in turbid water (real
#: values include multiple scattering; Petzold's particle phase function gives a
#: backscatter ratio b_b/b = 0.0183, Mobley 1994).
BACKSCATTER_PHASE = 0.006
#: Samples along each camera ray for the backscatter integral.
BACKSCATTER_SAMPLES = 16
#: Depth (m) down to which daylight is attenuated for ``light="none"``.
AMBIENT_DEPTH_M = 5.0
#: Effective albedo of the veiling light (``light="none"``), chosen.
VEIL_ALBEDO = 0.6
#: Automatic exposure target for the 99.5th percentile of the radiance.
EXPOSURE_TARGET = 0.92
#: Electrons at full scale, and read noise (electrons): a small industrial CMOS sensor.
FULL_WELL_E = 6000.0
READ_NOISE_E = 3.0
#: Particles: physical size (m), reflectance, and number per 2000 pixels at ``particles=1``.
PARTICLE_SIZE_M = 0.003
PARTICLE_ALBEDO = 0.5
PARTICLES_PER_2000_PX = 0.25
#: Nearest lamp-to-point distance (m) used, so the inverse square stays finite.
_MIN_LAMP_DISTANCE_M = 0.05


@dataclass(frozen=True)
class Lamp:
    """A lamp at ``position`` (m, camera coordinates) pointing along ``axis``."""

    position: tuple[float, float, float]
    axis: tuple[float, float, float]
    half_angle_deg: float = LAMP_HALF_ANGLE_DEG
    intensity: float = 1.0


def _aimed(position: tuple[float, float, float], target_z: float = 2.0) -> Lamp:
    p = np.array(position, dtype=np.float64)
    a = np.array([0.0, 0.0, target_z]) - p
    a /= np.linalg.norm(a)
    return Lamp(tuple(p), tuple(a))


#: Light set-ups: lamps above / beside the camera, aimed at a point 2 m ahead.
LIGHTS: dict[str, tuple[Lamp, ...]] = {
    "none": (),
    "lamp": (_aimed((0.0, -0.25, 0.0)),),
    "two-lamps": (_aimed((-0.35, -0.08, 0.0)), _aimed((0.35, -0.08, 0.0))),
}


def light_names() -> list[str]:
    """Names of the light set-ups."""
    return list(LIGHTS)


def _lamp_field(points: np.ndarray, lamp: Lamp, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Irradiance (..., 3) at ``points`` from one lamp (no incidence term), and unit vectors to the lamp."""
    vec = points - np.array(lamp.position)
    dist = np.maximum(np.linalg.norm(vec, axis=-1), _MIN_LAMP_DISTANCE_M)
    cos_axis = np.clip((vec @ np.array(lamp.axis)) / dist, -1.0, 1.0)
    theta = np.arccos(cos_axis)
    beam = lamp.intensity * np.exp(-np.log(2.0) * (theta / np.radians(lamp.half_angle_deg)) ** 2)
    e = (beam / dist**2)[..., None] * np.exp(-c * dist[..., None])
    return e, -vec / dist[..., None]


def render_underwater(
    clean_rgb: np.ndarray,
    depth_m: np.ndarray,
    *,
    water: str = "coastal-3C",
    light: str = "lamp",
    turbidity: float = 1.0,
    particles: float = 0.0,
    noise: float = 1.0,
    seed: int = 0,
    fov_deg: float = 70.0,
    exposure: float | None = None,
    lamps: tuple[Lamp, ...] | None = None,
) -> np.ndarray:
    """Render how a clean scene looks through water (see the module docstring for the model).

    Parameters
    ----------
    clean_rgb : ndarray
        The scene, ``(H, W, 3)`` float 0..1 (or uint8) sRGB: the ground truth.
    depth_m : ndarray
        ``(H, W)`` distance along each pixel's ray in metres (:func:`distance_map`).
    water : str
        A name of :data:`clearwater.synth.water.WATER_TYPES`.
    light : {"none", "lamp", "two-lamps"}
    turbidity : float
        Multiplies the attenuation and scattering coefficients (0 < turbidity <= 20).
    particles : float
        Density of suspended particles (0 = none, 1 = one per 2000 pixels), 0..10.
    noise : float
        Sensor noise scale (0 = none, 1 = the sensor of :data:`FULL_WELL_E`), 0..10.
    seed : int
        Seeds particles and noise: the same inputs give the same image.
    fov_deg : float
        Horizontal field of view of the camera that ``depth_m`` was made for.
    exposure : float, optional
        Gain from radiance to sensor scale (1 = full scale at radiance 1). Default:
        automatic, the 99.5th percentile of the radiance maps to :data:`EXPOSURE_TARGET`.
    lamps : tuple of Lamp, optional
        Lamps to light the scene with instead of the set-up named by ``light`` (an empty
        tuple is ambient light, as ``light="none"``).

    Returns
    -------
    ndarray
        The degraded image, ``(H, W, 3)`` float32 in 0..1, sRGB-encoded.
    """
    check_image(clean_rgb, name="clean_rgb", allow_gray=False)
    w_type = get_water(water)
    if light not in LIGHTS:
        raise ValueError(f"light must be one of {', '.join(LIGHTS)}, got {light!r}")
    depth = np.asarray(depth_m, dtype=np.float64)
    if depth.shape != clean_rgb.shape[:2]:
        raise ValueError(f"depth_m has shape {depth.shape}, expected {clean_rgb.shape[:2]} (the image's H, W)")
    if not np.all(np.isfinite(depth)) or depth.min() <= 0:
        raise ValueError("depth_m must be finite and positive (metres) everywhere")
    for name, value, low, high in (
        ("turbidity", turbidity, 0.0, 20.0),
        ("particles", particles, 0.0, 10.0),
        ("noise", noise, 0.0, 10.0),
    ):
        if not np.isfinite(value) or not (low <= value <= high) or (name == "turbidity" and value == 0):
            raise ValueError(f"{name} must be in {'(' if name == 'turbidity' else '['}{low}, {high}], got {value!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    if exposure is not None and (not np.isfinite(exposure) or exposure <= 0):
        raise ValueError(f"exposure must be a positive number or None (automatic), got {exposure!r}")

    h, w = depth.shape
    rng = np.random.default_rng(int(seed))
    c = w_type.c * turbidity
    b = w_type.b * turbidity
    rays = camera_rays((w, h), fov_deg=fov_deg)
    points = rays * depth[..., None]
    refl = srgb_to_linear(to_float(clean_rgb, np.float64))
    t_direct = np.exp(-c * depth[..., None])
    if lamps is None:
        lamps = LIGHTS[light]
    elif not all(isinstance(lp, Lamp) for lp in lamps):
        raise ValueError("lamps must be a tuple of clearwater.synth.render.Lamp")
    lamps = tuple(lamps)

    if lamps:
        normals = surface_normals(points)
        e_surf = np.zeros((h, w, 3))
        for lamp in lamps:
            e, to_lamp = _lamp_field(points, lamp, c)
            e_surf += e * np.clip(np.sum(normals * to_lamp, axis=2), 0.0, 1.0)[..., None]
        radiance = refl * e_surf / np.pi * t_direct
        beta = b * BACKSCATTER_PHASE
        k = np.arange(BACKSCATTER_SAMPLES + 1, dtype=np.float64) / BACKSCATTER_SAMPLES
        edges = k**2  # denser near the camera, where the lamp light is strongest
        # |s r - L|^2 = s^2 - 2 s (r . L) + |L|^2 and (s r - L) . a = s (r . a) - L . a:
        # per-lamp dot products once, then only (H, W) scalars per sample
        # float32 is ample here: the sum of 16 samples of smooth positive terms
        f32 = np.float32
        dots = [(rays @ np.array(lp.position), rays @ np.array(lp.axis), lp) for lp in lamps]
        dots = [(a.astype(f32), b_.astype(f32), lp) for a, b_, lp in dots]
        c32 = c.astype(f32)
        back32 = np.zeros((h, w, 3), f32)
        depth32 = depth.astype(f32)
        for i in range(BACKSCATTER_SAMPLES):
            s_mid = depth32 * f32(0.5 * (edges[i] + edges[i + 1]))
            ds = depth32 * f32(edges[i + 1] - edges[i])
            for r_dot_p, r_dot_a, lp in dots:
                pos, axis = np.array(lp.position), np.array(lp.axis)
                dist2 = s_mid * s_mid - f32(2.0) * s_mid * r_dot_p + f32(pos @ pos)
                dist = np.maximum(np.sqrt(np.maximum(dist2, f32(0.0))), f32(_MIN_LAMP_DISTANCE_M))
                cos_axis = np.clip((s_mid * r_dot_a - f32(pos @ axis)) / dist, f32(-1.0), f32(1.0))
                theta = np.arccos(cos_axis) * f32(1.0 / np.radians(lp.half_angle_deg))
                weight = f32(lp.intensity) * np.exp(f32(-np.log(2.0)) * theta * theta) / (dist * dist) * ds
                # lamp -> point and point -> camera attenuation in one exponential
                back32 += weight[..., None] * np.exp(-c32 * (dist + s_mid)[..., None])
        back = back32.astype(np.float64) * beta
        radiance += back
    else:
        e_amb = np.exp(-c * AMBIENT_DEPTH_M)
        b_inf = e_amb * VEIL_ALBEDO * b / c
        radiance = refl * e_amb * t_direct + b_inf * (1.0 - t_direct)

    if particles > 0:
        radiance = _add_particles(radiance, depth, rays, lamps, c, particles, rng, fov_deg)

    radiance *= (rays[..., 2] ** 4)[..., None]  # natural vignetting, cos^4
    if exposure is None:
        top = float(np.percentile(radiance.max(axis=2), 99.5))
        radiance *= EXPOSURE_TARGET / top if top > 0 else 1.0
    else:
        radiance *= exposure
    if noise > 0:
        scale = FULL_WELL_E / noise**2
        electrons = rng.poisson(np.clip(radiance, 0.0, 1.0) * scale).astype(np.float64)
        electrons += rng.normal(0.0, READ_NOISE_E, electrons.shape)
        radiance = electrons / scale
    return linear_to_srgb(radiance).astype(np.float32)


def _add_particles(radiance, depth, rays, lamps, c, density, rng, fov_deg):
    """Add seeded suspended particles: small bright blobs between the camera and the scene."""
    h, w = depth.shape
    count = int(round(density * PARTICLES_PER_2000_PX * h * w / 2000.0))
    if count == 0:
        return radiance
    f = (w / 2.0) / np.tan(np.radians(fov_deg) / 2.0)
    us = rng.uniform(0, w, count)
    vs = rng.uniform(0, h, count)
    fracs = rng.uniform(0.05, 0.95, count)
    out = radiance.copy()
    for u, v, frac in zip(us, vs, fracs, strict=True):
        iu, iv = min(int(u), w - 1), min(int(v), h - 1)
        s = max(0.1, frac * min(float(depth[iv, iu]), 4.0))
        q = rays[iv, iu] * s
        if lamps:
            e = sum(_lamp_field(q[None], lamp, c)[0][0] for lamp in lamps)
        else:
            e = np.pi * np.exp(-c * AMBIENT_DEPTH_M)
        level = PARTICLE_ALBEDO / np.pi * e * np.exp(-c * s)
        # size on the sensor, widened when out of focus near the camera (focus at ~2 m)
        sigma = max(0.6, 0.5 * PARTICLE_SIZE_M * f / s + 1.5 * abs(1.0 / s - 0.5))
        rad = int(np.ceil(3 * sigma))
        y0, y1 = max(0, iv - rad), min(h, iv + rad + 1)
        x0, x1 = max(0, iu - rad), min(w, iu + rad + 1)
        yy, xx = np.mgrid[y0:y1, x0:x1]
        blob = np.exp(-((xx + 0.5 - u) ** 2 + (yy + 0.5 - v) ** 2) / (2 * sigma**2))
        # a blob of fixed total light: its peak falls as it spreads (defocus)
        peak = min(1.0, (0.5 * PARTICLE_SIZE_M * f / s) ** 2 / sigma**2 + 0.15)
        out[y0:y1, x0:x1] += blob[..., None] * (level * peak)
    return out
