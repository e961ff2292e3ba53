"""The allocator setting used by the node processes and `clearwater bag`."""

from __future__ import annotations

import platform
import subprocess
import sys

import pytest


def test_keep_large_buffers_applies_on_glibc():
    if platform.libc_ver()[0] != "glibc":
        pytest.skip("not glibc")
    code = "from clearwater.ros._malloc import keep_large_buffers; print(keep_large_buffers())"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "True"
