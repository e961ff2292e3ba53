"""The registry of named methods.

A plain dict, written out here: method name -> module that defines ``METHOD``
(a :class:`~clearwater.methods.registry.Method`). Modules are imported on first
lookup, so ``import clearwater`` stays fast; nothing registers itself on import.
"""

from __future__ import annotations

import importlib

from .registry import Method, Param, close_matches

__all__ = ["Method", "Param", "get_method", "method_names", "all_methods"]

_MODULES: dict[str, str] = {
    # clearwater's own methods
    "clearwater": "clearwater.methods.clearwater",
    "clearwater-net": "clearwater.methods.clearwater_net",
    # the thesis (Rajesh 2019) and its parts
    "rajesh2019": "clearwater.methods.rajesh2019",
    "rajesh2019-clahe": "clearwater.methods.rajesh2019",
    "colour-correction": "clearwater.methods.rajesh2019",
    "dcp": "clearwater.methods.dcp",
    "identity": "clearwater.methods.identity",
    # colour constancy and stretching
    "gray-world": "clearwater.methods.gray_world",
    "white-patch": "clearwater.methods.white_patch",
    "shades-of-gray": "clearwater.methods.shades_of_gray",
    "simplest-color-balance": "clearwater.methods.simplest_color_balance",
    "histogram-equalization": "clearwater.methods.histogram_equalization",
    "clahe-rgb": "clearwater.methods.clahe_methods",
    "clahe-lab": "clearwater.methods.clahe_methods",
    "clahe-mix": "clearwater.methods.clahe_methods",
    "icm": "clearwater.methods.icm",
    "ucm": "clearwater.methods.ucm",
    "lab-gray-world": "clearwater.methods.lab_gray_world",
    "rghs": "clearwater.methods.rghs",
    # Retinex
    "msrcr": "clearwater.methods.msrcr",
    "retinex-fu2014": "clearwater.methods.retinex_fu2014",
    "zhang2017": "clearwater.methods.zhang2017",
    # fusion
    "fusion2012": "clearwater.methods.fusion2012",
    "fusion2018": "clearwater.methods.fusion2018",
    # restoration by image formation
    "udcp": "clearwater.methods.udcp",
    "red-channel-prior": "clearwater.methods.red_channel_prior",
    "ibla": "clearwater.methods.ibla",
    "ulap": "clearwater.methods.ulap",
}

_CACHE: dict[str, Method] = {}


def method_names() -> list[str]:
    """Every registered method name, in registry order."""
    return list(_MODULES)


def get_method(name: str) -> Method:
    """Look a method up by name; ValueError lists the valid names and close matches."""
    if isinstance(name, Method):
        return name
    if name not in _MODULES:
        raise ValueError(f"unknown method {name!r}; " + close_matches(str(name), list(_MODULES)))
    if name not in _CACHE:
        module = importlib.import_module(_MODULES[name])
        table = getattr(module, "METHODS", None)
        method = table[name] if table is not None else module.METHOD
        if method.name != name:
            raise RuntimeError(f"registry error: {_MODULES[name]} defines {method.name!r}, expected {name!r}")
        _CACHE[name] = method
    return _CACHE[name]


def all_methods() -> list[Method]:
    """Every registered method, imported."""
    return [get_method(n) for n in _MODULES]
