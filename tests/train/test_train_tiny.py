"""Training end to end on tiny data: examples, renders, the loop, the weights file and the CLI."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

import clearwater
from clearwater.train.data import HELD_OUT_WATERS, TRAIN_WATERS, find_pairs, random_render, split_pairs

pytest.importorskip("torch", reason="the training extra (PyTorch) is not installed")

CAST = np.array([0.45, 0.85, 1.05])


def make_pairs(folder, n: int = 12, seed: int = 0):
    """Smooth random scenes and the same seen through a fixed cyan cast."""
    import cv2

    rng = np.random.default_rng(seed)
    (folder / "raw").mkdir(parents=True)
    (folder / "reference").mkdir()
    for i in range(n):
        ref = cv2.resize(rng.integers(0, 256, (5, 6, 3), dtype=np.uint8), (60, 48), interpolation=cv2.INTER_CUBIC)
        raw = np.clip(ref * CAST + 25, 0, 255).astype(np.uint8)
        clearwater.write_image(folder / "raw" / f"{i}.png", raw)
        clearwater.write_image(folder / "reference" / f"{i}.png", ref)
    return folder


def test_held_out_waters_are_never_among_the_training_waters():
    assert not set(HELD_OUT_WATERS) & set(TRAIN_WATERS)


def test_split_is_stable_and_does_not_depend_on_order(tmp_path):
    pairs = find_pairs([make_pairs(tmp_path / "set")])
    a = split_pairs(pairs, val_fraction=0.3, seed=1)
    b = split_pairs(pairs[::-1], val_fraction=0.3, seed=1)
    assert sorted(p.raw.name for p in a[1]) == sorted(p.raw.name for p in b[1])
    assert len(a[0]) + len(a[1]) == len(pairs) and a[1]


def test_renders_are_seeded_and_darken_or_cast_the_reference():
    clean = np.full((40, 40, 3), 180, np.uint8)
    one = random_render(clean, np.random.default_rng(3), lamp_lit=True)
    two = random_render(clean, np.random.default_rng(3), lamp_lit=True)
    np.testing.assert_array_equal(one, two)
    assert one.dtype == np.uint8 and one.shape == clean.shape
    assert np.abs(one.astype(int) - clean).mean() > 5


def test_training_learns_a_cast_and_the_cli_reports_the_held_out_split(tmp_path):
    pairs = make_pairs(tmp_path / "pairs")
    out = tmp_path / "model.npz"
    manifest = tmp_path / "manifest.json"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "clearwater",
            "train",
            str(pairs),
            "-o",
            str(out),
            "--epochs",
            "12",
            "--size",
            "32",
            "--crop",
            "32",
            "--renders",
            "0",
            "--val-fraction",
            "0.25",
            "--seed",
            "0",
            "--manifest",
            str(manifest),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    row = re.search(r"pairs\s+│\s+(\d+)\s+│\s+([\d.]+)\s+│\s+([\d.]+)", res.stdout)
    assert row, res.stdout
    assert float(row.group(3)) > float(row.group(2)) + 2.0  # the cast is learned on pairs it never saw
    assert '"side": "validation"' in manifest.read_text()
    raw = clearwater.read_image(pairs / "raw" / "0.png")
    enhanced = clearwater.enhance(raw, method="clearwater-net", model=str(out))
    assert enhanced.shape == raw.shape and enhanced.dtype == np.uint8


def test_fine_tuning_starts_from_the_given_weights(tmp_path):
    from clearwater.nn.weights import load_weights
    from clearwater.train.data import build_examples
    from clearwater.train.fit import TrainConfig, fit

    pairs = find_pairs([make_pairs(tmp_path / "p", n=4)])
    examples = build_examples(pairs, size=32, renders_per_pair=0, lamp_share=0, seed=0)
    start, _ = load_weights()
    tuned, history = fit(examples, TrainConfig(epochs=1, batch_size=2, crop=32, learning_rate=1e-9), init=start)
    assert len(history) == 1
    for name in start:  # a vanishing learning rate keeps the weights
        np.testing.assert_allclose(tuned[name], start[name], atol=1e-5)


def test_train_cli_refuses_a_missing_folder_in_one_line(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "clearwater", "train", str(tmp_path / "nope"), "-o", str(tmp_path / "m.npz")],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2 and "nope: not a folder of pairs" in res.stderr and "Traceback" not in res.stderr
