"""``--help`` of the commands this area owns: the same option spelled the same way, choices listed."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.metrics import UCIQE_VARIANTS, UIQM_VARIANTS


def _help(command: str) -> str:
    r = CliRunner().invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert r.exit_code == 0, r.output
    return re.sub(r"\s+", " ", r.output.replace("│", " "))


@pytest.mark.parametrize("command", ["enhance", "bench"])
def test_workers_is_dash_j_wherever_it_exists(command):
    assert re.search(r"--workers -j ", _help(command))


@pytest.mark.parametrize("command", ["metrics", "bench"])
def test_metric_variant_options_list_their_choices(command):
    text = _help(command)
    assert f"one of {', '.join(UIQM_VARIANTS)}" in text
    assert f"one of {', '.join(UCIQE_VARIANTS)}" in text


@pytest.mark.parametrize(
    "command, metavar", [("enhance", "INPUT"), ("metrics", "PATH"), ("bench", "DATASET"), ("synth", "CLEAN")]
)
def test_positional_arguments_are_named_in_capitals_as_in_the_readme(command, metavar):
    usage = _help(command).split("Usage:")[1].split("╭")[0]
    assert metavar in usage, usage


def test_metrics_help_sentences_start_with_a_capital_like_the_other_commands():
    text = _help("metrics")
    assert "Image files or folders" in text and "Write to FILE instead of stdout" in text


def test_version_flag_prints_the_package_version():
    import subprocess
    import sys

    import clearwater

    r = subprocess.run([sys.executable, "-m", "clearwater", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == f"clearwater {clearwater.__version__}"
