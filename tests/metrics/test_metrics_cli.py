"""``clearwater metrics`` run once on a few files: jsonl keys exactly, references by stem, exit codes."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io import write_image
from clearwater.metrics import score

JSONL_KEYS = [
    "image", "uiqm", "uicm", "uism", "uiconm", "uiqm_variant", "uciqe", "sigma_c", "con_l", "mu_s",
    "uciqe_variant", "psnr", "ssim", "ciede2000", "notes",
]  # fmt: skip


def _img(h=30, w=40, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


@pytest.fixture()
def tree(tmp_path):
    src = tmp_path / "in"
    write_image(src / "a.png", _img())
    write_image(src / "sub" / "b.png", _img(seed=1))
    write_image(src / "sub" / "10.png", np.zeros((20, 20, 3), np.uint8))
    ref = tmp_path / "ref"
    write_image(ref / "a.bmp", _img(seed=5))  # another extension: paired by stem
    write_image(ref / "b.png", _img(seed=6))
    return src, ref


def _run(*args):
    return CliRunner().invoke(app, ["metrics", *map(str, args)])


def test_jsonl_has_exactly_the_issue_keys_and_pairs_references_by_stem(tree, tmp_path):
    src, ref = tree
    out = tmp_path / "m.jsonl"
    result = _run(src, "--reference", ref, "--format", "jsonl", "-o", out)
    assert result.exit_code == 0, result.output
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert [list(r) for r in records] == [JSONL_KEYS] * 3
    by_name = {r["image"].rsplit("/", 1)[-1]: r for r in records}
    assert set(by_name) == {"a.png", "b.png", "10.png"}
    assert by_name["a.png"]["psnr"] == score(_img(), _img(seed=5))["psnr"]
    assert by_name["10.png"]["psnr"] is None
    assert any("no reference named 10" in n for n in by_name["10.png"]["notes"])
    assert by_name["10.png"]["uiqm"] is None and by_name["10.png"]["notes"]


def test_variants_and_resize_are_passed_through(tree):
    src, _ = tree
    result = _run(
        src / "a.png",
        "--uiqm-variant",
        "matlab",
        "--uciqe-variant",
        "jou-uip",
        "--resize",
        "20x16",
        "--format",
        "jsonl",
    )
    assert result.exit_code == 0, result.output
    rec = json.loads(result.stdout.splitlines()[0])
    want = score(_img(), uiqm_variant="matlab", uciqe_variant="jou-uip", resize=(20, 16))
    assert {k: rec[k] for k in want} == want


def test_table_ends_with_mean_std_count_left_out(tree):
    src, _ = tree
    result = _run(src)
    assert result.exit_code == 0, result.output
    lines = [ln for ln in result.stdout.splitlines() if ln.startswith("│")]
    labels = [ln.split("│")[1].strip() for ln in lines[-4:]]
    assert labels == ["mean", "std", "count", "left out"]
    uiqm_col = [ln.split("│")[2].strip() for ln in lines[-4:]]
    assert uiqm_col[2:] == ["2", "1"]  # the black image has no funiegan UIQM: left out of the mean


def test_csv_header_and_rows(tree):
    src, _ = tree
    result = _run(src, "--format", "csv")
    assert result.exit_code == 0, result.output
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == JSONL_KEYS
    assert len(rows) == 4


def test_unreadable_file_is_named_and_exits_1_after_the_others(tree):
    src, _ = tree
    (src / "broken.png").write_bytes(b"not a png")
    result = _run(src, "--format", "jsonl")
    assert result.exit_code == 1
    assert "broken.png" in result.stderr
    assert len(result.stdout.splitlines()) == 3


@pytest.mark.parametrize(
    "args, hint",
    [
        (["--uiqm-variant", "nope"], "--uiqm-variant"),
        (["--uciqe-variant", "x"], "--uciqe-variant"),
        (["--resize", "big"], "--resize"),
        (["--format", "xml"], "--format"),
    ],
)
def test_bad_options_are_rejected(tree, args, hint):
    src, _ = tree
    result = _run(src, *args)
    assert result.exit_code == 2
    assert hint in result.output


def test_empty_folder_is_an_error(tmp_path):
    result = _run(tmp_path)
    assert result.exit_code == 2
    assert "no images found" in result.output


def test_sixteen_bit_file_is_quantised_as_saved(tmp_path):
    import cv2

    from clearwater.io import read_image

    deep = np.random.default_rng(9).integers(0, 65536, (24, 32, 3), dtype=np.uint16)
    path = tmp_path / "deep.png"
    cv2.imwrite(str(path), deep)
    result = _run(path, "--format", "jsonl")
    assert result.exit_code == 0, result.output
    rec = json.loads(result.stdout)
    as_read = read_image(path)
    quantised = np.clip(np.rint(as_read.astype(np.float64) * 255), 0, 255).astype(np.uint8)
    want = score(quantised)
    assert {k: rec[k] for k in want} == want


def test_many_files_progress_stays_off_stdout(tmp_path):
    for i in range(12):
        write_image(tmp_path / f"{i}.png", _img(12, 16, seed=i))
    result = _run(tmp_path, "--format", "jsonl", "--uiqm-variant", "matlab")
    assert result.exit_code == 0, result.output
    names = [json.loads(line)["image"].rsplit("/", 1)[-1] for line in result.stdout.splitlines()]
    assert names == [f"{i}.png" for i in range(12)]  # natural order: 2 before 10


def test_missing_path_is_a_usage_error_before_any_scoring(tree, tmp_path):
    # like `clearwater enhance`: a path that does not exist is a typo, not a failed file
    src, _ = tree
    result = _run(src, tmp_path / "no-such-folder")
    assert result.exit_code == 2
    assert f"{tmp_path / 'no-such-folder'}: no such file or folder" in result.stderr
    assert result.stdout == ""  # no table of the other files


def test_paths_with_square_brackets_are_printed_as_they_are(tmp_path):
    src = tmp_path / "in"
    write_image(src / "good[red].png", _img())
    (src / "bad[bold].png").write_bytes(b"not a png")
    result = _run(src, "--format", "table")
    assert result.exit_code == 1
    assert str(src / "bad[bold].png") in result.stderr, result.stderr
    assert "good[red].png" in result.stdout, result.stdout


def test_table_has_a_notes_column_only_when_a_row_has_a_note(tree, tmp_path):
    # a 33-character empty column made every table wider than an 80-column terminal needs
    src = tmp_path / "plain"
    write_image(src / "a.png", _img())
    result = _run(src)
    assert result.exit_code == 0, result.output
    assert "┃ notes" not in result.stdout  # the header (the tmp path holds the test name)
    with_note = _run(tree[0])  # the black image gets a note: no funiegan UIQM
    assert with_note.exit_code == 0, with_note.output
    assert "┃ notes" in with_note.stdout
