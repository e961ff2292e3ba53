"""``clearwater metrics``: UIQM, UCIQE and (with references) PSNR, SSIM, CIEDE2000 of image files.

Parses, reads through :func:`clearwater.io.read_image_with_meta`, calls
:func:`clearwater.metrics.score` and renders; no image mathematics here.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import sys
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from ..io import read_image, read_image_with_meta
from ..metrics import SCORE_KEYS, UCIQE_VARIANTS, UIQM_VARIANTS, score
from ..metrics.score import NUMERIC_KEYS
from ._common import check_output_file, console, fail, parse_size, why_not_regular

#: File endings walked in folders (any file named on the command line is tried).
IMAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm", ".pnm"})
#: Show a progress bar from this many images on.
PROGRESS_FROM = 10
FORMATS = ("table", "csv", "jsonl")


def _natural_key(path: Path | str) -> list:
    """Sort ``2.png`` before ``10.png``."""
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", str(path))]


def _collect(paths: list[Path], skipped: list[str]) -> list[Path]:
    """Files to score: those named, and the image files in named folders; entries of a
    folder that are not regular files (FIFO, device, dangling link) go to ``skipped``."""
    files: list[Path] = []
    for p in paths:
        if p.is_dir():
            found = []
            for f in p.rglob("*"):
                if f.suffix.lower() not in IMAGE_SUFFIXES:
                    continue
                why = why_not_regular(f)
                if why is not None:
                    skipped.append(why)
                elif f.is_file():
                    found.append(f)
            files.extend(sorted(found, key=_natural_key))
        else:
            files.append(p)  # a missing or unreadable file is reported when it is read
    return files


def _reference_index(folder: Path) -> dict[str, list[Path]]:
    index: dict[str, list[Path]] = {}
    for f in sorted(folder.rglob("*"), key=_natural_key):
        if f.is_file() and f.suffix.lower() in IMAGE_SUFFIXES:
            index.setdefault(f.stem, []).append(f)
    return index


def _why(path: Path, exc: Exception) -> str:
    """``path: reason``, without repeating the path when the reader's message already names it."""
    text = str(exc) or type(exc).__name__
    return text if str(path) in text else f"{path}: {text}"


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.6f}"


def _summary(records: list[dict], keys: list[str]) -> list[tuple[str, list[str]]]:
    """mean, std (n - 1), count and left-out count of every numeric column."""
    rows: dict[str, list[str]] = {"mean": [], "std": [], "count": [], "left out": []}
    for k in keys:
        vals = [r[k] for r in records if r[k] is not None]
        n = len(vals)
        mean = sum(vals) / n if n else None
        std = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1)) if n > 1 else None
        rows["mean"].append(_fmt(mean))
        rows["std"].append(_fmt(std))
        rows["count"].append(str(n))
        rows["left out"].append(str(len(records) - n))
    return list(rows.items())


def _render_table(records: list[dict], keys: list[str], title: str) -> Table:
    # a note every row carries (the matlab-u45 warning) goes once, under the table
    common = [n for n in records[0]["notes"] if all(n in r["notes"] for r in records)] if records else []
    table = Table(title=title, caption=escape("\n".join(common)) or None, caption_justify="left")
    table.add_column("image", no_wrap=True)
    for k in keys:
        table.add_column(k, justify="right", no_wrap=True)
    notes = ["; ".join(n for n in r["notes"] if n not in common) for r in records]
    with_notes = any(notes)  # no empty 30-character column when no row has a note
    if with_notes:
        table.add_column("notes", overflow="fold", min_width=30)
    for r, note in zip(records, notes, strict=True):
        table.add_row(escape(r["image"]), *[_fmt(r[k]) for k in keys], *([escape(note)] if with_notes else []))
    table.add_section()
    for label, cells in _summary(records, keys):
        table.add_row(f"[bold]{label}[/]", *cells, *([""] if with_notes else []))
    return table


