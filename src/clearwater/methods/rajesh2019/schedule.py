"""The one-image path of ``rajesh2019`` (``Method.process``): the estimate's grid work
on a helper thread beside the render's first pass, the two threads sharing the bands
of the first pass, the dehazing parts and the final pass."""

from __future__ import annotations

import itertools
import threading
from typing import Any

import numba
import numpy as np

from ..._threads import helper_pool, on_one_thread
from ...ops.grid_dehaze import dehaze_rows, dehaze_setup, frame_blocks, grids, part_reads
from .fast import (
    _adaptation,
    _estimate,
    _estimate_grids,
    _estimate_limits,
    _fast_balance,
    _finish,
    _frame_limits,
    _fused_first_pass,
    _fuses,
    _render,
)

#: Chunks of rows per dehazing part in which :func:`_process`'s two threads share the
#: final pass: each thread does its own part's, then what is left of the other's. On a
#: quiet machine the parts end about together (0.4 % slower than without sharing); with
#: one core half taken by another process, 10 % faster (1080p, alternated in one
#: process, 14.2 -> 12.7 ms median).
FINAL_CHUNKS = 3

#: Bands of the first pass when :func:`_process` shares it between two threads (as they
#: come free: 16 bands of 64-72 rows at 1080p; in the ring form each band recomputes 6
#: rows of P).
PROCESS_BANDS = 16


def _process(frame: np.ndarray, **p: Any) -> np.ndarray:
    """``render(frame, estimate(frame))`` of one image, faster.

    Here the stretch limits are known to be the frame's own extremes (Eq. 6.1; not so in
    a stream, whose limits are smoothed over frames), so the first pass takes its faster
    form (``within``, the same values up to float32 rounding). The render's first pass
    needs only the stretch limits of the estimate, so with 2 threads, after the
    read that gives them (:func:`_estimate_limits`) the estimate's grid work (A and the
    white, one-threaded, :func:`_estimate_grids`) runs on a helper thread while this one
    works bands of the first pass; the helper then takes bands too, as they come free, so
    that neither core waits. (With numba's parallel loop over the bands beside the
    helper, a static split left one core's bands waiting for the core the helper held:
    slower than no overlap.) Each thread then goes from the bands straight to one part
    of the dehazing (:func:`dehaze_after_first_pass`) once the bands that part reads are done, and
    the two share the final pass in chunks of rows (:data:`FINAL_CHUNKS`). A stream,
    which smooths the estimate before rendering, goes through ``estimate`` and
    ``render``.
    """
    if not _fuses(frame, p):
        return _render(frame, _estimate(frame, **p), **p)
    within = p["clip_percent"] == 0.0  # Eq. 6.1's limits are the frame's own extremes: no value of this frame clips
    if numba.get_num_threads() < 2:
        lim = _estimate_limits(frame, p, stretch=True)
        call, nbands, first = _fused_first_pass(frame, lim, p, nbands=PROCESS_BANDS, within=within)
        call(0, nbands)
        return _finish(frame, first, _estimate_grids(frame, p, lim, want_white=True), p)
    if within:
        # the frame's extremes (0.25 ms) are all the first pass needs: meanwhile the
        # helper takes the block statistics (0.7 ms), then the rest of the estimate
        blocks = helper_pool(1).submit(on_one_thread, frame_blocks, frame, p)
        first_lim, extremes = _frame_limits(frame)
    else:
        first_lim = _estimate_limits(frame, p, stretch=True)
    call, nbands, first = _fused_first_pass(frame, first_lim, p, nbands=PROCESS_BANDS, within=within)
    threads = numba.get_num_threads()
    h, w = frame.shape[:2]
    gh = grids(h, w, p).gh
    edges = [(b * gh) // nbands for b in range(nbands + 1)]  # the bands' coarse rows (as the kernel splits them)
    bands = itertools.count()  # next() is atomic under the GIL: each band goes to one thread
    parts = itertools.count()
    done = [False] * nbands
    ready: list = []  # the Dehazing, once the estimate is in
    cond = threading.Condition()

    failed: list = []  # set by a thread that raised: the other stops waiting for it

    def wait(predicate) -> bool:
        if not predicate():
            with cond:
                cond.wait_for(lambda: failed or predicate())
        return not failed

    def fail() -> None:
        with cond:
            failed.append(True)
            cond.notify_all()

    def work_bands() -> None:
        while (b := next(bands)) < nbands and not failed:
            call(b, b + 1)
            with cond:
                done[b] = True
                cond.notify_all()

    coefs: list = [None, None]  # each part's coefficients, once its grid work is done
    chunks = [itertools.count(), itertools.count()]

    def a_part() -> None:
        # the first thread out of the bands takes the top part (its bands are done first),
        # the other the bottom one: each starts once the bands it reads are done, with no
        # hand-over between the threads; then the final pass in chunks of rows, the part's
        # own first, then what is left of the other's (FINAL_CHUNKS)
        if not wait(lambda: ready):
            return
        d = ready[0]
        rows = d.rows
        k = next(parts)
        if k >= len(rows):
            return
        lo, hi = part_reads(h, w, p, *rows[k])
        need = [b for b in range(nbands) if edges[b] < hi and edges[b + 1] > lo]
        if not wait(lambda: all(done[b] for b in need)):
            return
        if len(rows) == 1:  # a small frame: its one part on every thread
            numba.set_num_threads(threads)
            dehaze_rows(d, *rows[k])
            return
        coef = d.coefficients(*rows[k])
        with cond:
            coefs[k] = coef
            cond.notify_all()
        n = FINAL_CHUNKS
        for j in (k, 1 - k):
            y0, y1 = rows[j]
            while (c := next(chunks[j])) < n:
                if not wait(lambda j=j: coefs[j] is not None):
                    return
                d.final_rows(coefs[j], y0 + (y1 - y0) * c // n, y0 + (y1 - y0) * (c + 1) // n)

    def this_thread() -> None:
        try:
            work_bands()
            a_part()
        except BaseException:
            fail()
            raise

    def helper() -> None:
        try:
            lim = (
                _estimate_limits(frame, p, stretch=True, blocks=blocks.result(), extremes=extremes)
                if within
                else first_lim
            )
            stats = _estimate_grids(frame, p, lim, want_white=True)
            setup = dehaze_setup(frame, first, stats, p, _adaptation(stats, p))
            with cond:
                ready.append(setup)
                cond.notify_all()
            work_bands()
            a_part()
        except BaseException:
            fail()
            raise

    job = helper_pool(1).submit(on_one_thread, helper)
    try:
        on_one_thread(this_thread)
    finally:
        job.result()  # (the helper's error, if it raised; it has stopped waiting for this thread's if this one did)
    out = ready[0].out
    return _fast_balance(out, p["balance_clip"]) if p["balance"] else out
