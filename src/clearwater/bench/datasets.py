"""Finding the images (and references) of a dataset folder.

Layouts recognised, in this order (the first that matches wins):

===========================  ==========================  =======================
layout                       raw images                  references
===========================  ==========================  =======================
clearwater / generic pairs   ``raw/``                    ``reference/``
UIEB (Li et al. 2019)        ``raw-890/``                ``reference-890/``
LSUI (Peng et al. 2023)      ``input/``                  ``GT/``
EUVP paired (Islam 2020)     ``trainA/``                 ``trainB/``
EUVP test samples            ``Inp/``                    ``GTr/``
plain folder                 the folder itself           none (or ``--reference``)
a video file                 sampled frames              none
===========================  ==========================  =======================

A video (``.mp4``, ``.mkv``, ``.mov``, ``.avi``, ``.webm``) is sampled: every
``every``-th frame is extracted with the frame that follows it, so the feature
measure compares consecutive frames, raw against enhanced.

References are paired by file stem (any extension). A reference folder given
explicitly overrides the detected one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "Item",
    "Dataset",
    "find_dataset",
    "video_dataset",
    "list_images",
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "LAYOUTS",
]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp")
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".avi", ".webm")

#: (layout name, raw subfolder, reference subfolder)
LAYOUTS: tuple[tuple[str, str, str], ...] = (
    ("raw/reference", "raw", "reference"),
    ("UIEB", "raw-890", "reference-890"),
    ("LSUI", "input", "GT"),
    ("EUVP paired", "trainA", "trainB"),
    ("EUVP test samples", "Inp", "GTr"),
)


@dataclass(frozen=True)
class Item:
    """One image of a dataset and its reference (None when unpaired)."""

    name: str  # relative path inside the raw folder, with extension
    path: Path
    reference: Path | None
    pair: Path | None = None  # the next frame, for video datasets


@dataclass(frozen=True)
class Dataset:
    name: str
    root: Path
    layout: str
    items: tuple[Item, ...]

    @property
    def paired(self) -> bool:
        return any(i.reference is not None for i in self.items)


def _natural_key(path: Path) -> list:
    """Numbers compared as numbers, so ``2.png`` sorts before ``10.png``; folders after files."""
    parts = path.parts
    return [
        (i != len(parts) - 1, [(0, int(t), "") if t.isdigit() else (1, 0, t.lower()) for t in re.split(r"(\d+)", part)])
        for i, part in enumerate(parts)
    ]


def list_images(folder: Path) -> list[Path]:
    """Image files under ``folder`` (recursive, in natural order, hidden files skipped)."""
    return sorted(
        (
            p
            for p in folder.rglob("*")
            if p.is_file()
            and p.suffix.lower() in IMAGE_SUFFIXES
            and not any(part.startswith(".") for part in p.relative_to(folder).parts)
        ),
        key=lambda p: _natural_key(p.relative_to(folder)),
    )


def _by_stem(folder: Path) -> dict[str, Path]:
    out: dict[str, Path] = {}
    for p in list_images(folder):
        out.setdefault(str(p.relative_to(folder).with_suffix("")), p)
    return out


def _dataset_name(root: Path) -> str:
    # "u45/raw" reads better than "raw" alone
    if root.name in {"raw", "input", "images"} and root.parent.name:
        return f"{root.parent.name}-{root.name}" if root.name != "raw" else root.parent.name
    return root.name


def find_dataset(path: str | Path, *, reference: str | Path | None = None) -> Dataset:
    """Detect a dataset's layout and list its items.

    Raises
    ------
    FileNotFoundError
        The folder (or the given reference folder) does not exist.
    ValueError
        The folder holds no image.
    """
    root = Path(path)
    if not root.is_dir():
        raise FileNotFoundError(f"dataset {root}: not a folder")
    layout, raw_dir, ref_dir = "folder", root, None
    for name, raw_sub, ref_sub in LAYOUTS:
        if (root / raw_sub).is_dir() and (root / ref_sub).is_dir():
            layout, raw_dir, ref_dir = name, root / raw_sub, root / ref_sub
            break
    if reference is not None:
        ref_dir = Path(reference)
        if not ref_dir.is_dir():
            raise FileNotFoundError(f"--reference {ref_dir}: not a folder")
    images = list_images(raw_dir)
    if not images:
        raise ValueError(f"dataset {root}: no images ({', '.join(IMAGE_SUFFIXES)}) found in {raw_dir}")
    refs = _by_stem(ref_dir) if ref_dir is not None else {}
    items = tuple(
        Item(
            name=str(p.relative_to(raw_dir)),
            path=p,
            reference=refs.get(str(p.relative_to(raw_dir).with_suffix(""))),
        )
        for p in images
    )
    return Dataset(name=_dataset_name(root), root=root, layout=layout, items=items)


def video_dataset(video: str | Path, frames_dir: str | Path, *, every: int = 10, limit: int = 24) -> Dataset:
    """Sample a video into ``frames_dir`` (frame k and k+1 for every ``every``-th k) as a dataset.

    Frames already extracted are reused, so a resumed benchmark does not decode again.
    """
    from ..io import write_image
    from ..io.video import VideoReader

    video = Path(video)
    if not video.is_file():
        raise FileNotFoundError(f"dataset {video}: no such video file")
    if every < 2:
        raise ValueError(f"every must be >= 2, got {every}")
    out = Path(frames_dir)
    done = out / ".complete"
    if not done.is_file():
        (out / "next").mkdir(parents=True, exist_ok=True)
        pairs = 0
        with VideoReader(video, audio=False, check_complete=False) as reader:
            for index, frame in enumerate(reader):
                if index % every == 0:
                    write_image(out / f"frame_{index:06d}.png", frame.rgb)
                elif index % every == 1:
                    write_image(out / "next" / f"frame_{index - 1:06d}.png", frame.rgb)
                    pairs += 1
                    if pairs >= limit:
                        break
        done.write_text("ok\n")
    items = tuple(
        Item(name=p.name, path=p, reference=None, pair=out / "next" / p.name)
        for p in sorted(out.glob("frame_*.png"))
        if (out / "next" / p.name).is_file()
    )
    if not items:
        raise ValueError(f"dataset {video}: no frame pairs could be decoded")
    return Dataset(name=video.stem, root=video, layout="video", items=items)
