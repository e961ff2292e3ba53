"""Images on a real Dask cluster: the same bytes as a local run, bad files, killed workers, Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.cluster import enhance_files, parse_scheduler
from clearwater.io.image import write_image

DASK = Path(sys.executable).with_name("dask")


def _images(folder: Path, n: int, *, h: int = 96, w: int = 128) -> list[Path]:
    rng = np.random.default_rng(7)
    paths = []
    for i in range(n):
        base = rng.integers(0, 160, (1, 1, 3)) + rng.integers(0, 96, (h, w, 3))
        paths.append(write_image(folder / f"img{i:03d}.{'png' if i % 2 else 'jpg'}", base.astype(np.uint8)))
    return paths


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _local(src: Path, out: Path, *extra: str) -> None:
    result = CliRunner().invoke(app, ["enhance", str(src), "-o", str(out), *extra])
    assert result.exit_code in (0, 1), result.output


def test_parse_scheduler_names_the_option_and_value():
    assert parse_scheduler("local:3") == ("local", 3)
    assert parse_scheduler("tcp://10.0.0.5:8786") == ("remote", "tcp://10.0.0.5:8786")
    for bad in ("local:0", "10.0.0.5:8786", "local:two", ""):
        with pytest.raises(ValueError, match="--scheduler"):
            parse_scheduler(bad)


def test_cli_scheduler_bad_address_exits_2_with_one_line(tmp_path):
    _images(tmp_path / "in", 1)
    result = CliRunner().invoke(
        app, ["enhance", str(tmp_path / "in"), "-o", str(tmp_path / "out"), "--scheduler", "nowhere:1"]
    )
    assert result.exit_code == 2
    assert "--scheduler 'nowhere:1': expected tcp://HOST:PORT" in result.output
    assert not (tmp_path / "out").exists()


def test_enhance_on_local_cluster_is_bitwise_the_local_run_and_names_the_bad_file(tmp_path):
    src = tmp_path / "in"
    _images(src / "sub", 6)
    (src / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    _local(src, tmp_path / "local", "--method", "rajesh2019")
    result = CliRunner().invoke(
        app, ["enhance", str(src), "-o", str(tmp_path / "cluster"), "--method", "rajesh2019", "--scheduler", "local:2"]
    )
    assert result.exit_code == 1, result.output
    assert "scheduler tcp://127.0.0.1:" in result.output and "2 worker(s)" in result.output
    local_lines = (
        CliRunner().invoke(app, ["enhance", str(src), "-o", str(tmp_path / "local2"), "--method", "rajesh2019"]).output
    )
    failed = [line for line in result.output.splitlines() if line.startswith("failed:")]
    assert failed == [line for line in local_lines.splitlines() if line.startswith("failed:")]
    assert len(failed) == 1 and "broken.png" in failed[0]
    assert "6 enhanced" in result.output and "1 failed" in result.output
    assert _tree(tmp_path / "cluster") == _tree(tmp_path / "local")


def test_enhance_files_takes_a_client_and_skips_existing_outputs(tmp_path, dask_client):
    src = tmp_path / "in"
    _images(src, 5)
    (src / "empty.jpg").write_bytes(b"")
    _local(src, tmp_path / "local")
    out = tmp_path / "out"
    first = enhance_files(dask_client, [src], out)
    assert len(first.written) == 5 and not first.skipped
    assert [p.name for p, _ in first.failures] == ["empty.jpg"]
    assert "empty" in first.failures[0][1] and not first.failures[0][1].startswith(str(src))
    assert _tree(out) == _tree(tmp_path / "local")
    again = enhance_files(dask_client, [src], out)
    assert len(again.skipped) == 5 and not again.written


def _start_cluster(tmp_path: Path):
    """``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 (no nanny: a kill is final)."""
    info = tmp_path / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = [
        subprocess.Popen(
            [
                str(DASK),
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(info),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
    ]
    deadline = time.monotonic() + 60
    while not info.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    for _ in range(2):
        procs.append(
            subprocess.Popen(
                [
                    str(DASK),
                    "worker",
                    "--scheduler-file",
                    str(info),
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--host",
                    "127.0.0.1",
                    "--no-dashboard",
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=env,
            )
        )
    address = json.loads(info.read_text())["address"]
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(2, timeout=60)
    return address, procs


@pytest.mark.slow
def test_worker_killed_mid_batch_loses_nothing(tmp_path):
    src = tmp_path / "in"
    n = 24
    _images(src, n, h=540, w=960)
    address, procs = _start_cluster(tmp_path)
    out = tmp_path / "out"
    try:
        run = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "clearwater",
                "enhance",
                str(src),
                "-o",
                str(out),
                "--method",
                "rajesh2019",
                "--scheduler",
                address,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(out.glob("img*"))) < 4:
            time.sleep(0.02)
        written_at_kill = len(list(out.glob("img*")))
        procs[1].send_signal(signal.SIGKILL)
        procs[1].wait()
        output, _ = run.communicate(timeout=300)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert 4 <= written_at_kill < n - 2, f"the kill came at {written_at_kill} of {n} outputs: not mid-batch"
    assert run.returncode == 0, output
    assert f"{n} enhanced" in output and "0 failed" in output
    _local(src, tmp_path / "local", "--method", "rajesh2019")
    assert _tree(out) == _tree(tmp_path / "local")


@pytest.mark.slow
def test_ctrl_c_cancels_the_run_and_leaves_no_partial_file(tmp_path):
    src = tmp_path / "in"
    n = 24
    _images(src, n, h=540, w=960)
    out = tmp_path / "out"
    run = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "clearwater",
            "enhance",
            str(src),
            "-o",
            str(out),
            "--method",
            "rajesh2019",
            "--scheduler",
            "local:2",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(out.glob("img*"))) < 3:
        time.sleep(0.02)
    os.killpg(run.pid, signal.SIGINT)  # as Ctrl-C in a terminal: the command and its worker processes
    output, _ = run.communicate(timeout=120)
    assert run.returncode == 130, output
    assert "interrupted" in output
    time.sleep(1.0)  # anything still running would have written by now
    names = sorted(p.name for p in out.iterdir())
    assert all(name.startswith("img") for name in names), names  # no temporary file left behind
    assert 3 <= len(names) < n, f"{len(names)} of {n} outputs: the run was not cut short"
    _local(src, tmp_path / "local", "--method", "rajesh2019")
    local = _tree(tmp_path / "local")
    for name in names:
        assert (out / name).read_bytes() == local[name], name
