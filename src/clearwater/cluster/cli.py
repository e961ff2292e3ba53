"""What the commands share when they run on a cluster: connect, say where, cancel on Ctrl-C."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any

from rich.markup import escape

from .client import dashboard_line, open_client
from .tasks import Batch

__all__ = ["cluster_client", "on_cluster"]


@contextmanager
def cluster_client(scheduler: str, console) -> Iterator[Any]:
    """A client for ``--scheduler`` (one red line and exit 2 if it cannot be had),
    with the scheduler and dashboard printed; Ctrl-C inside exits 130 with one line."""
    from ..cli._common import fail

    try:
        manager = open_client(scheduler)
        client = manager.__enter__()
    except ValueError as exc:
        raise fail(str(exc)) from None
    interrupted = False
    try:
        console.print(escape(dashboard_line(client)), highlight=False)
        yield client
    except KeyboardInterrupt:
        interrupted = True
    finally:
        manager.__exit__(None, None, None)
    if interrupted:
        raise fail("interrupted: the tasks not yet run were cancelled; every output written is complete", code=130)


@contextmanager
def on_cluster(
    scheduler: str, console, fn: Callable, items: Iterable, *args: Any, name: str, **kwargs: Any
) -> Iterator[Batch]:
    """:class:`~clearwater.cluster.tasks.Batch` of ``fn(item, *args, **kwargs)`` on the
    cluster at ``scheduler``; leaving with Ctrl-C cancels it and exits 130."""
    with cluster_client(scheduler, console) as client:
        with Batch(client, fn, items, *args, name=name, **kwargs) as batch:
            yield batch
