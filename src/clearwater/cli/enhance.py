"""``clearwater enhance INPUT... -o OUTDIR``: enhance image files and folders.

Folders are searched recursively and their structure is mirrored under OUTDIR. Each
output keeps its input's format, bit depth, grayscale and alpha; 16-bit inputs go
through the method's float64 reference path so that their precision is kept. The
command never writes into an input folder or over an input file, skips outputs that
exist unless ``--overwrite``, carries on past a bad file, and exits 1 if any failed
(each named with the reason). Unknown methods or parameters exit 2 before any work.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ..api import DEFAULT_METHOD, enhance
from ..io.image import DEFAULT_MAX_PIXELS, IMAGE_SUFFIXES, read_image_with_meta, write_image
from ..methods import get_method
from ._common import check_output_folder
console = Console(stderr=True, soft_wrap=True)


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print one red error line (never wrapped) and return the Exit to raise."""
    console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)  # paths may hold "[...]"
    return typer.Exit(code)


@dataclass(frozen=True)
class Job:
    """One input file and where its output goes."""

    source: Path
    target: Path


def _is_within(path: Path, folder: Path) -> bool:
    try:
        path.relative_to(folder)
    except ValueError:
        return False
    return True


def _image_files(folder: Path) -> list[Path]:
    """Image files under ``folder`` (recursive, by suffix), hidden files and folders left out."""
    found = []
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if any(part.startswith(".") for part in rel.parts):
            continue
        if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES:
            found.append(p)
    return found


def plan_jobs(inputs: list[Path], outdir: Path) -> tuple[list[Job], list[str]]:
    """Map inputs to outputs; raise ValueError for a plan that would touch an input.

    Returns the jobs and notes (such as an input folder with no images).
    """
    outdir_r = outdir.resolve()
    jobs: list[Job] = []
    notes: list[str] = []
    input_files: set[Path] = set()
    for inp in inputs:
        if not inp.exists():
            raise ValueError(f"input {inp}: no such file or folder")
        inp_r = inp.resolve()
        if inp.is_dir():
            if outdir_r == inp_r or _is_within(outdir_r, inp_r):
                raise ValueError(
                    f"output folder {outdir} is inside input folder {inp}: outputs are never written into an input "
                    "folder; choose an -o outside it"
                )
            files = _image_files(inp)
            if not files:
                notes.append(f"{inp}: folder holds no images ({', '.join(sorted(IMAGE_SUFFIXES))})")
            for f in files:
                jobs.append(Job(f, outdir / f.relative_to(inp)))
                input_files.add(f.resolve())
        else:
            jobs.append(Job(inp, outdir / inp.name))
            input_files.add(inp_r)
    seen: dict[Path, Path] = {}
    for job in jobs:
        t = job.target.resolve()
        if t in input_files:
            raise ValueError(f"output {job.target} would overwrite input file {job.source}; choose another -o")
        if t in seen:
            raise ValueError(f"inputs {seen[t]} and {job.source} would both be written to {job.target}")
        seen[t] = job.source
    return jobs, notes


def _process(job: Job, method: str, params: dict[str, Any], max_pixels: int) -> None:
    rgb, meta = read_image_with_meta(job.source, max_pixels=max_pixels)
    image = rgb[:, :, 0] if meta.gray else rgb
    # 16-bit sources take the float64 reference path: the fast path works in 8 bits
    out = enhance(image, method=method, reference=meta.bit_depth == 16, **params)
    write_image(job.target, out, meta=meta)


def register(app: typer.Typer) -> None:
    """Add ``enhance`` to the app."""

    @app.command("enhance")
    def enhance_cmd(
        inputs: list[Path] = typer.Argument(..., metavar="INPUT", help="Image files and/or folders (searched recursively)."),
        output: Path = typer.Option(..., "-o", "--output", help="Output folder (mirrors the input folders)."),
        method: str = typer.Option(DEFAULT_METHOD, "--method", "-m", help="Method name (see `clearwater methods`)."),
        settings: Optional[list[str]] = typer.Option(None, "--set", help="Method parameter KEY=VALUE (repeatable)."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Replace outputs that exist."),
        workers: int = typer.Option(1, "--workers", "-j", help="Files processed in parallel (threads)."),
        max_pixels: int = typer.Option(DEFAULT_MAX_PIXELS, "--max-pixels", help="Refuse images larger than this."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Run on Dask: tcp://HOST:PORT (a running scheduler) or local:N (N worker processes)."),
    ) -> None:
        """Enhance image files and folders into OUTDIR, keeping format, bit depth and alpha."""
        try:
            m = get_method(method)
            params = m.resolve(m.parse_overrides(settings or []))
        except (ValueError, ImportError) as exc:
            raise fail(str(exc)) from None
        if workers < 1:
            raise fail(f"--workers must be at least 1, got {workers}")
        if max_pixels < 1:
            raise fail(f"--max-pixels must be at least 1, got {max_pixels}")
        check_output_folder(output)
        try:
            jobs, notes = plan_jobs(list(inputs), output)
        except ValueError as exc:
            raise fail(str(exc)) from None
        for note in notes:
            console.print(f"[yellow]note:[/] {escape(note)}", highlight=False)
        if not jobs:
            raise fail("no images to process")

        todo = [j for j in jobs if overwrite or not j.target.exists()]
        skipped = len(jobs) - len(todo)
        failures: list[tuple[Path, str]] = []
        lock = threading.Lock()
        start = time.perf_counter()
        columns = (
            TextColumn("[bold blue]enhance[/] {task.fields[method]}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
        )
        with Progress(*columns, console=console, transient=False) as progress:
            task = progress.add_task("enhance", total=len(todo), method=m.name)

            def run(job: Job, process=lambda job: _process(job, m.name, params, max_pixels)) -> None:
                try:
                    process(job)
                except Exception as exc:  # noqa: BLE001 - carry on past a bad file, name it and why
                    reason = str(exc) if str(exc) else type(exc).__name__
                    prefix = f"{job.source}: "
                    with lock:
                        failures.append((job.source, reason[len(prefix):] if reason.startswith(prefix) else reason))
                finally:
                    progress.advance(task)

            if scheduler is not None:
                from ..cluster.cli import on_cluster

                with on_cluster(scheduler, console, _process, todo, m.name, params, max_pixels, name="enhance") as batch:
                    for done in batch.as_completed():
                        run(done.item, lambda _job: done.result())
            elif workers == 1:
                for job in todo:
                    run(job)
            else:
                with ThreadPoolExecutor(max_workers=workers) as pool:
                    for fut in as_completed([pool.submit(run, j) for j in todo]):
                        fut.result()
        elapsed = time.perf_counter() - start
        done = len(todo) - len(failures)
        console.print(
            f"[bold]{done}[/] enhanced with [cyan]{m.name}[/], [bold]{skipped}[/] skipped (exist; --overwrite to "
            f"replace), [bold {'red' if failures else 'green'}]{len(failures)}[/] failed, in {elapsed:.1f} s "
            f"-> {escape(str(output))}",
            highlight=False,
        )
        for source, reason in sorted(failures):
            console.print(f"[red]failed:[/] {escape(f'{source}: {reason}')}", highlight=False)
        if failures:
            raise typer.Exit(1)
