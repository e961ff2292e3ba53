"""Where numba keeps clearwater's compiled kernels, a line on the terminal while it
compiles, and :func:`warmup`, which compiles a method's kernels ahead of its first frame.

Every kernel is ``cache=True``: compiled once, on its first call, and then loaded from
numba's cache by every later process (numba keys the cache on the source file's
content and the CPU). numba keeps that cache in a ``__pycache__`` folder beside each
source file. Where the installed package cannot be written (a system or read-only
site-packages, a container image), :func:`configure_cache` points numba at
:func:`user_cache_dir` instead. A ``NUMBA_CACHE_DIR`` set by the user always wins.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "user_cache_dir",
    "configure_cache",
    "cache_dir",
    "announce_compiles",
    "compile_count",
    "compiling",
    "warmup",
    "WarmupResult",
    "WARMUP_SIZES",
]

_PACKAGE = Path(__file__).resolve().parent


def user_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/clearwater/numba``, or ``~/.cache/clearwater/numba``."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "clearwater" / "numba"


def _can_write(folder: Path) -> bool:
    """Whether numba could keep its cache in ``folder`` (made if missing), the way numba
    itself tries: create the folder, then a temporary file in it."""
    try:
        folder.mkdir(exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _package_writable() -> bool:
    """Whether every folder of the package that holds kernels can keep numba's cache."""
    folders = sorted(p.parent for p in _PACKAGE.rglob("__init__.py") if "__pycache__" not in p.parts)
    return all(_can_write(f / "__pycache__") for f in folders)


_chosen: str | None = None


def configure_cache() -> str | None:
    """Choose numba's cache folder before any kernel compiles; returns it, or None when
    numba keeps the cache beside the sources (the package folder is writable).

    ``NUMBA_CACHE_DIR`` set by the user is kept as it is. Otherwise, when a package
    folder cannot be written, ``NUMBA_CACHE_DIR`` is set to :func:`user_cache_dir`
    (numba reads it when it is imported; a numba already imported gets it through
    ``numba.config``), so a read-only installation still compiles each kernel once,
    not once per process.
    """
    global _chosen
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        _chosen = user
        return user
    if _package_writable():
        _chosen = None
        return None
    path = str(user_cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = path
    if "numba" in sys.modules:
        sys.modules["numba"].config.CACHE_DIR = path
    _chosen = path
    return path


def cache_dir() -> str:
    """The folder numba's cache of clearwater's kernels is in, in words for a message."""
    return _chosen if _chosen else f"__pycache__ folders beside the sources in {_PACKAGE}"


# -- a line on the terminal while kernels compile ------------------------------------

_lock = threading.Lock()
_label = "clearwater"  # what is running now, for the message (the last one entered)
_announced: set[str] = set()
_write: Callable[[str], None] | None = None
_counts = {"compiles": 0}
_installed = False


def _is_ours(dispatcher) -> bool:
    module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
    return module == "clearwater" or module.startswith("clearwater.")


def _install_listener() -> None:
    global _installed
    with _lock:
        if _installed:
            return
        _installed = True
    from numba.core import event

    class _Listener(event.Listener):
        """Counts clearwater's kernel compiles (numba fires this event only for a
        signature that is neither in memory nor in the cache) and says so once a label."""

        def on_start(self, ev) -> None:
            if not _is_ours(ev.data.get("dispatcher")):
                return
            with _lock:
                _counts["compiles"] += 1
                label, write = _label, _write
                first = write is not None and label not in _announced
                if first:
                    _announced.add(label)
            if first and write is not None:
                write(f"compiling {label} kernels (first run only; cached for the next run)...")

        def on_end(self, ev) -> None:
            pass

    event.register("numba:compile", _Listener())


def announce_compiles(write: Callable[[str], None] | None = None) -> None:
    """Write a line (default: to stderr) when a kernel of clearwater starts compiling,
    once for each label set by :func:`compiling`. The command line and the ROS nodes
    turn this on; the library stays quiet unless asked."""
    global _write
    if write is None:

        def write(line: str) -> None:
            print(line, file=sys.stderr, flush=True)

    with _lock:
        _write = write
    _install_listener()


def compile_count() -> int:
    """How many of clearwater's kernels (signatures) this process has compiled so far,
    not counting those loaded from the cache."""
    _install_listener()
    return _counts["compiles"]


@contextlib.contextmanager
def compiling(label: str) -> Iterator[None]:
    """Name what runs inside (a method) in the line :func:`announce_compiles` writes."""
    global _label
    with _lock:
        before, _label = _label, label
    try:
        yield
    finally:
        with _lock:
            _label = before


# -- warmup -----------------------------------------------------------------------------

#: Frame sizes (W, H) a warm-up runs each method at. No kernel's argument types depend on
#: the frame size now; two sizes guard against one that would.
WARMUP_SIZES: tuple[tuple[int, int], ...] = ((640, 480), (1280, 720))


def _scene(width: int, height: int) -> np.ndarray:
    """A deterministic underwater-looking RGB uint8 frame: a blue-green cast, a lamp-lit
    centre, texture and a few saturated highlights, so every branch of a method runs."""
    rng = np.random.default_rng(0)
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    r2 = ((x - width / 2) / width) ** 2 + ((y - height / 2) / height) ** 2
    light = np.exp(-3.0 * r2)[..., None]
    cast = np.array([0.25, 0.6, 0.55], np.float32)
    texture = 0.5 + 0.3 * np.sin(x / 7.0)[..., None] * np.cos(y / 11.0)[..., None]
    img = light * cast * texture + rng.normal(0.0, 0.02, (height, width, 3)).astype(np.float32)
    img[: height // 16, : width // 16] = 1.0
    return np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8)


@dataclass(frozen=True)
class WarmupResult:
    """What :func:`warmup` did for one method."""

    method: str
    compiled: int  #: kernel signatures compiled (0: everything came from the cache)
    seconds: float


def warmup(
    methods: Sequence[str],
    *,
    sizes: Sequence[tuple[int, int]] = WARMUP_SIZES,
    progress: Callable[[str], None] | None = None,
) -> list[WarmupResult]:
    """Compile (or load from the cache) the kernels of ``methods``: each runs once as
    :func:`clearwater.enhance` runs it and twice as a stream (video, live, ROS, bags)
    runs it, at each of ``sizes``. Unknown names raise ValueError before anything runs."""
    from .api import enhance
    from .methods import get_method
    from .stream import StreamEnhancer

    for name in methods:
        get_method(name)
    if not sizes:
        raise ValueError("sizes must name at least one (width, height)")
    results = []
    for name in methods:
        if progress is not None:
            progress(name)
        start, before = time.perf_counter(), compile_count()
        with compiling(name):
            for width, height in sizes:
                frame = _scene(width, height)
                enhance(frame, method=name)
                stream = StreamEnhancer(name)
                stream.process(frame, timestamp=0.0)
                stream.process(frame, timestamp=0.04)
        results.append(WarmupResult(name, compile_count() - before, time.perf_counter() - start))
    return results
