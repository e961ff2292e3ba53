"""Run methods over datasets: one cached record per (dataset, image, method).

Each record holds the metrics of :func:`clearwater.metrics.score` (no-reference
always, full-reference when the item has a reference), the time the method took,
the feature matches of :mod:`clearwater.bench.features`, 32-bin RGB histograms of
the output (for the report's before/after plots) and the paths of two downscaled
copies (a thumbnail and a larger view). Records are JSON files under
``OUTDIR/cache/<dataset>/<method>/<image>.json``, written atomically, so an
interrupted run resumes and adding a method runs only what is new. The pseudo
method ``input`` scores the raw images themselves (the "originals" of the thesis).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .._image import to_uint8
from ..io import read_image, write_image
from ..io.errors import ImageReadError
from ..io.image import replacement_mode
from .datasets import Dataset, Item
from .features import count_homography_inliers, detectors_available, synthetic_view

__all__ = ["Job", "RunSettings", "run_jobs", "make_jobs", "INPUT", "THUMB_SIDE", "VIEW_SIDE"]

INPUT = "input"
THUMB_SIDE = 200
VIEW_SIDE = 900
_HIST_BINS = 32


@dataclass(frozen=True)
class RunSettings:
    outdir: Path
    resize: tuple[int, int] | None = None
    uiqm_variant: str = "funiegan"
    uciqe_variant: str = "matlab"
    features: bool = True


@dataclass(frozen=True)
class Job:
    dataset: str
    item: Item
    method: str

    def key(self, settings: RunSettings) -> Path:
        stem = self.item.name.replace(os.sep, "__")
        tag = hashlib.sha1(
            repr((settings.resize, settings.uiqm_variant, settings.uciqe_variant, settings.features)).encode()
        ).hexdigest()[:8]
        return settings.outdir / "cache" / tag / self.dataset / self.method / f"{stem}.json"


def make_jobs(datasets: Iterable[Dataset], methods: Iterable[str]) -> list[Job]:
    methods = list(methods)
    return [Job(ds.name, item, m) for ds in datasets for item in ds.items for m in [INPUT, *methods]]


def _atomic_json(path: Path, record: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = replacement_mode(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(record, fh)
        os.fchmod(fh.fileno(), mode)  # mkstemp's 0600 would make the cache owner-only
    os.replace(tmp, path)


def _shrink(image: np.ndarray, side: int) -> np.ndarray:
    h, w = image.shape[:2]
    scale = side / max(h, w)
    if scale >= 1:
        return image
    return cv2.resize(image, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)


def _histogram(image: np.ndarray) -> list[list[float]]:
    q = (image.reshape(-1, 3).astype(np.intp) * _HIST_BINS) >> 8
    counts = np.stack([np.bincount(q[:, c], minlength=_HIST_BINS) for c in range(3)]).astype(np.float64)
    return (counts / max(1, q.shape[0])).round(5).tolist()


def _clean(value):
    if value is None:
        return None
    if isinstance(value, (float, np.floating)) and not math.isfinite(float(value)):
        return None
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def _load(path: Path, resize: tuple[int, int] | None) -> np.ndarray:
    image = to_uint8(read_image(path))
    if resize is not None and (image.shape[1], image.shape[0]) != resize:
        image = cv2.resize(image, resize, interpolation=cv2.INTER_AREA)
    return image


def _save_copies(image: np.ndarray, base: Path) -> dict[str, str]:
    out = {}
    for kind, side in (("thumb", THUMB_SIDE), ("view", VIEW_SIDE)):
        path = base.with_name(f"{base.name}.{kind}.jpg")
        write_image(path, _shrink(image, side))
        out[kind] = str(path)
    return out


def run_one(job: Job, settings: RunSettings) -> dict:
    """Compute one record (no caching here); raises on unreadable input."""
    from .. import enhance
    from ..metrics import score

    raw = _load(job.item.path, settings.resize)
    ref = _load(job.item.reference, (raw.shape[1], raw.shape[0])) if job.item.reference is not None else None
    stem = job.item.name.replace(os.sep, "__").rsplit(".", 1)[0]
    images_dir = settings.outdir / "images" / job.dataset
    notes: list[str] = []
    if job.method == INPUT:
        out, ms = raw, None
    else:
        enhance(raw[:16, :16], method=job.method)  # warm-up (JIT, caches) outside the timing
        t0 = time.perf_counter()
        out = enhance(raw, method=job.method)
        ms = (time.perf_counter() - t0) * 1000.0
    metrics = {
        k: _clean(v)
        for k, v in score(out, ref, uiqm_variant=settings.uiqm_variant, uciqe_variant=settings.uciqe_variant).items()
    }
    notes.extend(metrics.pop("notes", None) or [])
    if ms is not None:
        metrics["ms"] = ms
        metrics["ms_per_mp"] = ms / (raw.shape[0] * raw.shape[1] / 1e6)
    if settings.features:
        # the enhanced output and its second view (next frame, or the fixed synthetic
        # view of the raw image), each enhanced on its own; for "input" both are raw
        other = _load(job.item.pair, (raw.shape[1], raw.shape[0])) if job.item.pair is not None else synthetic_view(raw)
        other_out = other if job.method == INPUT else enhance(other, method=job.method)
        for det in detectors_available():
            metrics[f"{det}_matches"] = count_homography_inliers(out, other_out, detector=det)
    record = {
        "dataset": job.dataset,
        "image": job.item.name,
        "method": job.method,
        "width": int(raw.shape[1]),
        "height": int(raw.shape[0]),
        "metrics": metrics,
        "notes": notes,
        "hist": _histogram(out),
        "files": _save_copies(out, images_dir / job.method / stem),
    }
    if job.method == INPUT and ref is not None:
        record["reference_files"] = _save_copies(ref, images_dir / "reference" / stem)
        record["reference_hist"] = _histogram(ref)
    return record


def _worker_init(threads: int) -> None:
    cv2.setNumThreads(threads)
    try:
        import numba

        numba.set_num_threads(max(1, threads))
    except (ImportError, ValueError):
        pass


def _run_cached(job: Job, settings: RunSettings) -> tuple[dict | None, str | None]:
    try:
        record = run_one(job, settings)
    except ImageReadError as exc:  # the file's fault, whatever the method: "path: reason"
        return None, str(exc)
    except Exception as exc:  # one bad file or method must not stop the run
        return None, f"{job.item.path} [{job.method}]: {exc}"
    _atomic_json(job.key(settings), record)
    return record, None


def run_jobs(
    jobs: list[Job],
    settings: RunSettings,
    *,
    workers: int = 1,
    progress: Callable[[Job], None] | None = None,
    client=None,
) -> tuple[list[dict], list[str]]:
    """Run what is not cached yet; return every record and the failures ('file [method]: why').

    With a ``distributed.Client``, each record is a task on its cluster (``workers`` is
    then unused); the workers write the cache, so an interrupted run resumes all the same.
    """
    records: list[dict] = []
    failures: list[str] = []
    todo: list[Job] = []
    for job in jobs:
        path = job.key(settings)
        if path.is_file():
            try:
                records.append(json.loads(path.read_text()))
                if progress:
                    progress(job)
                continue
            except (OSError, json.JSONDecodeError):
                pass  # a damaged cache entry is recomputed
        todo.append(job)
    if client is not None:
        from ..cluster.tasks import Batch

        with Batch(client, _run_cached, todo, settings, name="bench") as batch:
            for done in batch.as_completed():
                rec, err = done.result()
                records.extend([rec] if rec else [])
                failures.extend([err] if err else [])
                if progress:
                    progress(done.item)
    elif workers <= 1:
        for job in todo:
            rec, err = _run_cached(job, settings)
            records.extend([rec] if rec else [])
            failures.extend([err] if err else [])
            if progress:
                progress(job)
    else:
        with ProcessPoolExecutor(max_workers=workers, initializer=_worker_init, initargs=(1,)) as pool:
            futures = {pool.submit(_run_cached, job, settings): job for job in todo}
            for fut in as_completed(futures):
                rec, err = fut.result()
                records.extend([rec] if rec else [])
                failures.extend([err] if err else [])
                if progress:
                    progress(futures[fut])
    return records, list(dict.fromkeys(failures))  # an unreadable file fails every method's job alike
