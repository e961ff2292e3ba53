"""numba's kernel cache across processes: where it lives (a read-only installation, a
user's NUMBA_CACHE_DIR), the line printed while kernels compile, and `clearwater warmup`."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "clearwater"

#: Run in a fresh interpreter: enhance one frame once as an image and as a stream, then
#: report where clearwater came from, whether its folder could be written, and what
#: numba compiled or loaded from its cache for clearwater's kernels.
PROBE = r"""
import json, sys, tempfile
from pathlib import Path
import numpy as np
import clearwater
from clearwater import _jit
from clearwater.stream import StreamEnhancer
method = sys.argv[1]
pkg = Path(clearwater.__file__).parent
try:
    tempfile.TemporaryFile(dir=pkg).close()  # (removed at once: nothing is left behind)
    writable = True
except OSError:
    writable = False
_jit.compile_count()  # starts counting
frame = _jit._scene(320, 240)
clearwater.enhance(frame, method=method)
StreamEnhancer(method).process(frame, timestamp=0.0)
import numba
from numba.core.registry import CPUDispatcher
hits = misses = 0
for mod in list(sys.modules.values()):
    if not getattr(mod, "__name__", "").startswith("clearwater"):
        continue
    for obj in list(vars(mod).values()):
        if isinstance(obj, CPUDispatcher):
            hits += sum(obj.stats.cache_hits.values())
            misses += sum(obj.stats.cache_misses.values())
print(json.dumps({"file": clearwater.__file__, "writable": writable, "numba_cache_dir": numba.config.CACHE_DIR,
                  "compiled": _jit.compile_count(), "cache_hits": hits, "cache_misses": misses}))
"""


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "PYTHONPATH")}
    env.update(extra)
    return env


def _probe(method: str, env: dict[str, str], prefix: list[str] | None = None) -> dict:
    proc = subprocess.run(
        [*(prefix or []), sys.executable, "-c", PROBE, method], env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _read_only(folder: Path) -> list[str]:
    """Make ``folder`` read-only for a child process: the command prefix to run it with.
    Permission bits do not stop root, so root gets a read-only bind mount of it in a
    mount namespace of its own (skipped where namespaces are not allowed)."""
    if os.geteuid() != 0:
        for p in [folder, *folder.rglob("*")]:
            p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
        return []
    script = 'mount --bind -o ro "$0" "$0" && exec "$@"'
    if (
        shutil.which("unshare") is None
        or subprocess.run(["unshare", "-m", "sh", "-c", script, str(folder), "true"], capture_output=True).returncode
        != 0
    ):
        pytest.skip("running as root without mount namespaces: cannot make a read-only folder")
    return ["unshare", "-m", "sh", "-c", script, str(folder)]


@pytest.fixture()
def read_only_install(tmp_path):
    """A copy of the package (no caches) in a folder the child process cannot write."""
    site = tmp_path / "site"
    shutil.copytree(PACKAGE, site / "clearwater", ignore=shutil.ignore_patterns("__pycache__"))
    prefix = _read_only(site)
    yield site, prefix
    for p in [site, *site.rglob("*")]:  # writable again, so that tmp_path can be removed
        p.chmod(p.stat().st_mode | stat.S_IWUSR)


@pytest.mark.slow
def test_read_only_install_compiles_into_the_user_cache_folder(read_only_install, tmp_path):
    site, prefix = read_only_install
    xdg = tmp_path / "xdg"
    env = _env(PYTHONPATH=str(site), XDG_CACHE_HOME=str(xdg))
    import cv2
    import numpy as np

    cv2.imwrite(str(tmp_path / "one.png"), np.random.default_rng(0).integers(0, 256, (48, 64, 3), dtype=np.uint8))
    first = subprocess.run(
        [
            *prefix,
            sys.executable,
            "-m",
            "clearwater",
            "enhance",
            str(tmp_path / "one.png"),
            "-o",
            str(tmp_path / "out"),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert first.returncode == 0, first.stderr
    assert "compiling clearwater kernels (first run only" in first.stderr
    assert (tmp_path / "out" / "one.png").is_file()
    cache = xdg / "clearwater" / "numba"
    assert list(cache.rglob("*.nbi")) and list(cache.rglob("*.nbc")), f"no numba cache files under {cache}"
    # a second process on the same read-only installation loads them and compiles nothing
    again = _probe("clearwater", env, prefix)
    assert Path(again["file"]).resolve().is_relative_to(site.resolve()), again["file"]
    assert again["writable"] is False, "the copy of the package should not be writable in this test"
    assert Path(again["numba_cache_dir"]) == cache
    assert again["compiled"] == 0 and again["cache_misses"] == 0 and again["cache_hits"] > 0, again


def test_a_numba_cache_dir_set_by_the_user_is_kept(read_only_install, tmp_path):
    site, prefix = read_only_install
    mine = tmp_path / "mine"
    code = "import clearwater, numba, os; print(numba.config.CACHE_DIR); print(os.environ['NUMBA_CACHE_DIR'])"
    proc = subprocess.run(
        [*prefix, sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=_env(PYTHONPATH=str(site), NUMBA_CACHE_DIR=str(mine), XDG_CACHE_HOME=str(tmp_path / "x")),
    )
    assert proc.stdout.split() == [str(mine), str(mine)]


def test_a_writable_package_keeps_numba_s_own_cache_beside_the_sources(tmp_path):
    site = tmp_path / "site"
    shutil.copytree(PACKAGE, site / "clearwater", ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "import clearwater, numba; from clearwater import _jit; "
        "print(repr(numba.config.CACHE_DIR), _jit.configure_cache())"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=_env(PYTHONPATH=str(site), XDG_CACHE_HOME=str(tmp_path / "x")),
    )
    assert proc.stdout.split() == ["''", "None"]


@pytest.mark.slow
def test_warmup_fills_the_cache_so_that_the_next_process_compiles_nothing(tmp_path):
    cache = tmp_path / "numba"
    env = _env(NUMBA_CACHE_DIR=str(cache))
    warm = subprocess.run(
        [sys.executable, "-m", "clearwater", "warmup", "--method", "clearwater"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert warm.returncode == 0, warm.stderr
    assert "compiling clearwater kernels (first run only" in warm.stderr
    assert "clearwater: compiled" in warm.stdout
    assert list(cache.rglob("*.nbi")), f"warmup left no numba index files under {cache}"
    after = _probe("clearwater", env)
    assert after["compiled"] == 0 and after["cache_misses"] == 0, after
    assert after["cache_hits"] > 0, after
    # and a second warmup says that everything came from the cache, without the line
    again = subprocess.run(
        [sys.executable, "-m", "clearwater", "warmup", "--method", "clearwater"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert again.returncode == 0, again.stderr
    assert "clearwater: nothing to compile" in again.stdout
    assert "compiling" not in again.stderr


def test_warmup_refuses_an_unknown_method_in_one_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "clearwater", "warmup", "--method", "rajesh2091"],
        env=_env(NUMBA_CACHE_DIR=str(tmp_path / "numba")),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown method 'rajesh2091'" in lines[0] and "rajesh2019" in lines[0], proc.stderr
