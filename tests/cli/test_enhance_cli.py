"""``clearwater enhance``: folders mirrored, bad files named, inputs never touched."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from clearwater.cli import app
from clearwater.io.image import read_image, read_image_with_meta, write_image


def _img(h=24, w=32, seed=0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def _run(*args):
    return CliRunner().invoke(app, ["enhance", *map(str, args)])


@pytest.fixture()
def tree(tmp_path):
    """An input folder with nested images, a 16-bit PNG, gray, RGBA, 1x1 and bad files."""
    src = tmp_path / "in"
    write_image(src / "a.png", _img())
    write_image(src / "sub" / "b.jpg", _img(seed=1))
    write_image(src / "sub" / "deep" / "c.bmp", _img(seed=2))
    cv2.imwrite(str(src / "d16.png"), np.random.default_rng(3).integers(0, 65536, (10, 12, 3), dtype=np.uint16))
    cv2.imwrite(str(src / "gray.png"), _img()[..., 0])
    Image.fromarray(np.dstack([_img(), _img(seed=4)[..., 0]]), "RGBA").save(src / "rgba.png")
    write_image(src / "one.png", np.array([[[9, 8, 7]]], np.uint8))
    (src / "zero.jpg").write_bytes(b"")
    (src / "text.png").write_text("hello")
    good = (src / "sub" / "b.jpg").read_bytes()
    (src / "cut.jpg").write_bytes(good[: len(good) // 2])
    (src / "notes.txt").write_text("not an image suffix: ignored")
    return src


def test_folder_is_mirrored_bad_files_named_and_exit_1(tree, tmp_path):
    out = tmp_path / "out"
    before = {p: p.read_bytes() for p in tree.rglob("*") if p.is_file()}
    r = _run(tree, "-o", out, "--method", "identity")
    assert r.exit_code == 1, r.output
    for name, why in (
        ("zero.jpg", "is empty (0 bytes)"),
        ("text.png", "not a recognised image"),
        ("cut.jpg", "truncated JPEG"),
    ):
        assert f"failed: {tree / name}: {why}" in r.output
    assert "7 enhanced" in r.output and "3 failed" in r.output
    made = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert made == ["a.png", "d16.png", "gray.png", "one.png", "rgba.png", "sub/b.jpg", "sub/deep/c.bmp"]
    # identity: pixels, bit depth, gray and alpha come back as they were
    np.testing.assert_array_equal(read_image(out / "a.png"), read_image(tree / "a.png"))
    assert cv2.imread(str(out / "d16.png"), cv2.IMREAD_UNCHANGED).dtype == np.uint16
    np.testing.assert_array_equal(
        cv2.imread(str(out / "d16.png"), cv2.IMREAD_UNCHANGED), cv2.imread(str(tree / "d16.png"), cv2.IMREAD_UNCHANGED)
    )
    assert cv2.imread(str(out / "gray.png"), cv2.IMREAD_UNCHANGED).ndim == 2
    _, meta_in = read_image_with_meta(tree / "rgba.png")
    _, meta_out = read_image_with_meta(out / "rgba.png")
    np.testing.assert_array_equal(meta_out.alpha, meta_in.alpha)
    assert read_image(out / "one.png").shape == (1, 1, 3)
    # inputs untouched
    assert before == {p: p.read_bytes() for p in tree.rglob("*") if p.is_file()}


def test_existing_outputs_are_skipped_unless_overwrite(tmp_path):
    src = tmp_path / "in"
    write_image(src / "a.png", _img())
    out = tmp_path / "out"
    write_image(out / "a.png", np.zeros((2, 2, 3), np.uint8))
    r = _run(src, "-o", out, "--method", "identity")
    assert r.exit_code == 0 and "1 skipped" in r.output
    assert read_image(out / "a.png").shape == (2, 2, 3)
    r = _run(src, "-o", out, "--method", "identity", "--overwrite")
    assert r.exit_code == 0 and "1 enhanced" in r.output
    np.testing.assert_array_equal(read_image(out / "a.png"), _img())


def test_files_and_workers(tmp_path):
    files = [write_image(tmp_path / f"f{i}.png", _img(seed=i)) for i in range(6)]
    out = tmp_path / "out"
    r = _run(*files, "-o", out, "--method", "identity", "--workers", "3")
    assert r.exit_code == 0, r.output
    for i, f in enumerate(files):
        np.testing.assert_array_equal(read_image(out / f.name), _img(seed=i))


def test_method_parameters_are_applied(tmp_path):
    """--set s1=10 must give what the API gives for s1=10, and differ from the default."""
    import clearwater
    from clearwater.methods import get_method

    try:
        get_method("simplest-color-balance")
    except ImportError:
        pytest.skip("simplest-color-balance is not importable in this checkout")
    img = _img(40, 50, seed=9) // 2 + 40  # low contrast, so the stretch limits matter
    src = write_image(tmp_path / "a.png", img)
    r = _run(src, "-o", tmp_path / "out", "--method", "simplest-color-balance", "--set", "s1=10", "--set", "s2=5")
    assert r.exit_code == 0, r.output
    got = read_image(tmp_path / "out" / "a.png")
    np.testing.assert_array_equal(got, clearwater.enhance(img, method="simplest-color-balance", s1=10.0, s2=5.0))
    assert not np.array_equal(got, clearwater.enhance(img, method="simplest-color-balance"))


def test_unknown_method_or_parameter_exits_2_before_any_work(tmp_path):
    src = write_image(tmp_path / "a.png", _img())
    out = tmp_path / "out"
    r = _run(src, "-o", out, "--method", "idenity")
    assert r.exit_code == 2 and "unknown method 'idenity'" in r.output and "Did you mean 'identity'" in r.output
    r = _run(src, "-o", out, "--method", "identity", "--set", "gain=2")
    assert r.exit_code == 2 and "has no parameter 'gain'" in r.output
    r = _run(src, "-o", out, "--method", "identity", "--set", "oops")
    assert r.exit_code == 2 and "--set expects KEY=VALUE, got 'oops'" in r.output
    assert not out.exists()


def test_refuses_to_write_into_an_input_folder_or_over_an_input(tmp_path):
    src = tmp_path / "in"
    write_image(src / "a.png", _img())
    for outdir in (src, src / "enhanced"):
        r = _run(src, "-o", outdir, "--method", "identity")
        assert r.exit_code == 2 and "is inside input folder" in r.output
    r = _run(src / "a.png", "-o", src, "--method", "identity")
    assert r.exit_code == 2 and "would overwrite input file" in r.output
    assert sorted(p.name for p in src.iterdir()) == ["a.png"]


def test_missing_path_empty_folder_and_max_pixels(tmp_path):
    r = _run(tmp_path / "nope", "-o", tmp_path / "out", "--method", "identity")
    assert r.exit_code == 2 and f"input {tmp_path / 'nope'}: no such file or folder" in r.output
    (tmp_path / "empty").mkdir()
    r = _run(tmp_path / "empty", "-o", tmp_path / "out", "--method", "identity")
    assert r.exit_code == 2 and "folder holds no images" in r.output and "no images to process" in r.output
    big = write_image(tmp_path / "big.png", _img(40, 50))
    r = _run(big, "-o", tmp_path / "out", "--method", "identity", "--max-pixels", "1000")
    assert (
        r.exit_code == 1 and "40x50" not in r.output and "50x40 = 2,000 pixels is over the limit of 1,000" in r.output
    )


def test_two_inputs_landing_on_one_output_are_refused(tmp_path):
    a = write_image(tmp_path / "x" / "a.png", _img())
    b = write_image(tmp_path / "y" / "a.png", _img(seed=1))
    r = _run(a, b, "-o", tmp_path / "out", "--method", "identity")
    assert r.exit_code == 2 and "would both be written to" in r.output


def test_real_dataset_folder(datasets, tmp_path):
    folder = datasets / "uieb_raw_samples" / "raw"
    r = _run(folder, "-o", tmp_path / "out", "--method", "identity", "--workers", "2")
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in folder.iterdir())
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == names
    np.testing.assert_array_equal(read_image(tmp_path / "out" / names[0]), read_image(folder / names[0]))


def test_paths_with_square_brackets_are_printed_as_they_are(tmp_path):
    # rich read "[red]" in a file name as a style and printed "shot.jpg"
    src = tmp_path / "in[red]"
    src.mkdir()
    (src / "shot[bold].jpg").write_bytes(b"")
    r = _run(src, "-o", tmp_path / "out[1]")
    assert r.exit_code == 1, r.output
    assert f"failed: {src / 'shot[bold].jpg'}: is empty (0 bytes)" in r.stderr, r.stderr
    assert f"-> {tmp_path / 'out[1]'}" in r.stderr
    r = _run(tmp_path / "missing[red]", "-o", tmp_path / "out")
    assert r.exit_code == 2 and f"{tmp_path / 'missing[red]'}" in r.stderr, r.stderr
