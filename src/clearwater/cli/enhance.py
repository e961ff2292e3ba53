"""``clearwater enhance INPUT... -o OUTDIR``: enhance image files and folders.

Folders are searched recursively and their structure is mirrored under OUTDIR. Each
output keeps its input's format, bit depth, grayscale and alpha; 16-bit and float
inputs go through the method's float64 reference path so that their precision is kept.
The command never writes into an input folder or over an input file, skips outputs that
exist unless ``--overwrite``, carries on past a bad file, and exits 1 if any failed
(each named with the reason). Unknown methods or parameters exit 2 before any work.

Each worker thread takes the next file only when it is free, so nothing waits in a
queue. Ctrl-C stops taking files, gives the files in hand half a second to finish, lets
a write in progress end (outputs are written atomically), drops the rest, prints what
was done and exits 130. A full disk
stops the batch the same way, with one line naming the output folder.
"""

from __future__ import annotations

import errno
import os
import queue
import re
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ..api import DEFAULT_METHOD, enhance
from ..io.image import DEFAULT_MAX_PIXELS, IMAGE_SUFFIXES, ImageReadError, read_image_with_meta, write_image
from ..methods import get_method
from ..methods.peak_memory import peak_bytes
from ._common import check_output_folder, why_not_regular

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


def _image_files(folder: Path, skipped: list[str] | None = None) -> list[Path]:
    """Image files under ``folder`` (recursive, by suffix), hidden files and folders left out.

    Entries with an image suffix that are not regular files (a FIFO, a device, a socket,
    a symbolic link to nothing) are left out too, each with a line in ``skipped``.
    """
    found = []
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if any(part.startswith(".") for part in rel.parts) or p.suffix.lower() not in IMAGE_SUFFIXES:
            continue
        why = why_not_regular(p)
        if why is not None:
            if skipped is not None:
                skipped.append(why)
        elif p.is_file():
            found.append(p)
    return found


def plan_jobs(inputs: list[Path], outdir: Path, skipped: list[str] | None = None) -> tuple[list[Job], list[str]]:
    """Map inputs to outputs; raise ValueError for a plan that would touch an input.

    Returns the jobs and notes (such as an input folder with no images); the entries of
    input folders that are not regular files go to ``skipped``, one line each.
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
            files = _image_files(inp, skipped)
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


#: Errors of the output folder as a whole: every file after would fail the same way.
_DISK_ERRORS = {
    errno.ENOSPC: "no space left on device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
}
#: After Ctrl-C, how long the files in hand may take to finish before they are dropped.
INTERRUPT_GRACE_S = 0.5
#: ``--max-memory`` suffixes: decimal (k, M, G, T) and binary (KiB ... TiB) units.
_SIZE_UNITS = {
    "": 1,
    "b": 1,
    "k": 10**3,
    "m": 10**6,
    "g": 10**9,
    "t": 10**12,
    "ki": 2**10,
    "mi": 2**20,
    "gi": 2**30,
    "ti": 2**40,
}


def parse_memory(text: str) -> int:
    """``8G``, ``512MB``, ``1.5GiB`` or plain bytes -> bytes; ValueError names the option."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([kmgt]i?)?b?\s*", text.lower())
    if not m or float(m.group(1)) <= 0:
        raise ValueError(f"--max-memory expects a size such as 8G, 512M or 1.5GiB, got {text!r}")
    return int(float(m.group(1)) * _SIZE_UNITS[m.group(2) or ""])


def default_max_memory() -> int:
    """Half the machine's physical memory."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2


def _show_bytes(n: float) -> str:
    if n >= 1e9:
        return f"{n / 1e9:.1f} GB"
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.1f} kB"


class _Dropped(Exception):
    """The batch stopped before this file's output was written."""


