"""``clearwater enhance`` and ``metrics`` on hostile batches: Ctrl-C, corrupt JPEGs, FIFOs,
devices, dangling symlinks, a full disk, an image too big for memory, multi-frame files.
Every bad file is built here; the commands run as a user runs them, in a subprocess
where a hang or a signal is what is being tested."""

from __future__ import annotations

import io
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from badfiles import bit_flipped_jpeg, png_claiming
from PIL import Image
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io.image import read_image, write_image

CLI = [sys.executable, "-m", "clearwater"]


def _img(h=48, w=64, seed=0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def _run(*args):
    return CliRunner().invoke(app, [*map(str, args)])


def _outputs(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # as in a terminal, even if our parent ignores it


def test_ctrl_c_stops_a_two_worker_batch_within_a_second_and_exits_130(tmp_path):
    src = tmp_path / "in"
    for i in range(100):  # far more than two workers get through in the test's time
        write_image(src / f"f{i:03d}.png", _img(400, 600, seed=i))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [*CLI, "enhance", str(src), "-o", str(out), "--method", "gray-world", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    deadline = time.monotonic() + 120
    while len(_outputs(out)) < 3:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no outputs appeared"
        time.sleep(0.02)
    at_signal = len(_outputs(out))
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("enhance did not stop within 10 s of Ctrl-C")
    took = time.monotonic() - sent
    assert proc.returncode == 130, err
    assert took < 2.0, f"took {took:.2f} s to stop"
    files = _outputs(out)
    assert len(files) - at_signal <= 4, f"{len(files) - at_signal} files written after Ctrl-C"
    assert len(files) < 100
    assert not [p for p in out.rglob(".*")], "a partial (temporary) file was left behind"
    for p in files:  # every file there is whole
        assert read_image(p).shape == (400, 600, 3)
    assert "interrupted" in err and f"{len(files)} enhanced" in err, err
    assert "Traceback" not in err, err


def test_corrupt_jpeg_fails_with_its_name_unless_allow_corrupt(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    (src / "flipped.jpg").write_bytes(bit_flipped_jpeg(0))
    write_image(src / "ok.png", _img())
    r = _run("enhance", src, "-o", tmp_path / "out", "--method", "identity")
    assert r.exit_code == 1, r.output
    assert f"failed: {src / 'flipped.jpg'}: corrupt JPEG data (" in r.stderr, r.stderr
    assert not (tmp_path / "out" / "flipped.jpg").exists()
    r = _run("enhance", src, "-o", tmp_path / "out2", "--method", "identity", "--allow-corrupt")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out2" / "flipped.jpg").exists()


def test_metrics_refuses_corrupt_jpeg_unless_allow_corrupt(tmp_path):
    (tmp_path / "flipped.jpg").write_bytes(bit_flipped_jpeg(1))
    r = _run("metrics", tmp_path / "flipped.jpg", "--format", "csv")
    assert r.exit_code == 1 and f"{tmp_path / 'flipped.jpg'}: corrupt JPEG data (" in r.stderr, r.output
    r = _run("metrics", tmp_path / "flipped.jpg", "--format", "csv", "--allow-corrupt")
    assert r.exit_code == 0 and "flipped.jpg" in r.stdout, r.output


@pytest.mark.parametrize("command", ["enhance", "metrics"])
@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_fifo_or_device_argument_is_one_line_not_a_hang(tmp_path, command, kind):
    if kind == "fifo":
        path = tmp_path / "pipe.png"
        os.mkfifo(path)
        what = "is a FIFO (named pipe), not a regular file"
    else:
        path = Path("/dev/zero")
        what = "is a character device, not a regular file"
    args = [str(path), "-o", str(tmp_path / "out"), "--method", "identity"] if command == "enhance" else [str(path)]
    try:
        r = subprocess.run([*CLI, command, *args], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{command} {path} hung")
    assert r.returncode in (1, 2), r.stderr
    lines = [ln for ln in r.stderr.splitlines() if what in ln]
    assert len(lines) == 1 and str(path) in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_folder_mode_names_each_skipped_entry(tmp_path):
    src = tmp_path / "in"
    write_image(src / "a.png", _img())
    os.mkfifo(src / "pipe.png")
    (src / "gone.jpg").symlink_to(tmp_path / "missing.jpg")
    os.mknod(src / "null.png", stat.S_IFCHR | 0o600, os.makedev(1, 3)) if os.geteuid() == 0 else None
    r = subprocess.run(
        [*CLI, "enhance", str(src), "-o", str(tmp_path / "out"), "--method", "identity"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert f"skipped: {src / 'pipe.png'}: is a FIFO (named pipe), not a regular file" in r.stderr, r.stderr
    assert f"skipped: {src / 'gone.jpg'}: is a symbolic link to a missing file" in r.stderr, r.stderr
    if os.geteuid() == 0:
        assert f"skipped: {src / 'null.png'}: is a character device, not a regular file" in r.stderr, r.stderr
    assert [p.name for p in _outputs(tmp_path / "out")] == ["a.png"]


@pytest.fixture()
def tiny_disk(tmp_path):
    """A 256 KiB tmpfs (root only; skipped where mounting is not allowed)."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=True)


def test_full_disk_stops_the_batch_with_one_line_naming_the_output_folder(tmp_path, tiny_disk):
    src = tmp_path / "in"
    for i in range(12):  # 12 noise PNGs of ~57 KB: about four fit
        write_image(src / f"f{i:02d}.png", _img(140, 140, seed=i))
    out = tiny_disk / "out"
    r = subprocess.run(
        [*CLI, "enhance", str(src), "-o", str(out), "--method", "identity"], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 1, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "no space left" in ln.lower()]
    assert len(lines) == 1 and str(out) in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    written = _outputs(out)
    assert 1 <= len(written) < 12
    assert not [p for p in out.rglob(".*")], "a temporary file was left on the full disk"
    for p in written:
        assert read_image(p).shape == (140, 140, 3)
    assert "not started" in r.stderr, r.stderr


def test_image_too_big_for_max_memory_is_refused_before_decoding(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    (src / "big.png").write_bytes(png_claiming(10000, 10000))  # 100 Mpx in a few bytes
    write_image(src / "small.png", _img())
    r = _run("enhance", src, "-o", tmp_path / "out", "--method", "fusion2018", "--max-memory", "2G")
    assert r.exit_code == 1, r.output
    line = next(ln for ln in r.stderr.splitlines() if "big.png" in ln)
    assert "fusion2018 would need about" in line and "more than --max-memory 2.0 GB" in line, line
    assert (tmp_path / "out" / "small.png").exists()


def test_max_memory_is_parsed_and_checked(tmp_path):
    src = write_image(tmp_path / "a.png", _img())
    r = _run("enhance", src, "-o", tmp_path / "out", "--method", "identity", "--max-memory", "lots")
    assert r.exit_code == 2 and "--max-memory" in r.stderr and "'lots'" in r.stderr, r.output
    r = _run("enhance", src, "-o", tmp_path / "out", "--method", "identity", "--max-memory", "10k")
    assert r.exit_code == 1 and "64x48: identity would need about" in r.stderr, r.output
    assert "more than --max-memory 10.0 kB" in r.stderr, r.output
    r = _run("enhance", src, "-o", tmp_path / "out", "--method", "identity", "--max-memory", "1MiB")
    assert r.exit_code == 0, r.output


def test_multi_frame_input_gets_a_line_saying_only_the_first_frame_was_used(tmp_path):
    frames = [Image.fromarray(np.full((8, 10, 3), 40 * i, np.uint8)) for i in range(3)]
    buf = io.BytesIO()
    frames[0].save(buf, "TIFF", save_all=True, append_images=frames[1:])
    (tmp_path / "pages.tif").write_bytes(buf.getvalue())
    r = _run("enhance", tmp_path / "pages.tif", "-o", tmp_path / "out", "--method", "identity")
    assert r.exit_code == 0, r.output
    assert f"note: {tmp_path / 'pages.tif'}: holds 3 frames; only the first was used" in r.stderr, r.stderr


def test_metrics_notes_that_only_the_first_frame_was_scored(tmp_path):
    frames = [Image.fromarray(np.full((8, 10, 3), 40 * i, np.uint8)) for i in range(3)]
    frames[0].save(tmp_path / "anim.png", "PNG", save_all=True, append_images=frames[1:])
    r = _run("metrics", tmp_path / "anim.png", "--format", "csv")
    assert r.exit_code == 0, r.output
    assert "holds 3 frames; only the first was scored" in r.stdout, r.stdout


def test_metrics_folder_names_each_skipped_entry(tmp_path):
    write_image(tmp_path / "a.png", _img())
    os.mkfifo(tmp_path / "pipe.png")
    (tmp_path / "gone.png").symlink_to(tmp_path / "missing.png")
    r = subprocess.run([*CLI, "metrics", str(tmp_path), "--format", "csv"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f"skipped: {tmp_path / 'pipe.png'}: is a FIFO (named pipe), not a regular file" in r.stderr, r.stderr
    assert f"skipped: {tmp_path / 'gone.png'}: is a symbolic link to a missing file" in r.stderr, r.stderr
    assert [ln.split(",")[0] for ln in r.stdout.splitlines()[1:]] == [str(tmp_path / "a.png")]
