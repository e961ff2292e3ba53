"""Weights files: round trip, and one clear line for every kind of bad file."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import clearwater
from clearwater.nn.network import WEIGHT_SHAPES
from clearwater.nn.weights import FORMAT, WeightsError, load_weights, save_weights


def weights_like(seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {k: rng.normal(0, 0.05, s).astype(np.float32) for k, s in WEIGHT_SHAPES.items()}


def test_built_in_weights_load_and_are_read_only():
    weights, meta = load_weights()
    assert meta["format"] == FORMAT
    assert set(weights) == set(WEIGHT_SHAPES)
    assert not weights["conv0.weight"].flags.writeable


def test_save_then_load_round_trips(tmp_path):
    w = weights_like()
    path = save_weights(tmp_path / "m.npz", w, {"note": "test"})
    loaded, meta = load_weights(path)
    assert meta["note"] == "test"
    for k in WEIGHT_SHAPES:
        np.testing.assert_array_equal(loaded[k], w[k])
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]  # no temporary file left


def _bad_files(tmp_path):
    good = save_weights(tmp_path / "good.npz", weights_like(), {})
    data = good.read_bytes()
    (tmp_path / "truncated.npz").write_bytes(data[: len(data) // 2])
    (tmp_path / "garbage.npz").write_bytes(np.random.default_rng(0).bytes(4096))
    (tmp_path / "empty.npz").write_bytes(b"")
    wrong = weights_like()
    wrong["conv1.weight"] = np.zeros((8, 16, 3, 3), np.float32)
    with open(tmp_path / "shape.npz", "wb") as fh:
        np.savez(fh, **wrong, **{"meta.json": np.array(json.dumps({"format": FORMAT}))})
    with open(tmp_path / "nometa.npz", "wb") as fh:
        np.savez(fh, **weights_like())
    with open(tmp_path / "format.npz", "wb") as fh:
        np.savez(fh, **weights_like(), **{"meta.json": np.array(json.dumps({"format": "other-net-7"}))})
    missing = weights_like()
    del missing["hidden.bias"]
    with open(tmp_path / "missing.npz", "wb") as fh:
        np.savez(fh, **missing, **{"meta.json": np.array(json.dumps({"format": FORMAT}))})
    nan = weights_like()
    nan["hidden.bias"][0] = np.nan
    with open(tmp_path / "nan.npz", "wb") as fh:
        np.savez(fh, **nan, **{"meta.json": np.array(json.dumps({"format": FORMAT}))})
    with zipfile.ZipFile(tmp_path / "pickled.npz", "w") as z:
        z.writestr(
            "conv0.weight.npy",
            b"\x93NUMPY\x01\x00v\x00{'descr': '|O', 'fortran_order': False, 'shape': (1,), }" + b" " * 52 + b"\n",
        )
    (tmp_path / "folder.npz").mkdir()
    return {
        "truncated": "not a readable .npz",
        "garbage": "not a readable .npz",
        "empty": "not a readable .npz",
        "shape": "conv1.weight has shape",
        "nometa": "no meta.json",
        "format": "format 'other-net-7'",
        "missing": "missing hidden.bias",
        "nan": "finite",
        "pickled": "not a readable .npz",
        "folder": "not a regular file",
        "absent": "No such file",
    }


def test_every_bad_weights_file_gets_a_one_line_error_naming_it(tmp_path):
    for stem, reason in _bad_files(tmp_path).items():
        path = tmp_path / f"{stem}.npz"
        with pytest.raises(WeightsError) as info:
            load_weights(path)
        message = str(info.value)
        assert str(path) in message and reason in message and "\n" not in message, (stem, message)


def test_a_bad_model_parameter_fails_when_it_is_given(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="bad.npz: not a readable"):
        clearwater.enhance(np.zeros((8, 8, 3), np.uint8), method="clearwater-net", model=str(bad))


def test_cli_names_a_bad_weights_file_in_one_line(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"\x00" * 100)
    image = tmp_path / "in.png"
    clearwater.write_image(image, np.full((16, 16, 3), 90, np.uint8))
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "clearwater",
            "enhance",
            str(image),
            "-o",
            str(tmp_path / "out"),
            "--method",
            "clearwater-net",
            "--set",
            f"model={bad}",
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode != 0
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "bad.npz" in lines[0] and "Traceback" not in res.stderr, res.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