class _WriteGate:
    """Lets workers write until closed; closing waits for the writes in progress."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._writing = 0
        self._closed = False

    def write(self, fn: Callable[[], Any]) -> None:
        with self._cond:
            if self._closed:
                raise _Dropped()
            self._writing += 1
        try:
            fn()
        finally:
            with self._cond:
                self._writing -= 1
                self._cond.notify_all()

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.wait_for(lambda: self._writing == 0)


@dataclass(frozen=True)
class Settings:
    """What every file of one batch is processed with."""

    method: str
    params: dict[str, Any]
    max_pixels: int
    allow_corrupt: bool
    memory_budget: int
    budget_text: str


def _process(job: Job, cfg: Settings, gate: _WriteGate) -> list[str]:
    """Read, enhance and write one file; returns notes about it (one line each)."""

    def check(width: int, height: int, reference: bool = False) -> None:
        need = peak_bytes(cfg.method, width * height, reference=reference)
        if need > cfg.memory_budget:
            raise ValueError(
                f"{width}x{height}: {cfg.method} would need about {_show_bytes(need)}, more than {cfg.budget_text}"
            )

    rgb, meta = read_image_with_meta(
        job.source, max_pixels=cfg.max_pixels, allow_corrupt=cfg.allow_corrupt, check_size=check
    )
    reference = meta.bit_depth > 8  # 16-bit and float sources: the fast path works in 8 bits
    if reference:
        try:
            check(meta.width, meta.height, reference=True)
        except ValueError as exc:
            raise ImageReadError(job.source, str(exc)) from None
    image = rgb[:, :, 0] if meta.gray else rgb
    out = enhance(image, method=cfg.method, reference=reference, **cfg.params)
    gate.write(lambda: write_image(job.target, out, meta=meta))
    return [f"{job.source}: holds {meta.frames} frames; only the first was used"] if meta.frames > 1 else []


def _process_task(job: Job, cfg: Settings) -> list[str]:
    """:func:`_process` as a task on a cluster worker (the write gate is the worker's own)."""
    return _process(job, cfg, _WriteGate())


def _run_workers(
    todo: list[Job], workers: int, work: Callable[[Job], Any], results: queue.Queue, stop: threading.Event
) -> list[threading.Thread]:
    """Start ``workers`` daemon threads that each take the next job when free, until
    ``stop``; each puts ``(job, kind, value)`` on ``results``. Daemon threads, so that
    Ctrl-C need not wait for the files in hand."""
    jobs: Iterator[Job] = iter(todo)
    lock = threading.Lock()

    def loop() -> None:
        while not stop.is_set():
            with lock:
                job = next(jobs, None)
            if job is None:
                return
            try:
                results.put((job, "done", work(job)))
            except _Dropped:
                results.put((job, "dropped", None))
            except OSError as exc:
                kind = "disk" if exc.errno in _DISK_ERRORS else "failed"
                results.put((job, kind, exc))
            except Exception as exc:  # noqa: BLE001 - carry on past a bad file, name it and why
                results.put((job, "failed", exc))

    threads = [threading.Thread(target=loop, name=f"clearwater-enhance-{i}", daemon=True) for i in range(workers)]
    for t in threads:
        t.start()
    return threads


def _reason(job: Job, exc: BaseException) -> str:
    reason = str(exc) if str(exc) else type(exc).__name__
    if isinstance(exc, OSError) and exc.strerror:  # the OS's words, and which file (often the output)
        reason = f"{exc.strerror} ({exc.filename})" if exc.filename else exc.strerror
    prefix = f"{job.source}: "
    return reason[len(prefix) :] if reason.startswith(prefix) else reason


def register(app: typer.Typer) -> None:
    """Add ``enhance`` to the app."""

    @app.command("enhance")
    def enhance_cmd(
        inputs: list[Path] = typer.Argument(
            ..., metavar="INPUT", help="Image files and/or folders (searched recursively)."
        ),
        output: Path = typer.Option(..., "-o", "--output", help="Output folder (mirrors the input folders)."),
        method: str = typer.Option(DEFAULT_METHOD, "--method", "-m", help="Method name (see `clearwater methods`)."),
        settings: list[str] | None = typer.Option(None, "--set", help="Method parameter KEY=VALUE (repeatable)."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Replace outputs that exist."),
        workers: int = typer.Option(1, "--workers", "-j", help="Files processed in parallel (threads)."),
        max_pixels: int = typer.Option(DEFAULT_MAX_PIXELS, "--max-pixels", help="Refuse images larger than this."),
        max_memory: str | None = typer.Option(
            None,
            "--max-memory",
            help="Refuse an image whose estimated peak memory is over this (e.g. 8G); "
            "shared by the workers. Default: half the RAM.",
        ),
        allow_corrupt: bool = typer.Option(
            False, "--allow-corrupt", help="Enhance JPEGs whose data libjpeg reports as corrupt (filled in)."
        ),
        scheduler: str | None = typer.Option(
            None,
            "--scheduler",
            help="Run on Dask: tcp://HOST:PORT (a running scheduler) or local:N (N worker processes).",
        ),
    ) -> None:
        """Enhance image files and folders into OUTDIR, keeping format, bit depth and alpha."""
        try:
            m = get_method(method)
            params = m.resolve(m.parse_overrides(settings or []))
            memory = default_max_memory() if max_memory is None else parse_memory(max_memory)
        except (ValueError, ImportError) as exc:
            raise fail(str(exc)) from None
        if workers < 1:
            raise fail(f"--workers must be at least 1, got {workers}")
        if max_pixels < 1:
            raise fail(f"--max-pixels must be at least 1, got {max_pixels}")
        check_output_folder(output)
        skipped_entries: list[str] = []
        try:
            jobs, notes = plan_jobs(list(inputs), output, skipped_entries)
        except ValueError as exc:
            raise fail(str(exc)) from None
        for note in notes:
            console.print(f"[yellow]note:[/] {escape(note)}", highlight=False)
        for entry in skipped_entries:
            console.print(f"[yellow]skipped:[/] {escape(entry)}", highlight=False)
        if not jobs:
            raise fail("no images to process")

        todo = [j for j in jobs if overwrite or not j.target.exists()]
        skipped = len(jobs) - len(todo)
        budget_text = f"--max-memory {_show_bytes(memory)}" + (f" / {workers} workers" if workers > 1 else "")
        cfg = Settings(m.name, params, max_pixels, allow_corrupt, memory // workers, budget_text)
        gate = _WriteGate()
        stop = threading.Event()
        results: queue.Queue = queue.Queue()
        failures: list[tuple[Path, str]] = []
        done = 0
        finished = 0
        disk_error: OSError | None = None
        interrupted = False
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
            threads: list[threading.Thread] = []

            def settle(job: Job, kind: str, value: Any) -> None:
                nonlocal finished, done, disk_error
                finished += 1
                progress.advance(task)
                if kind == "done":
                    done += 1
                    for note in value:
                        progress.console.print(f"[yellow]note:[/] {escape(note)}", highlight=False)
                elif kind == "disk":
                    if disk_error is None:
                        disk_error = value
                        stop.set()
                elif kind == "failed":
                    failures.append((job.source, _reason(job, value)))

            if scheduler is not None:  # one task a file on Dask; Ctrl-C there cancels the tasks and exits 130
                from ..cluster.cli import on_cluster

                with on_cluster(scheduler, console, _process_task, todo, cfg, name="enhance") as batch:
                    for item in batch.as_completed():
                        try:
                            value = item.result()
                        except OSError as exc:
                            settle(item.item, "disk" if exc.errno in _DISK_ERRORS else "failed", exc)
                        except Exception as exc:  # noqa: BLE001 - carry on past a bad file, name it and why
                            settle(item.item, "failed", exc)
                        else:
                            settle(item.item, "done", value)
            try:
                if scheduler is None:
                    threads += _run_workers(todo, workers, lambda job: _process(job, cfg, gate), results, stop)
                while finished < len(todo) and (any(t.is_alive() for t in threads) or not results.empty()):
                    try:
                        job, kind, value = results.get(timeout=0.1)
                    except queue.Empty:
                        continue
                    settle(job, kind, value)
            except KeyboardInterrupt:
                interrupted = True
                stop.set()  # no file is taken after this one
                deadline = time.monotonic() + INTERRUPT_GRACE_S
                for t in threads:  # a file about to be done may finish
                    t.join(max(0.0, deadline - time.monotonic()))
                gate.close()  # a write in progress finishes; none starts after
                while not results.empty():
                    _, kind, value = results.get()
                    done += kind == "done"
        elapsed = time.perf_counter() - start
        left = len(todo) - done - len(failures)
        console.print(
            f"{'[bold red]interrupted:[/] ' if interrupted else ''}"
            f"[bold]{done}[/] enhanced with [cyan]{m.name}[/], [bold]{skipped}[/] skipped (exist; --overwrite to "
            f"replace), [bold {'red' if failures else 'green'}]{len(failures)}[/] failed"
            f"{f', [bold]{left}[/] not done' if interrupted else ''}, in {elapsed:.1f} s "
            f"-> {escape(str(output))}",
            highlight=False,
        )
        for source, reason in sorted(failures):
            console.print(f"[red]failed:[/] {escape(f'{source}: {reason}')}", highlight=False)
        if interrupted:
            if any(t.is_alive() for t in threads):
                # files still in hand are dropped (their outputs can no longer be written);
                # leave at once, without the interpreter's shutdown, which would wait for
                # them or tear native thread pools down under them
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(130)
            raise typer.Exit(130)
        if disk_error is not None:
            what = _DISK_ERRORS[disk_error.errno]
            console.print(
                f"[bold red]error:[/] output folder {escape(str(output))}: {what}; stopped with {done} of "
                f"{len(todo)} files written, {left} not started or not written",
                highlight=False,
            )
        if failures or disk_error is not None:
            raise typer.Exit(1)
