"""Dataset layout detection and pairing by stem."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater import write_image
from clearwater.bench.datasets import find_dataset


def _img(path, value=100):
    write_image(path, np.full((8, 8, 3), value, np.uint8))


@pytest.mark.parametrize(
    "raw,ref,layout",
    [
        ("raw", "reference", "raw/reference"),
        ("raw-890", "reference-890", "UIEB"),
        ("input", "GT", "LSUI"),
        ("trainA", "trainB", "EUVP paired"),
    ],
)
def test_paired_layouts_are_detected_and_paired_by_stem(tmp_path, raw, ref, layout):
    _img(tmp_path / raw / "a.png")
    _img(tmp_path / raw / "b.jpg")
    _img(tmp_path / ref / "a.jpg")  # another extension: paired by stem
    ds = find_dataset(tmp_path)
    assert ds.layout == layout
    by = {i.name: i.reference for i in ds.items}
    assert by["a.png"] == tmp_path / ref / "a.jpg"
    assert by["b.jpg"] is None
    assert ds.paired


def test_plain_folder_is_unpaired_and_recursive(tmp_path):
    _img(tmp_path / "x" / "deep.png")
    _img(tmp_path / "top.png")
    (tmp_path / "notes.txt").write_text("not an image")
    ds = find_dataset(tmp_path)
    assert ds.layout == "folder" and not ds.paired
    assert sorted(i.name for i in ds.items) == ["top.png", "x/deep.png"]


def test_explicit_reference_folder_overrides(tmp_path):
    _img(tmp_path / "imgs" / "k.png")
    _img(tmp_path / "refs" / "k.png", 50)
    ds = find_dataset(tmp_path / "imgs", reference=tmp_path / "refs")
    assert ds.items[0].reference == tmp_path / "refs" / "k.png"


def test_errors_name_the_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere"):
        find_dataset(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no images"):
        find_dataset(tmp_path / "empty")
    _img(tmp_path / "one" / "a.png")
    with pytest.raises(FileNotFoundError, match="--reference"):
        find_dataset(tmp_path / "one", reference=tmp_path / "missing")


def test_real_public_sets_are_detected(datasets):
    ds = find_dataset(datasets / "uieb_t90_subset")
    assert ds.layout == "raw/reference" and len(ds.items) == 18 and all(i.reference for i in ds.items)
    u45 = find_dataset(datasets / "u45" / "raw")
    assert u45.name == "u45" and len(u45.items) == 45 and not u45.paired


def test_video_is_sampled_into_consecutive_frame_pairs(datasets, tmp_path):
    from clearwater.bench.datasets import video_dataset

    video = datasets / "video" / "degraded_video.mp4"
    ds = video_dataset(video, tmp_path / "frames", every=10, limit=3)
    assert ds.layout == "video" and [i.name for i in ds.items] == [
        "frame_000000.png",
        "frame_000010.png",
        "frame_000020.png",
    ]
    assert all(i.pair is not None and i.pair.is_file() for i in ds.items)
    # frames are reused on a second call (no second decode)
    stamp = ds.items[0].path.stat().st_mtime_ns
    again = video_dataset(video, tmp_path / "frames", every=10, limit=3)
    assert again.items[0].path.stat().st_mtime_ns == stamp


def test_images_are_listed_in_natural_order(tmp_path):
    # U45's 1.png, 2.png ... 45.png: the report's grid showed 1, 10, 11, ... 19, 2, 20
    for k in (1, 2, 10, 11, 20):
        write_image(tmp_path / "d" / f"{k}.png", np.zeros((4, 4, 3), np.uint8))
    write_image(tmp_path / "d" / "sub" / "3.png", np.zeros((4, 4, 3), np.uint8))
    names = [it.name for it in find_dataset(tmp_path / "d").items]
    assert names == ["1.png", "2.png", "10.png", "11.png", "20.png", "sub/3.png"], names
