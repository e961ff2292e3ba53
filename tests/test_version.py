"""The version is declared once, in pyproject.toml; the package reports that one."""

import importlib.metadata
import tomllib
from pathlib import Path

import clearwater

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def test_package_version_is_the_one_pyproject_declares():
    declared = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["project"]["version"]
    assert importlib.metadata.version("clearwater") == declared
    assert clearwater.__version__ == declared
