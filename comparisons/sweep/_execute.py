"""Running batches of points on dask.distributed.

:func:`dask_client` gives a client: a local cluster of single-threaded worker
processes (no dashboard, listening on 127.0.0.1 only), an existing cluster at an
address (``dask scheduler`` + ``dask worker``, dask-jobqueue, ...) or a client
the caller already has. :func:`run_batches` submits one task per batch and
hands every group of finished results to a callback as soon as they arrive, so
the caller can write its table after each one.

Interrupts: :func:`terminate_as_interrupt` turns SIGTERM into
:class:`SweepTerminated` (a ``KeyboardInterrupt``) in the main thread, so Ctrl-C
and a scheduler's kill both leave through the same ``finally`` blocks: the
futures are released, the client closed and the local cluster shut down.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import signal
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..errors import UserError
from ._task import THREAD_ENV, PointTask, one_line_error, run_points

__all__ = [
    "SweepTerminated",
    "terminate_as_interrupt",
    "dask_client",
    "batches_of",
    "run_batches",
]

logger = logging.getLogger(__name__)


class SweepTerminated(KeyboardInterrupt):
    """SIGTERM arrived while a sweep ran (handled like Ctrl-C)."""


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`SweepTerminated` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise SweepTerminated(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def dask_client(
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    env: dict[str, str] | None = None,
    timeout: float | None = None,
) -> Iterator[Any]:
    """A ``distributed.Client`` for the sweep, closed (with its cluster) on exit.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the local cluster (default: the cores).
    scheduler : str, optional
        Address of an existing scheduler, e.g. ``tcp://127.0.0.1:8786``.
    client : distributed.Client, optional
        Use this client as it is (and leave it open).
    env : dict, optional
        Extra environment of the local cluster's workers.
    timeout : float, optional
        Seconds to wait for the scheduler (default: dask's
        ``distributed.comm.timeouts.connect``, 30 s unless configured).
    """
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with _quiet_distributed():
            yield from _remote(scheduler, timeout)
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    with _quiet_distributed():
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            # the scheduler's plain HTTP routes (health, metrics) still listen: on a free
            # local port rather than on the dashboard's 8787
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            host="127.0.0.1",
            silence_logs=logging.CRITICAL,  # e.g. a heartbeat racing the shutdown
            env={**THREAD_ENV, **(env or {})},
        )
        try:
            c = Client(cluster)
            try:
                yield c
            finally:
                c.close()
        finally:
            cluster.close()


@contextlib.contextmanager
def _quiet_distributed() -> Iterator[None]:
    """distributed's INFO chatter (scheduler, nanny, worker start and stop) only with -v."""
    log = logging.getLogger("distributed")
    previous = log.level
    if not logger.isEnabledFor(logging.INFO):
        log.setLevel(logging.WARNING)
    try:
        yield
    finally:
        log.setLevel(previous)


def _remote(scheduler: str, timeout: float | None) -> Iterator[Any]:
    from distributed import Client

    try:
        c = Client(scheduler, **({} if timeout is None else {"timeout": timeout}))
    except (OSError, TimeoutError, ValueError) as e:
        raise UserError(f"--scheduler: cannot reach {scheduler} ({_first_line(e)})") from None
    try:
        yield c
    finally:
        c.close()


def _first_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return text or type(e).__name__


def batches_of(points: Sequence[PointTask], size: int) -> list[list[PointTask]]:
    """``points`` cut into consecutive batches of ``size`` (the last may be shorter)."""
    if size < 1:
        raise UserError(f"--batch: must be >= 1 (got {size})")
    return [list(points[i : i + size]) for i in range(0, len(points), size)]


def run_batches(
    client: Any,
    verb: str,
    batches: Sequence[list[PointTask]],
    cache_root: str | None,
    on_results: Callable[[list[dict]], None],
) -> int:
    """Run every batch as one task; call ``on_results`` with each group of finished results.

    A task that fails as a whole (a worker died, the task could not be
    unpickled) yields error results for its points. Returns the number of
    tasks submitted.
    """
    from distributed import as_completed

    futures = {}
    # a key of this call's own: a task of an interrupted run is still being cancelled on the
    # scheduler when a resumed run submits the same points, and a resubmitted key of a
    # cancelled task can come back cancelled (seen under load: finished points turned errors)
    run = uuid.uuid4().hex[:8]
    try:
        for batch in batches:
            key = (
                f"centroid-fe-sweep-{run}-"
                + hashlib.sha256("".join(p[0] for p in batch).encode()).hexdigest()[:20]
            )
            f = client.submit(run_points, verb, batch, cache_root, key=key, pure=False, retries=0)
            futures[f.key] = (f, batch)
        pending = as_completed([f for f, _ in futures.values()])
        for finished in pending.batches():
            results: list[dict] = []
            for f in finished:
                batch = futures[f.key][1]
                try:
                    results.extend(f.result())
                except Exception as e:  # noqa: BLE001 - the whole task failed: record its points
                    msg = f"task failed: {one_line_error(e)}"
                    results.extend(
                        {"point": p[0], "status": "error", "error": msg, "columns": {}, "files": {}}
                        for p in batch
                    )
                f.release()
            on_results(results)
        return len(futures)
    finally:
        live = [f for f, _ in futures.values() if not f.done()]
        if live:
            with contextlib.suppress(Exception):
                client.cancel(live)
