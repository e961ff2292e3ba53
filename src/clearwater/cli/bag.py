"""``clearwater bag INPUT OUTPUT --topic TOPIC``: add an enhanced image topic to a ROS bag."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from ..api import DEFAULT_METHOD
from ._common import console, fail


def bag(
    input: Path = typer.Argument(..., metavar="INPUT", help="ROS 1 .bag file or ROS 2 bag folder (sqlite3 or mcap)."),
    output: Path = typer.Argument(..., metavar="OUTPUT", help="Output bag of the same kind; must not exist."),
    topic: str = typer.Option(..., "--topic", help="Image topic to enhance (sensor_msgs/Image or CompressedImage)."),
    out_topic: Optional[str] = typer.Option(None, "--out-topic", help="Enhanced topic (default: the namespace of TOPIC + image_enhanced)."),
    method: str = typer.Option(DEFAULT_METHOD, "--method", help="Enhancement method (see `clearwater methods`)."),
    set_: List[str] = typer.Option([], "--set", help="A method parameter, KEY=VALUE (repeatable)."),
    smoothing: bool = typer.Option(True, "--smoothing/--no-smoothing", help="Smooth the method's statistics over time."),
    time_constant: float = typer.Option(1.0, "--time-constant", help="Smoothing time constant in seconds."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Run on Dask, a window of bag time a task: tcp://HOST:PORT or local:N."),
) -> None:
    """Copy a bag with every message unchanged and add the enhanced image topic."""
    from ..io.bag import BagError, process_bag
    from ..methods import get_method
    from ..ros._malloc import keep_large_buffers

    keep_large_buffers()  # frame-sized buffers are reused instead of faulted in per frame
    try:
        params = get_method(method).parse_overrides(set_)
    except ValueError as exc:
        raise fail(str(exc))
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=False) as progress:
        task = progress.add_task(f"{topic} -> enhancing", total=None)

        def on_frame(done: int, total: int) -> None:
            progress.update(task, completed=done, total=total)

        try:
            if scheduler is None:
                summary = process_bag(input, output, topic=topic, out_topic=out_topic, method=method, params=params,
                                      smoothing=smoothing, time_constant=time_constant, progress=on_frame)
            else:
                from ..cluster.bag import process_bag_on_cluster
                from ..cluster.cli import cluster_client

                with cluster_client(scheduler, console) as client:
                    summary = process_bag_on_cluster(client, input, output, topic=topic, out_topic=out_topic, method=method,
                                                     params=params, smoothing=smoothing, time_constant=time_constant,
                                                     progress=on_frame)
        except (BagError, FileExistsError, ValueError) as exc:
            raise fail(str(exc))
    note = f", {summary.frames_malformed} malformed skipped" if summary.frames_malformed else ""
    console.print(f"wrote {summary.output}: {summary.messages_copied} messages copied, "
                  f"{summary.frames_enhanced} frames on {summary.out_topic}{note}", highlight=False)


def register(app: typer.Typer) -> None:
    """Add ``clearwater bag`` to the app."""
    app.command("bag")(bag)
