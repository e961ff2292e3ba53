"""`make dist` builds a wheel that holds every file of the package, and a fresh virtual
environment with that wheel installed (not editable) runs `enhance`, `demo` and `bag`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest
from rosbags.highlevel import AnyReader

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "clearwater"
#: What Python and numba leave in a source tree; everything else is part of the package.
BUILD_LEFTOVERS = {".pyc", ".nbi", ".nbc"}


def _package_files() -> set[str]:
    """Every file of src/clearwater as a path inside the wheel, caches left out."""
    return {
        f"clearwater/{p.relative_to(PACKAGE).as_posix()}"
        for p in PACKAGE.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in BUILD_LEFTOVERS
    }


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    dist = tmp_path_factory.mktemp("dist")
    # the Makefile's own recipe, with this interpreter (its environment is already installed)
    subprocess.run(
        [
            "make",
            "--no-print-directory",
            "-o",
            ".venv/.installed",
            "dist",
            f"DIST={dist}",
            f"BIN={Path(sys.executable).parent}",
        ],
        cwd=ROOT,
        check=True,
        capture_output=True,
        timeout=300,
    )
    wheels = list(dist.glob("clearwater-*.whl"))
    assert len(wheels) == 1, f"expected one wheel in {dist}, found {wheels}"
    return wheels[0]


def test_wheel_holds_every_file_of_the_package(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = sorted(_package_files() - names)
    assert not missing, f"files of src/clearwater missing from {wheel.name}: {missing}"


def test_every_declared_package_data_pattern_has_a_file_in_the_wheel(wheel):
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["clearwater"]
    names = zipfile.ZipFile(wheel).namelist()
    for pattern in declared:
        in_tree = list(PACKAGE.glob(pattern))
        assert in_tree, f"pyproject declares package data {pattern!r}, but src/clearwater has no such file"
        assert any(Path(n).match(f"clearwater/{pattern}") for n in names), f"{pattern!r} is not in {wheel.name}"


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A new virtual environment with the wheel installed; its dependencies come from
    this environment's site-packages (a .pth line, which does not run this environment's
    own .pth files, so its editable clearwater stays out)."""
    env = tmp_path_factory.mktemp("venv")
    venv.create(env, with_pip=False)
    python = env / "bin" / "python"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--quiet",
            "--no-deps",
            "--no-index",
            str(wheel),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    site = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    )
    deps = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "outer_environment.pth").write_text("".join(f"{d}\n" for d in sorted(deps)))
    return env


def _run(env: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR", "VIRTUAL_ENV")}
    proc = subprocess.run(
        [str(env / "bin" / "clearwater"), *args], cwd=cwd, env=clean, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, (
        f"clearwater {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    )
    return proc


@pytest.mark.slow
def test_installed_wheel_imports_clearwater_from_the_new_environment(installed, tmp_path):
    proc = subprocess.run(
        [str(installed / "bin" / "python"), "-c", "import clearwater; print(clearwater.__file__)"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
        env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"},
    )
    where = Path(proc.stdout.strip()).resolve()
    assert where.is_relative_to(installed.resolve()), f"clearwater came from {where}, not from {installed}"


@pytest.mark.slow
def test_installed_wheel_runs_enhance_demo_and_bag(installed, tmp_path, camera_bag):
    rng = np.random.default_rng(0)
    frame = (rng.random((48, 64, 3)) * 200).astype(np.uint8)
    cv2.imwrite(str(tmp_path / "one.png"), frame)
    _run(installed, "enhance", str(tmp_path / "one.png"), "-o", str(tmp_path / "out"), cwd=tmp_path)
    assert (tmp_path / "out" / "one.png").is_file()
    # the learned method reads its weights, package data, from the installed wheel
    _run(
        installed,
        "enhance",
        str(tmp_path / "one.png"),
        "-o",
        str(tmp_path / "net"),
        "--method",
        "clearwater-net",
        cwd=tmp_path,
    )
    assert (tmp_path / "net" / "one.png").is_file()

    _run(installed, "demo", "-o", str(tmp_path / "demo"), "--size", "64x48", "--method", "gray-world", cwd=tmp_path)
    page = (tmp_path / "demo" / "index.html").read_text()
    assert "gray-world" in page

    camera_bag(tmp_path / "in.bag", "ros1", {"/cam/image_raw": [frame, frame[::-1].copy()]})
    _run(installed, "bag", str(tmp_path / "in.bag"), str(tmp_path / "out.bag"), "--method", "gray-world", cwd=tmp_path)
    with AnyReader([tmp_path / "out.bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts.get("/cam/image_enhanced") == 2, counts
