"""Helpers shared by the commands: parsing sizes, reporting errors."""

from __future__ import annotations

import os
import re
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape

from ..io.image import file_kind

console = Console(stderr=True, soft_wrap=True)


def parse_size(text: str, *, option: str = "--size") -> tuple[int, int]:
    """Parse ``WxH`` (e.g. ``1920x1080``) into ``(W, H)``; BadParameter names the option."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text or "")
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise typer.BadParameter(
            f"expected WxH with positive integers (e.g. 1920x1080), got {text!r}", param_hint=option
        )
    return int(m.group(1)), int(m.group(2))


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print one red error line and return the Exit to raise."""
    console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)  # paths may hold "[...]"
    return typer.Exit(code)


def _file_in_the_way(path: Path) -> Path | None:
    """The nearest of ``path`` and its parents that exists, when it is not a folder."""
    for p in (path, *path.parents):
        if p.exists():
            return None if p.is_dir() else p
    return None


def check_output_folder(path: Path, *, option: str = "-o") -> None:
    """Exit 2 with one line when ``path`` cannot become a folder (it or a parent is a file)."""
    blocker = _file_in_the_way(path)
    if blocker is not None:
        raise fail(f"{option} {path}: {blocker} is a file, not a folder; choose another {option}")


def check_output_file(path: Path, *, option: str = "-o") -> None:
    """Exit 2 with one line when ``path`` cannot be written as a file (a folder, or under a file)."""
    if path.is_dir():
        raise fail(f"{option} {path}: is a folder; give a file name")
    blocker = _file_in_the_way(path.parent)
    if blocker is not None:
        raise fail(f"{option} {path}: {blocker} is a file, not a folder; choose another {option}")


def why_not_regular(path: Path) -> str | None:
    """Why a folder walk leaves ``path`` out, as ``"<path>: <reason>"``: it is a FIFO, a
    device, a socket or a symbolic link to nothing. None for a regular file (or a link
    to one) and for a folder."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return f"{path}: is a symbolic link to a missing file ({os.readlink(path)})" if path.is_symlink() else None
    except OSError as exc:
        return f"{path}: cannot be read ({exc.strerror or exc})"
    kind = file_kind(mode)
    return None if kind in (None, "a folder") else f"{path}: is {kind}, not a regular file"
