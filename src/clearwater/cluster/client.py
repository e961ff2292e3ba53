"""Open a Dask client from a ``--scheduler`` address.

Two forms are accepted:

- ``tcp://HOST:PORT`` (or ``tls://``, ``ws://``...): a scheduler that is already
  running (``dask scheduler`` by hand, ``dask-jobqueue`` on a SLURM or PBS queue,
  ``dask-kubernetes``). Its workers must have clearwater installed and see the same
  input and output paths as this machine.
- ``local:N``: a ``LocalCluster`` of N worker processes on this machine, one thread
  each, closed again when the run ends.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["parse_scheduler", "open_client", "dashboard_line"]

#: Seconds to wait for a remote scheduler to answer before giving up.
CONNECT_TIMEOUT = 20
_PROTOCOLS = ("tcp", "tls", "ws", "wss", "inproc", "ucx")


def parse_scheduler(address: str) -> tuple[str, str | int]:
    """Split a ``--scheduler`` value into ``("local", N)`` or ``("remote", address)``.

    Raises ValueError naming the option and the value when it is neither form.
    """
    text = (address or "").strip()
    local = re.fullmatch(r"local:(\d+)", text)
    if local:
        n = int(local.group(1))
        if n < 1:
            raise ValueError(f"--scheduler {address!r}: local:N needs at least 1 worker, got {n}")
        return "local", n
    remote = re.fullmatch(r"([a-z]+)://(\S+)", text)
    if remote and remote.group(1) in _PROTOCOLS and remote.group(2):
        return "remote", text
    raise ValueError(
        f"--scheduler {address!r}: expected tcp://HOST:PORT (a running Dask scheduler) "
        "or local:N (N worker processes here)"
    )


def _has_bokeh() -> bool:
    try:
        import bokeh  # noqa: F401 - the dashboard needs it
    except ImportError:
        return False
    return True


@contextmanager
def open_client(address: str) -> Iterator[distributed.Client]:  # noqa: F821 - imported lazily
    """A ``distributed.Client`` for ``address`` (see :func:`parse_scheduler`), closed on exit.

    Raises ValueError for a malformed address or a scheduler that cannot be reached.
    """
    kind, value = parse_scheduler(address)
    from distributed import Client, LocalCluster

    if kind == "local":
        cluster = LocalCluster(
            n_workers=int(value),
            threads_per_worker=1,
            processes=True,
            dashboard_address="127.0.0.1:0" if _has_bokeh() else None,
            silence_logs=logging.CRITICAL,
        )
        try:
            client = Client(cluster)
        except BaseException:
            cluster.close()
            raise
        try:
            yield client
        finally:
            client.close()
            cluster.close()
        return
    try:
        client = Client(value, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"--scheduler {address}: cannot connect ({reason})") from None
    try:
        yield client
    finally:
        client.close()


def dashboard_line(client) -> str:
    """One line saying where the cluster's Dask dashboard is, or why there is none."""
    workers = len(client.scheduler_info().get("workers", {}))
    link = None
    try:
        link = client.dashboard_link
    except Exception:  # noqa: BLE001 - a scheduler without a dashboard
        link = None
    services = client.scheduler_info().get("services", {})
    if link and "dashboard" in services:
        return f"scheduler {client.scheduler.address}, {workers} worker(s); dashboard {link}"
    return (
        f"scheduler {client.scheduler.address}, {workers} worker(s); no dashboard (a scheduler serves one when it "
        "has bokeh>=3.1 and was not started with --no-dashboard)"
    )
