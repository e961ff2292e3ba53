"""``clearwater video`` and ``clearwater live``: enhance a video file, or a live source served to a browser."""

from __future__ import annotations

import signal
import threading
from functools import partial
from pathlib import Path

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskProgressColumn, TextColumn, TimeRemainingColumn

from ..api import DEFAULT_METHOD
from ..methods import get_method
from ..stream.transcode import DEFAULT_PRESET
from ._common import console, fail


def _method_and_params(method: str, sets: list[str]) -> dict:
    try:
        return get_method(method).parse_overrides(sets)
    except ValueError as exc:
        raise fail(str(exc)) from None


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _check_method(name: str) -> str:
    try:
        get_method(name)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--method") from None
    return name


def _run_video(
    source,
    output,
    method,
    params,
    no_smoothing,
    time_constant,
    codec,
    crf,
    preset,
    side_by_side,
    overwrite,
    total,
    columns,
    runner=None,
) -> None:
    """Run enhance_video (or ``runner``, with its arguments) under a progress bar and print the result."""
    from ..io.video import VideoError
    from ..stream.transcode import enhance_video

    with Progress(*columns, console=console, transient=False) as bar:
        task = bar.add_task(method, total=total, fps=0.0)

        def report(done: int, _total: int) -> None:
            elapsed = bar.tasks[0].elapsed or 0.0
            bar.update(task, completed=done, fps=done / elapsed if elapsed > 0 else 0.0)

        try:
            result = (runner or enhance_video)(
                source,
                output,
                method=method,
                params=params,
                smoothing=not no_smoothing,
                time_constant=time_constant,
                codec=codec,
                crf=crf,
                preset=preset,
                side_by_side=side_by_side,
                overwrite=overwrite,
                progress=report,
            )
        except (VideoError, FileExistsError, ValueError) as exc:
            bar.stop()
            raise fail(str(exc)) from None
        except KeyboardInterrupt:
            bar.stop()
            raise fail(f"interrupted; nothing was written to {output}", code=130) from None
    typer.echo(
        f"wrote {result.output}: {result.frames} frames, {result.duration:.2f} s of video in "
        f"{result.seconds:.2f} s ({result.speed:.2f}x real time, {result.frames / result.seconds:.1f} fps), "
        f"audio {result.audio}, {result.scene_cuts} scene cuts"
    )
    typer.echo(f"flicker: {result.flicker:.3f} levels (0..255; smoothing {'off' if no_smoothing else 'on'})")


