"""Water types for the renderer: per-channel attenuation and scattering, from one table.

The spectral diffuse attenuation coefficients of Jerlov's ocean (I, IA, IB, II, III)
and coastal (1C, 3C, 5C, 7C, 9C) water types, Jerlov (1976) *Marine Optics*, 2nd ed.,
Elsevier, Table XXVII (p. 135), in m^-1, are reduced to camera channels by averaging
them over each channel's band (:data:`CHANNEL_BANDS_NM`). Using the spectral ``K_d``
as the wideband attenuation of the direct signal follows Akkaynak, Treibitz, Shlesinger,
Loya, Tamir & Iluz, "What is the space of attenuation coefficients in underwater
computer vision?", CVPR 2017, and Berman, Levy, Avidan & Treibitz, "Underwater single
image color restoration using haze-lines and a new quantitative dataset", TPAMI 2021
(which build the Jerlov types' RGB attenuation ratios this way).

Mine water (flooded mines are coloured brown or yellow by dissolved humic matter and
colloidal iron(III) oxyhydroxides) has no published optical type; it is modelled here
as clear water (Jerlov I) plus a coloured-dissolved absorption
``a_g(lambda) = a_g(440) exp(-S (lambda - 440))`` (Bricaud, Morel & Prieur, "Absorption
by dissolved organic matter of the sea (yellow substance) in the UV and visible
domains", Limnol. Oceanogr. 26, 1981: S about 0.014 nm^-1) plus a particle attenuation
``c_p(lambda) = c_p(550) (550 / lambda)`` that is nearly flat in wavelength (Mobley,
*Light and Water*, 1994, Sec. 3.8). The values of ``a_g(440)``, ``S`` and ``c_p(550)``
are chosen (not measured) to give visibilities of about one metre (brown) and a few
metres (yellow), as described for flooded mine shafts.

Scattering: the renderer needs a scattering coefficient for backscatter; it is taken as
``b_c = albedo * mean(c) * (550 / lambda_c)`` (particle scattering, Mobley 1994), with
an effective single-scattering albedo per water class (:data:`SCATTER_ALBEDO`, chosen).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WaterType", "WATER_TYPES", "water_names", "get_water", "JERLOV_KD", "CHANNEL_BANDS_NM"]

#: Wavelengths (nm) of Jerlov (1976) Table XXVII used here.
JERLOV_WAVELENGTHS_NM = (400, 425, 450, 475, 500, 525, 550, 575, 600, 625, 650, 675, 700)

#: Jerlov (1976), Marine Optics, Table XXVII: downward irradiance attenuation K_d
#: in m^-1 at :data:`JERLOV_WAVELENGTHS_NM`.
JERLOV_KD: dict[str, tuple[float, ...]] = {
    "I": (0.028, 0.022, 0.019, 0.018, 0.027, 0.043, 0.063, 0.089, 0.235, 0.305, 0.36, 0.42, 0.56),
    "IA": (0.038, 0.031, 0.026, 0.025, 0.032, 0.048, 0.067, 0.094, 0.24, 0.31, 0.37, 0.43, 0.57),
    "IB": (0.051, 0.042, 0.036, 0.033, 0.042, 0.054, 0.072, 0.099, 0.245, 0.315, 0.375, 0.435, 0.58),
    "II": (0.096, 0.081, 0.068, 0.062, 0.07, 0.076, 0.089, 0.115, 0.26, 0.335, 0.4, 0.465, 0.61),
    "III": (0.185, 0.16, 0.135, 0.116, 0.115, 0.116, 0.12, 0.148, 0.295, 0.375, 0.445, 0.52, 0.66),
    "1C": (0.51, 0.36, 0.25, 0.17, 0.14, 0.13, 0.12, 0.15, 0.3, 0.37, 0.45, 0.51, 0.65),
    "3C": (0.78, 0.54, 0.39, 0.29, 0.22, 0.2, 0.19, 0.21, 0.33, 0.4, 0.46, 0.56, 0.71),
    "5C": (1.1, 0.78, 0.56, 0.43, 0.36, 0.31, 0.3, 0.33, 0.4, 0.48, 0.54, 0.65, 0.8),
    "7C": (1.6, 1.2, 0.89, 0.71, 0.58, 0.49, 0.46, 0.46, 0.48, 0.54, 0.63, 0.78, 0.92),
    "9C": (2.4, 1.9, 1.6, 1.23, 0.99, 0.78, 0.63, 0.58, 0.6, 0.65, 0.76, 0.92, 1.1),
}

#: Wavelengths (nm) averaged for each camera channel R, G, B: the central parts of
#: typical camera spectral sensitivities (peaks near 600, 535 and 460 nm; see Jiang,
#: Liu, Gu & Suesstrunk, "What is the space of spectral sensitivity functions for
#: digital color cameras?", WACV 2013).
CHANNEL_BANDS_NM: tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]] = (
    (575, 600, 625, 650),
    (500, 525, 550, 575),
    (425, 450, 475, 500),
)

#: Effective single-scattering albedo per water class (chosen; see module docstring).
SCATTER_ALBEDO = {"ocean": 0.35, "coastal": 0.55, "mine": 0.8}

#: Mine-water constituents (chosen): a_g(440) in m^-1, S in nm^-1, c_p(550) in m^-1.
MINE_CONSTITUENTS = {
    "mine-brown": (1.2, 0.012, 0.45),
    "mine-yellow": (0.9, 0.014, 0.15),
}


@dataclass(frozen=True)
class WaterType:
    """One water type: wideband per-channel coefficients (R, G, B) in m^-1."""

    name: str
    attenuation: tuple[float, float, float]
    scattering: tuple[float, float, float]
    description: str
    source: str
    water_class: str

    @property
    def c(self) -> np.ndarray:
        """Attenuation coefficients as a float64 array (R, G, B)."""
        return np.array(self.attenuation, dtype=np.float64)

    @property
    def b(self) -> np.ndarray:
        """Scattering coefficients as a float64 array (R, G, B)."""
        return np.array(self.scattering, dtype=np.float64)


def _band_mean(spectrum: dict[int, float]) -> tuple[float, float, float]:
    return tuple(float(np.mean([spectrum[w] for w in band])) for band in CHANNEL_BANDS_NM)  # type: ignore[return-value]


def _band_centres() -> np.ndarray:
    return np.array([np.mean(b) for b in CHANNEL_BANDS_NM], dtype=np.float64)


def _scattering(c: tuple[float, float, float], water_class: str) -> tuple[float, float, float]:
    b = SCATTER_ALBEDO[water_class] * float(np.mean(c)) * (550.0 / _band_centres())
    return tuple(float(v) for v in b)  # type: ignore[return-value]


def _build_table() -> dict[str, WaterType]:
    table: dict[str, WaterType] = {}
    jerlov_src = "Jerlov (1976) Marine Optics, Table XXVII, K_d averaged over camera bands"
    for key, values in JERLOV_KD.items():
        coastal = key.endswith("C")
        cls = "coastal" if coastal else "ocean"
        name = f"coastal-{key}" if coastal else f"ocean-{key}"
        c = _band_mean(dict(zip(JERLOV_WAVELENGTHS_NM, values, strict=True)))
        desc = f"Jerlov {'coastal' if coastal else 'ocean'} type {key}"
        table[name] = WaterType(name, c, _scattering(c, cls), desc, jerlov_src, cls)
    clear = dict(zip(JERLOV_WAVELENGTHS_NM, JERLOV_KD["I"], strict=True))
    for name, (ag440, slope, cp550) in MINE_CONSTITUENTS.items():
        spectrum = {
            w: clear[w] + ag440 * np.exp(-slope * (w - 440.0)) + cp550 * (550.0 / w) for w in JERLOV_WAVELENGTHS_NM
        }
        c = _band_mean(spectrum)
        colour = "brown" if "brown" in name else "yellow"
        desc = (
            f"{colour} mine water: Jerlov I + dissolved/colloidal absorption a_g(440)={ag440} m^-1, "
            f"S={slope} nm^-1 + particles c_p(550)={cp550} m^-1"
        )
        src = "Bricaud, Morel & Prieur (1981) a_g spectral shape; constituents chosen"
        table[name] = WaterType(name, c, _scattering(c, "mine"), desc, src, "mine")
    return table


#: Every water type, by name: the one table the renderer and the CLI choices use.
WATER_TYPES: dict[str, WaterType] = _build_table()


def water_names() -> list[str]:
    """Names of every water type, in table order."""
    return list(WATER_TYPES)


def get_water(name: str) -> WaterType:
    """Look a water type up; ValueError lists the valid names."""
    if isinstance(name, WaterType):
        return name
    if name not in WATER_TYPES:
        from ..methods.registry import close_matches

        raise ValueError(f"unknown water type {name!r}; " + close_matches(str(name), list(WATER_TYPES)))
    return WATER_TYPES[name]
