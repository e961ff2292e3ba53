"""Enhance image files on a Dask cluster: one file, one task.

The task is the same per-file function a local ``clearwater enhance`` runs (read,
enhance, write atomically), so the outputs are the same bytes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["EnhanceSummary", "enhance_files", "failure_reason"]


@dataclass
class EnhanceSummary:
    """What :func:`enhance_files` did: outputs written, skipped (existed), failures (path, reason)."""

    written: list[Path] = field(default_factory=list)
    skipped: list[Path] = field(default_factory=list)
    failures: list[tuple[Path, str]] = field(default_factory=list)


def failure_reason(source: Path, exc: BaseException) -> str:
    """The one-line reason for a failed file, without the ``"<path>: "`` its message may start with."""
    reason = str(exc) if str(exc) else type(exc).__name__
    prefix = f"{source}: "
    return reason[len(prefix) :] if reason.startswith(prefix) else reason


def enhance_files(
    client,
    inputs: Iterable[str | Path],
    output: str | Path,
    *,
    method: str = "clearwater",
    params: Mapping[str, Any] | None = None,
    overwrite: bool = False,
    max_pixels: int | None = None,
    progress: Callable[[Path], None] | None = None,
) -> EnhanceSummary:
    """Enhance image files and folders into ``output`` on the cluster behind ``client``.

    Parameters
    ----------
    client : distributed.Client
        A connected client; its workers must see ``inputs`` and ``output`` at the same paths.
    inputs, output
        As for ``clearwater enhance INPUT... -o OUTPUT``: folders are searched
        recursively and mirrored under ``output``.
    method, params
        A registered method and its parameters.
    overwrite : bool
        Replace outputs that exist (otherwise they are skipped).
    max_pixels : int or None
        Refuse larger images (default: the library's limit).
    progress : callable or None
        Called with each finished input's path.

    Returns
    -------
    EnhanceSummary

    Raises
    ------
    ValueError
        Unknown method or parameter, or a plan that would write into an input.
    """
    from ..cli.enhance import Settings, _process_task, default_max_memory, plan_jobs
    from ..io.image import DEFAULT_MAX_PIXELS
    from ..methods import get_method
    from .tasks import Batch

    m = get_method(method)
    values = m.resolve(dict(params or {}))
    limit = DEFAULT_MAX_PIXELS if max_pixels is None else int(max_pixels)
    if limit < 1:
        raise ValueError(f"max_pixels must be at least 1, got {max_pixels!r}")
    jobs, _notes = plan_jobs([Path(p) for p in inputs], Path(output))
    summary = EnhanceSummary()
    todo = []
    for job in jobs:
        if overwrite or not job.target.exists():
            todo.append(job)
        else:
            summary.skipped.append(job.target)
    memory = default_max_memory()
    cfg = Settings(m.name, values, limit, False, memory, f"--max-memory {memory} bytes")
    with Batch(client, _process_task, todo, cfg, name="enhance") as batch:
        for done in batch.as_completed():
            try:
                done.result()
            except Exception as exc:  # noqa: BLE001 - one bad file; the rest carry on
                summary.failures.append((done.item.source, failure_reason(done.item.source, exc)))
            else:
                summary.written.append(done.item.target)
            if progress is not None:
                progress(done.item.source)
    summary.failures.sort()
    return summary