def register(app: typer.Typer) -> None:
    """Add ``metrics`` to the app."""

    @app.command("metrics")
    def metrics_cmd(
        paths: list[Path] = typer.Argument(..., metavar="PATH", help="Image files or folders (walked recursively)."),
        reference: Path | None = typer.Option(
            None, "--reference", help="Folder of reference images, paired by file name (stem, any extension)."
        ),
        uiqm_variant: str = typer.Option(
            "funiegan", "--uiqm-variant", help=f"UIQM variant: one of {', '.join(UIQM_VARIANTS)}."
        ),
        uciqe_variant: str = typer.Option(
            "matlab", "--uciqe-variant", help=f"UCIQE variant: one of {', '.join(UCIQE_VARIANTS)}."
        ),
        resize: str | None = typer.Option(None, "--resize", help="Score at WxH (e.g. 256x256), Pillow bicubic."),
        fmt: str = typer.Option("table", "--format", help="Output format: table, csv or jsonl."),
        output: Path | None = typer.Option(None, "-o", "--output", help="Write to FILE instead of stdout."),
        allow_corrupt: bool = typer.Option(
            False, "--allow-corrupt", help="Score JPEGs whose data libjpeg reports as corrupt (filled in)."
        ),
    ) -> None:
        """Score images with UIQM and UCIQE, and PSNR, SSIM, CIEDE2000 against references."""
        if uiqm_variant not in UIQM_VARIANTS:
            raise typer.BadParameter(
                f"expected one of {', '.join(UIQM_VARIANTS)}, got {uiqm_variant!r}", param_hint="--uiqm-variant"
            )
        if uciqe_variant not in UCIQE_VARIANTS:
            raise typer.BadParameter(
                f"expected one of {', '.join(UCIQE_VARIANTS)}, got {uciqe_variant!r}", param_hint="--uciqe-variant"
            )
        if fmt not in FORMATS:
            raise typer.BadParameter(f"expected one of {', '.join(FORMATS)}, got {fmt!r}", param_hint="--format")
        size = parse_size(resize, option="--resize") if resize is not None else None
        if output is not None:
            check_output_file(output)
        refs: dict[str, list[Path]] | None = None
        if reference is not None:
            if not reference.is_dir():
                raise fail(f"--reference {reference}: not a folder")
            refs = _reference_index(reference)
        for p in paths:
            if not p.exists():
                raise fail(f"{p}: no such file or folder")
        skipped: list[str] = []
        files = _collect(paths, skipped)
        for entry in sorted(skipped, key=_natural_key):
            console.print(f"[yellow]skipped:[/] {escape(entry)}", highlight=False)
        if not files:
            raise fail(
                f"no images found in {', '.join(map(str, paths))} (looked for {', '.join(sorted(IMAGE_SUFFIXES))})"
            )

        records: list[dict] = []
        errors: list[str] = []
        progress = Progress(
            TextColumn("[progress.description]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeRemainingColumn(),
            console=console,
            transient=True,
            disable=len(files) < PROGRESS_FROM,
        )
        with progress:
            task = progress.add_task("scoring", total=len(files))
            for f in files:
                progress.update(task, description=f"scoring {f.name}")
                try:
                    image, meta = read_image_with_meta(f, allow_corrupt=allow_corrupt)
                except Exception as exc:  # any reader failure: name the file, carry on, exit 1 at the end
                    errors.append(_why(f, exc))
                    console.print(f"[bold red]error:[/] {escape(_why(f, exc))}", highlight=False)
                    progress.advance(task)
                    continue
                ref_image = None
                notes: list[str] = [f"holds {meta.frames} frames; only the first was scored"] if meta.frames > 1 else []
                if refs is not None:
                    matches = refs.get(f.stem, [])
                    if not matches:
                        notes.append(f"no reference named {f.stem}.* in {reference}")
                    else:
                        if len(matches) > 1:
                            notes.append(f"{len(matches)} references named {f.stem}.*; used {matches[0]}")
                        try:
                            ref_image = read_image(matches[0], allow_corrupt=allow_corrupt)
                        except Exception as exc:
                            errors.append(_why(matches[0], exc))
                            console.print(
                                f"[bold red]error:[/] reference {escape(_why(matches[0], exc))}", highlight=False
                            )
                            notes.append(f"reference unreadable: {_why(matches[0], exc)}")
                try:
                    result = score(
                        image, ref_image, uiqm_variant=uiqm_variant, uciqe_variant=uciqe_variant, resize=size
                    )
                except ValueError as exc:  # an image outside the contract (the reader's job, but never crash a batch)
                    errors.append(_why(f, exc))
                    console.print(f"[bold red]error:[/] {escape(_why(f, exc))}", highlight=False)
                    progress.advance(task)
                    continue
                result["notes"] = notes + result["notes"]
                records.append({"image": str(f), **result})
                progress.advance(task)

        text = _render(records, fmt, reference is not None, uiqm_variant, uciqe_variant)
        if output is not None:
            output.parent.mkdir(parents=True, exist_ok=True)
            output.write_text(text, encoding="utf-8")
        else:
            sys.stdout.write(text)
        if errors:
            console.print(f"[bold red]{len(errors)} file(s) could not be scored[/]", highlight=False)
            raise typer.Exit(1)


def _render(records: list[dict], fmt: str, with_reference: bool, uiqm_variant: str, uciqe_variant: str) -> str:
    keys = [k for k in NUMERIC_KEYS if with_reference or k not in ("psnr", "ssim", "ciede2000")]
    if fmt == "jsonl":
        return "".join(json.dumps(r) + "\n" for r in records)
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(["image", *SCORE_KEYS])
        for r in records:
            row = (
                [r["image"]]
                + ["" if r[k] is None else r[k] for k in SCORE_KEYS if k != "notes"]
                + ["; ".join(r["notes"])]
            )
            writer.writerow(row)
        return buf.getvalue()
    buf = io.StringIO()
    name_width = max([len(r["image"]) for r in records] + [8])
    width = name_width + 13 * len(keys) + 40
    Console(file=buf, width=width, force_terminal=False, color_system=None).print(
        _render_table(records, keys, f"UIQM {uiqm_variant}, UCIQE {uciqe_variant}")
    )
    return buf.getvalue()
