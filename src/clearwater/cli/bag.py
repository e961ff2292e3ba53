"""``clearwater bag INPUT OUTPUT [--topic TOPIC]...``: add enhanced image topics to a ROS bag."""

from __future__ import annotations

import signal
import threading
from pathlib import Path

import typer
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from ..api import DEFAULT_METHOD
from ._common import console, fail


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


class _Bar:
    """A progress bar drawn from the first frame on, so an early error leaves none behind."""

    def __init__(self, description: str) -> None:
        self.description = description
        self.progress: Progress | None = None

    def __call__(self, done: int, total: int) -> None:
        if self.progress is None:
            columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
            self.progress = Progress(*columns, console=console, transient=False)
            self.progress.start()
            self.task = self.progress.add_task(self.description, total=total)
        self.progress.update(self.task, completed=done, total=total)

    def stop(self) -> None:
        if self.progress is not None:
            self.progress.stop()
            self.progress = None


def _on_cluster(scheduler: str, input: Path, output: Path, plan: dict[str, str], **options):
    """The bag's one image topic enhanced on Dask, a window of bag time a task."""
    if len(plan) != 1:
        raise ValueError(
            f"--scheduler enhances one image topic a run; this bag has {len(plan)} "
            f"({', '.join(plan)}): choose one with --topic"
        )
    from ..cluster.bag import process_bag_on_cluster
    from ..cluster.cli import cluster_client

    ((topic, out_topic),) = plan.items()
    with cluster_client(scheduler, console) as client:
        return process_bag_on_cluster(client, input, output, topic=topic, out_topic=out_topic, **options)


def bag(
    input: Path = typer.Argument(..., metavar="INPUT", help="ROS 1 .bag file or ROS 2 bag folder (sqlite3 or mcap)."),
    output: Path = typer.Argument(..., metavar="OUTPUT", help="Output bag of the same kind; must not exist."),
    topic: list[str] = typer.Option(
        [], "--topic", help="Image topic to enhance (repeatable; default: every Image and CompressedImage topic)."
    ),
    out_topic: str | None = typer.Option(
        None,
        "--out-topic",
        help="Enhanced topic for a single --topic (default: image_raw -> image_enhanced, X -> X_enhanced).",
    ),
    method: str = typer.Option(DEFAULT_METHOD, "--method", help="Enhancement method (see `clearwater methods`)."),
    set_: list[str] = typer.Option([], "--set", help="A method parameter, KEY=VALUE (repeatable)."),
    smoothing: bool = typer.Option(
        True, "--smoothing/--no-smoothing", help="Smooth the method's statistics over time."
    ),
    time_constant: float = typer.Option(1.0, "--time-constant", help="Smoothing time constant in seconds."),
    scheduler: str | None = typer.Option(
        None,
        "--scheduler",
        help="Run on Dask, a window of bag time a task (one image topic): tcp://HOST:PORT or local:N.",
    ),
) -> None:
    """Copy a bag with every message unchanged and add an enhanced topic beside each image topic."""
    from ..io.bag import BagError, bag_topics, process_bag, remove_stale_partials
    from ..methods import get_method
    from ..ros._malloc import keep_large_buffers

    try:
        params = get_method(method).parse_overrides(set_)
    except ValueError as exc:
        raise fail(str(exc)) from None
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _interrupt) if main else None  # a kill removes the partial output too
    try:
        for stale in remove_stale_partials(output):
            console.print(f"removed {escape(str(stale))}, left by a run that was killed", highlight=False)
        try:
            plan = bag_topics(input, topics=topic or None, out_topic=out_topic)
        except (BagError, FileExistsError, ValueError) as exc:
            raise fail(str(exc)) from None
        for name, out in plan.items():
            console.print(f"{escape(name)} -> {escape(out)}", highlight=False)
        keep_large_buffers()  # frame-sized buffers are reused instead of faulted in per frame
        bar = _Bar(f"{len(plan)} topic{'s' if len(plan) != 1 else ''}")
        try:
            if scheduler is None:
                summary = process_bag(
                    input,
                    output,
                    topics=list(plan),
                    out_topic=out_topic,
                    method=method,
                    params=params,
                    smoothing=smoothing,
                    time_constant=time_constant,
                    progress=bar,
                )
            else:
                summary = _on_cluster(
                    scheduler,
                    input,
                    output,
                    plan,
                    method=method,
                    params=params,
                    smoothing=smoothing,
                    time_constant=time_constant,
                    progress=bar,
                )
        except (BagError, FileExistsError, ValueError) as exc:
            bar.stop()  # the bar's last state first, then the error under it
            raise fail(str(exc)) from None
        finally:
            bar.stop()
    except KeyboardInterrupt:
        raise fail(f"interrupted; nothing was written to {output}", code=130) from None
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
    parts = []
    for t in summary.topics:
        note = f" ({t.frames_malformed} malformed skipped)" if t.frames_malformed else ""
        parts.append(f"{t.frames_enhanced} frames on {t.out_topic}{note}")
    console.print(
        f"wrote {escape(str(summary.output))}: {summary.messages_copied} messages copied, {', '.join(parts)}",
        highlight=False,
    )


def register(app: typer.Typer) -> None:
    """Add ``clearwater bag`` to the app."""
    app.command("bag")(bag)