def register(app: typer.Typer) -> None:
    """Add ``video`` and ``live`` to the app."""

    @app.command("video")
    def video_cmd(
        source: Path = typer.Argument(..., help="Input video file (anything FFmpeg reads)."),
        output: Path = typer.Option(
            ..., "-o", "--output", help="Output video; the suffix picks the container (.mp4, .mkv, .webm...)."
        ),
        method: str = typer.Option(
            DEFAULT_METHOD, "--method", "-m", callback=_check_method, help="Method name (see `clearwater methods`)."
        ),
        sets: list[str] = typer.Option([], "--set", help="Method parameter KEY=VALUE (repeatable)."),
        codec: str = typer.Option(
            "libx264", "--codec", help="FFmpeg encoder (libx264, libx265, libvpx-vp9, mpeg4...)."
        ),
        crf: int | None = typer.Option(
            None, "--crf", help="Constant rate factor (x264 default here 20; lower is better quality)."
        ),
        preset: str = typer.Option(
            DEFAULT_PRESET, "--preset", help="x264/x265 speed preset (superfast: a third of the size, slower)."
        ),
        side_by_side: bool = typer.Option(False, "--side-by-side", help="Raw on the left, enhanced on the right."),
        no_smoothing: bool = typer.Option(
            False, "--no-smoothing", help="Each frame with its own statistics (flickers)."
        ),
        time_constant: float = typer.Option(1.0, "--time-constant", help="Smoothing time constant in seconds."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Replace OUTPUT if it exists."),
        scheduler: str | None = typer.Option(
            None, "--scheduler", help="Run on Dask, a segment a task: tcp://HOST:PORT or local:N."
        ),
    ) -> None:
        """Enhance a video: keeps frame rate, timestamps and audio; prints the flicker at the end."""
        from ..io.video import VideoError, probe

        params = _method_and_params(method, sets)
        if output.exists() and not overwrite:
            raise fail(f"{output} already exists; pass --overwrite to replace it")
        try:
            total = probe(source).frames or None
        except VideoError as exc:
            raise fail(str(exc)) from None
        columns = (
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TaskProgressColumn(),
            TextColumn("{task.fields[fps]:.1f} fps"),
            TextColumn("left"),
            TimeRemainingColumn(),
        )
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGTERM, _interrupt) if main else None  # a kill removes the partial file too
        try:
            args = (
                source,
                output,
                method,
                params,
                no_smoothing,
                time_constant,
                codec,
                crf,
                preset,
                side_by_side,
                overwrite,
                total,
                columns,
            )
            if scheduler is None:
                _run_video(*args)
            else:
                from ..cluster.cli import cluster_client
                from ..cluster.video import enhance_video_on_cluster

                with cluster_client(scheduler, console) as client:
                    _run_video(*args, partial(enhance_video_on_cluster, client))
        finally:
            if main:
                signal.signal(signal.SIGTERM, previous)

    @app.command("live")
    def live_cmd(
        source: str = typer.Option(
            ..., "--source", help="Camera index (0, 1...), a video file (played at its own rate) or a stream URL."
        ),
        serve: str = typer.Option("127.0.0.1:8080", "--serve", help="HOST:PORT for the page (localhost by default)."),
        allow_host: list[str] = typer.Option(
            [],
            "--allow-host",
            help="Another name the page may be reached by, NAME or NAME:PORT "
            "(repeatable; the bound address and localhost always are).",
        ),
        method: str = typer.Option(
            DEFAULT_METHOD, "--method", "-m", callback=_check_method, help="Method name (see `clearwater methods`)."
        ),
        sets: list[str] = typer.Option([], "--set", help="Method parameter KEY=VALUE (repeatable)."),
        no_smoothing: bool = typer.Option(False, "--no-smoothing", help="Each frame with its own statistics."),
        time_constant: float = typer.Option(1.0, "--time-constant", help="Smoothing time constant in seconds."),
        loop: bool = typer.Option(True, "--loop/--no-loop", help="Play a video file again when it ends."),
        duration: float = typer.Option(0.0, "--duration", help="Stop after this many seconds (0: run until Ctrl-C)."),
    ) -> None:
        """Enhance a live source and serve the raw and enhanced views with live figures."""
        import time

        from ..stream.live import LiveEnhancer, SourceError, parse_address, parse_allow_host, serve_live

        params = _method_and_params(method, sets)
        try:
            host, port = parse_address(serve)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--serve") from None
        for name in allow_host:
            try:
                parse_allow_host(name, port)
            except ValueError as exc:
                raise typer.BadParameter(str(exc), param_hint="--allow-host") from None
        try:
            live = LiveEnhancer(
                source, method=method, params=params, smoothing=not no_smoothing, time_constant=time_constant, loop=loop
            )
        except (SourceError, ValueError) as exc:
            raise fail(str(exc)) from None
        try:
            server = serve_live(live, host, port, allow_hosts=allow_host)
        except OSError as exc:
            live.stop()
            raise fail(f"--serve {serve}: cannot listen ({exc.strerror or exc})") from None
        console.print(
            f"serving [bold]{server.url}[/] (raw and enhanced views, figures at {server.url}stats.json); Ctrl-C stops"
        )
        start = time.monotonic()
        try:
            while not live.stopped and (duration <= 0 or time.monotonic() - start < duration):
                if live.source_ended:  # a file without --loop, a camera unplugged, a stream that closed
                    time.sleep(0.5)  # let the last frame through
                    break
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            stats = live.stats()
            server.close()
            live.stop()
        typer.echo(
            f"frames in {stats['frames_in']}, out {stats['frames_out']}, dropped {stats['dropped']}; "
            f"input {stats['input_fps']} fps, output {stats['output_fps']} fps, latency {stats['latency_ms']} ms "
            f"(processing {stats['processing_ms']} ms)"
        )
        if stats["error"]:
            raise fail(stats["error"])
