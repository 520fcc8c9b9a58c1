"""Cold builds: the slowest FE work of a report done in a helper process ahead of need.

On an empty cache most of a report's time goes into FE work that needs no
compiled lattice kernel: the Argyris second-gradient comparisons of the static
vertex pull and of Fig 8, and the identification fits of the identified-continua
section (all of their lattices are solved by the direct equilibrium). The first
sections meanwhile spend their time compiling and stepping the lattice. A
:class:`Prefetcher` queues that work as named *jobs* for one helper process at
the start of the build; a job fills the on-disk caches, and the section that
needs it waits for it and then reads the cached results. Nothing is taken from
the helper but the caches it filled: the section computes its own result, so a
helper that fails or is killed costs time, never a result.

The queue is shared work, not a reservation: the helper takes jobs from the
front, one at a time, and a section that reaches a job the helper has not
started takes it off the queue and does it itself. A section with several jobs
asks for them from the back of the queue, so that it and the helper work
towards each other instead of on the same job.

A job the report has finished before (same inputs, same code) is marked in the
cache, and a warm build starts no helper at all.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import threading
import warnings
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..engine import Store, content_key

__all__ = ["Job", "Prefetcher", "compare_job", "register_jobs"]

log = logging.getLogger(__name__)

#: Cache namespace of the "this job was finished" marks.
NAMESPACE = "report-compared"


@dataclass(frozen=True)
class Job:
    """One piece of work for the helper.

    Attributes
    ----------
    name : str
        What the section asks for (unique in a build).
    fn : callable
        A module-level function (it is pickled to the helper); called as ``fn(*args)``
        for its side effect, the filled caches.
    args : tuple
    key : str
        Cache key of the job's "finished" mark: everything its result depends on.
    """

    name: str
    fn: Callable[..., Any]
    args: tuple
    key: str


def _warm(scene: Any) -> None:
    """In the helper: run the comparison for its side effect, the filled caches."""
    from ..engine import compare_scene

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        compare_scene(scene)


def compare_job(scene: Any) -> Job:
    """The job of ``compare_scene(scene)``, named by the scene (as the context asks for it)."""
    key = content_key("continuum", model=scene.model, run=scene.run, continuum=scene.continuum)
    return Job(scene.name, _warm, (scene,), key)


#: ``(section title prefix, jobs(ctx) -> list of Job)`` registered by section modules
_JOB_SOURCES: list[tuple[str, Callable[[Any], list[Job]]]] = []


def register_jobs(section: str, jobs: Callable[[Any], list[Job]]) -> None:
    """Let the section whose title starts with ``section`` queue ``jobs(ctx)`` for the helper.

    A section registers the FE work worth doing ahead: the second-gradient
    comparisons (5-30 s each cold; the others take 1-3 s) and the identification
    fits. Jobs are queued in the order of the sections being built.
    """
    _JOB_SOURCES[:] = [s for s in _JOB_SOURCES if s[0] != section]
    _JOB_SOURCES.append((section, jobs))


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity on this platform
        return os.cpu_count() or 1


class Prefetcher:
    """Jobs done ahead in one helper process, one at a time, front of the queue first.

    Parameters
    ----------
    root : cache root of the marks
    enabled : False (no cache, or one worker) makes every method a no-op
    """

    def __init__(self, root: Any, *, enabled: bool = True) -> None:
        self.store = Store(NAMESPACE, root, enabled=enabled)
        self.enabled = enabled
        self._lock = threading.Lock()
        self._queue: deque[Job] = deque()
        self._running: tuple[Job, Future] | None = None
        self._names: set[str] = set()  # every job queued in this build
        self._pool: ProcessPoolExecutor | None = None

    def finished_before(self, job: Job) -> bool:
        """Whether this job was finished by an earlier build (marked in the cache)."""
        return self.store.get(job.key) is not None

    def start(self, jobs: Iterable[Job]) -> list[str]:
        """Queue the jobs not finished before and not queued already; returns their names."""
        if not self.enabled:
            return []
        todo = []
        for job in jobs:  # a job two sections ask for is queued once
            if job.name not in self._names and not self.finished_before(job):
                self._names.add(job.name)
                todo.append(job)
        with self._lock:
            self._queue.extend(todo)
        self._next()
        return [j.name for j in todo if self.enabled]

    def _next(self, _done: Future | None = None) -> None:
        """Hand the front job to the helper when it is free (also its done-callback)."""
        with self._lock:
            if _done is not None and self._running is not None and self._running[1] is _done:
                self._running = None
            if self._running is not None or not self._queue or not self.enabled:
                return
            job = self._queue.popleft()
            try:
                if self._pool is None:
                    mp = multiprocessing.get_context("forkserver")
                    self._pool = ProcessPoolExecutor(max_workers=1, mp_context=mp)
                fut = self._pool.submit(job.fn, *job.args)
            except Exception as e:  # noqa: BLE001 - no helper: the sections do it themselves
                log.info("prefetch unavailable (%s: %s)", type(e).__name__, e)
                self.enabled = False
                self._queue.clear()
                return
            self._running = (job, fut)
        fut.add_done_callback(self._next)

    def queued(self) -> list[str]:
        """Names of the jobs not handed to the helper yet, front first."""
        with self._lock:
            return [j.name for j in self._queue]

    def wait(self, name: str) -> None:
        """Before doing job ``name``: take it back if the helper has not started it, else
        wait for the helper's work (its errors are the section's to meet)."""
        with self._lock:
            for job in self._queue:
                if job.name == name:
                    self._queue.remove(job)
                    return
            running = self._running
        if running is None or running[0].name != name:
            return
        try:
            running[1].result()
        except Exception as e:  # noqa: BLE001 - the section's own computation reports it
            log.info("prefetch of %s failed (%s: %s)", name, type(e).__name__, e)

    def done(self, job: Job) -> None:
        """Mark ``job`` finished, by whoever did it (a later build queues nothing for it)."""
        if not self.finished_before(job):  # a warm build reads the mark, never rewrites it
            self.store.put(job.key, {"done": np.ones(1)}, {"job": job.name})

    def close(self) -> None:
        """Stop the helper; jobs not started are dropped."""
        with self._lock:
            self._queue.clear()
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        self._running = None

    @classmethod
    def for_build(cls, ctx: Any, titles: Iterable[str]) -> Prefetcher:
        """The prefetcher of a build of the sections ``titles``, started.

        The job sources are registered by the section modules: they must be
        imported first (:func:`~comparisons.report.registered_sections` does).
        """
        titles = list(titles)
        workers = ctx.config.workers if ctx.config.workers is not None else _cores()
        pre = cls(ctx.cache_dir, enabled=ctx.config.use_cache and workers > 1)
        if not pre.enabled:
            return pre
        jobs = []
        for title in titles:  # document order: what the first sections need comes first
            for sec, source in _JOB_SOURCES:
                if title.startswith(sec):
                    jobs += source(ctx)
        if jobs:
            pre.start(jobs)
        return pre
