"""Run one function over many items as Dask tasks, and hand back each item as it finishes.

Only the items (paths and settings, a few hundred bytes) travel through the scheduler:
each worker reads its input from the shared filesystem and writes its output there
itself. Every task runs the function with one thread of OpenCV and numba (a worker
process is one core; start workers with ``--nthreads 1`` and one process a core).

A worker that dies mid-task (killed, out of memory) is noticed by the scheduler, which
runs its tasks again on the others: the outputs are written atomically, so a task that
ran twice leaves one complete file. An exception raised by the function comes back
with its type when that pickles, else as :class:`TaskError` with the same message,
so the reason printed is the one a local run prints.
"""

from __future__ import annotations

import pickle
import threading
import time
import uuid
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

__all__ = ["TaskError", "Batch", "Done", "DRAIN_TIMEOUT"]

T = TypeVar("T")

#: Seconds to wait, after a cancel, for the tasks already running to end, so that none
#: is stopped with its output half-written (a task cannot be stopped from outside).
DRAIN_TIMEOUT = 60.0

_lock = threading.Lock()
_in_flight = 0  # tasks of this module running in this worker process
_prepared = False


class TaskError(Exception):
    """An exception from a task whose own type cannot travel back: its one-line message."""


def _travels(exc: BaseException) -> bool:
    try:
        clone = pickle.loads(pickle.dumps(exc))
    except Exception:  # noqa: BLE001 - anything that stops a round trip
        return False
    return type(clone) is type(exc) and str(clone) == str(exc)


def _prepare_worker() -> None:
    """Once per worker process: keep freed frame-sized buffers for reuse.

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which also fixes
    glibc's mmap threshold at its 128 KiB default: every frame buffer is then mapped,
    faulted in and unmapped again. Measured on the shared 2-core machine, the 720p
    sample video as one segment took 9.6-10.2 s of CPU in a worker against 5.5-5.7 s in
    a plain process. :func:`clearwater.ros._malloc.keep_large_buffers` undoes it (freed
    memory up to 256 MiB is kept by the process instead of returned to the OS).
    """
    global _prepared
    if not _prepared:
        from ..ros._malloc import keep_large_buffers

        keep_large_buffers()
        _prepared = True


def _task(fn: Callable, item: Any, args: tuple, kwargs: dict, threads: int) -> Any:
    """Run ``fn(item, *args, **kwargs)`` on a worker, counted as in flight."""
    global _in_flight
    with _lock:
        _in_flight += 1
        _prepare_worker()
    try:
        if threads:
            from .._threads import get_threads, set_threads

            if get_threads() != (threads, threads):  # OpenCV rebuilds its pool on every set: only when it changes
                set_threads(threads)
        try:
            return fn(item, *args, **kwargs)
        except Exception as exc:
            if _travels(exc):
                raise
            raise TaskError(str(exc) or type(exc).__name__) from None
    finally:
        with _lock:
            _in_flight -= 1


def _busy() -> int:
    """Tasks of this module running in this worker process now (for :meth:`Batch.cancel`)."""
    return _in_flight


@dataclass(frozen=True)
class Done(Generic[T]):
    """A finished task: its item, its future, and what it gave (a value or an exception)."""

    item: T
    future: Any
    outcome: Any

    def result(self) -> Any:
        """The function's return value; raises what it raised (or KilledWorker, CancelledError)."""
        if self.future.status == "error":
            _typ, exc, tb = self.outcome
            raise exc.with_traceback(tb)
        if isinstance(self.outcome, BaseException) and self.future.cancelled():
            raise self.outcome
        return self.outcome


class Batch(Generic[T]):
    """``fn(item, *args, **kwargs)`` submitted as one task an item.

    Use as a context manager: leaving it with an exception (Ctrl-C) cancels what has
    not run and waits for the running tasks to end (see :meth:`cancel`).

    Parameters
    ----------
    client : distributed.Client
    fn : callable
        A module-level function (workers import it by name).
    items : iterable
        One task each; small values (paths), never image data.
    name : str
        Prefix of the task keys (what the dashboard shows).
    threads : int
        OpenCV and numba threads inside each task (0 leaves them as the worker has them).
    """

    def __init__(
        self,
        client,
        fn: Callable,
        items: Iterable[T],
        *args: Any,
        name: str = "clearwater",
        threads: int = 1,
        **kwargs: Any,
    ) -> None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
            raise ValueError(f"threads must be a non-negative integer, got {threads!r}")
        self.client = client
        self.items = list(items)
        token = uuid.uuid4().hex[:8]
        n = len(self.items)
        self.futures = (
            client.map(
                _task,
                [fn] * n,
                self.items,
                [args] * n,
                [kwargs] * n,
                [threads] * n,
                key=[f"{name}-{token}-{i}" for i in range(n)],
                pure=False,
            )
            if n
            else []
        )
        self._item = {f.key: item for f, item in zip(self.futures, self.items, strict=True)}

    def as_completed(self) -> Iterator[Done[T]]:
        """Each item with its future, in the order they finish."""
        from distributed import as_completed

        for future, outcome in as_completed(self.futures, with_results=True, raise_errors=False):
            yield Done(self._item[future.key], future, outcome)

    def cancel(self, *, timeout: float = DRAIN_TIMEOUT) -> None:
        """Cancel every task, then wait up to ``timeout`` s for those already running to end.

        A running task cannot be stopped from outside, and it writes its output
        atomically: waiting for it means the cluster is not torn down (``local:N``)
        while a file is being written.
        """
        self.client.cancel(self.futures, force=True)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                busy = self.client.run(_busy)
            except Exception:  # noqa: BLE001 - workers gone: nothing left running
                return
            if not any(busy.values()):
                return
            time.sleep(0.1)

    def __enter__(self) -> Batch[T]:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.cancel()
        else:
            for future in self.futures:
                future.release()
