"""Weights files of the learned method: reading, checking and writing ``.npz`` files.

A weights file is a numpy ``.npz`` archive (no pickled objects) holding one float32
array per name of :data:`clearwater.nn.network.WEIGHT_SHAPES`, and ``meta.json``: a
JSON text with the format version, the training settings and the manifest of the
files that trained it. :func:`load_weights` refuses anything else with one line that
names the file and what is wrong, so a corrupt, truncated or mismatched file fails when
it is named, not on the first frame.
"""

from __future__ import annotations

import json
import os
import zipfile
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .network import WEIGHT_SHAPES

__all__ = ["FORMAT", "DEFAULT_WEIGHTS", "WeightsError", "load_weights", "save_weights", "default_weights_path"]

#: Written into every file; a file of another format is refused.
FORMAT = "clearwater-adaptive-transform-1"
#: The built-in weights' file name inside the package.
DEFAULT_WEIGHTS = "clearwater_net.npz"
_META = "meta.json"


class WeightsError(ValueError):
    """A weights file that cannot be used (the message names it and why)."""


def default_weights_path() -> Path:
    """The weights that ship in the package."""
    return Path(str(resources.files("clearwater.nn") / DEFAULT_WEIGHTS))


def save_weights(path: str | Path, weights: dict[str, np.ndarray], meta: dict[str, Any]) -> Path:
    """Write ``weights`` and ``meta`` atomically (a temporary file renamed over ``path``)."""
    path = Path(path)
    _check_arrays(path, weights)
    arrays = {k: np.asarray(weights[k], dtype=np.float32) for k in WEIGHT_SHAPES}
    arrays[_META] = np.array(json.dumps({"format": FORMAT, **meta}, sort_keys=True))
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _check_arrays(path: Path, weights: dict[str, np.ndarray]) -> None:
    missing = sorted(set(WEIGHT_SHAPES) - set(weights))
    if missing:
        raise WeightsError(f"weights file {path}: missing {', '.join(missing)} (not weights of this network)")
    for name, shape in WEIGHT_SHAPES.items():
        value = np.asarray(weights[name])
        if value.shape != shape:
            raise WeightsError(f"weights file {path}: {name} has shape {value.shape}, expected {shape}")
        if not np.issubdtype(value.dtype, np.floating) or not np.all(np.isfinite(value)):
            raise WeightsError(f"weights file {path}: {name} must hold finite floats")


def load_weights(path: str | Path | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The weights and metadata of ``path`` (None: the built-in weights), checked.

    Raises
    ------
    WeightsError
        (a ValueError) the file is missing, not a readable ``.npz``, truncated, of
        another format, or holds arrays of the wrong names or shapes.
    """
    p = default_weights_path() if path is None or str(path) == "" else Path(path)
    try:
        stat = p.stat()
    except OSError as exc:
        raise WeightsError(f"weights file {p}: {exc.strerror or exc}") from None
    if not p.is_file():
        raise WeightsError(f"weights file {p}: not a regular file")
    return _load(str(p.resolve()), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=8)
def _load(path: str, mtime_ns: int, size: int) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    p = Path(path)
    try:
        with open(p, "rb") as fh, np.load(fh, allow_pickle=False) as archive:
            arrays = {k: archive[k] for k in archive.files}
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        reason = str(exc) or type(exc).__name__
        raise WeightsError(f"weights file {p}: not a readable .npz archive ({reason})") from None
    if _META not in arrays:
        raise WeightsError(f"weights file {p}: no {_META} (not written by clearwater train)")
    try:
        meta = json.loads(str(arrays.pop(_META)))
    except json.JSONDecodeError as exc:
        raise WeightsError(f"weights file {p}: {_META} is not valid JSON ({exc.msg})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise WeightsError(f"weights file {p}: format {found!r}, expected {FORMAT!r}")
    _check_arrays(p, arrays)
    weights = {k: np.ascontiguousarray(arrays[k], dtype=np.float32) for k in WEIGHT_SHAPES}
    for value in weights.values():
        value.setflags(write=False)
    return weights, meta
