"""Cold builds: the slowest FE comparisons solved in a helper process ahead of need.

On an empty cache most of a report's time goes into a few FE comparisons (the
Argyris second-gradient solves of the static vertex pull and of Fig 8) while the
first sections, which need none of them, spend theirs compiling and stepping the
lattice. A :class:`Prefetcher` hands those comparisons to one helper process at
the start of the build; it fills the on-disk caches, and the section that needs
a comparison waits for it and then reads the cached solves. Nothing is taken
from the helper but the caches it filled: the section computes its own
comparison, so a helper that fails or is killed costs time, never a result.

A comparison the report has finished before (same scene, same code) is marked in
the cache, and a warm build starts no helper at all.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import warnings
from collections.abc import Iterable
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

import numpy as np

from ..engine import Store, content_key

__all__ = ["PREFETCH", "Prefetcher"]

log = logging.getLogger(__name__)

#: ``(scene, section title prefix)`` of the comparisons worth solving ahead (the
#: second-gradient ones, 20-30 s each cold; the others take 1-3 s), in the order
#: the sections need them; only those of the sections being built are prefetched.
PREFETCH: tuple[tuple[str, str], ...] = (
    ("fig5-static-sni", "Fig 4/5 (b)"),
    ("fig8-sni", "Fig 8"),
)

#: Cache namespace of the "this comparison was finished" marks.
NAMESPACE = "report-compared"


def _warm(scene: Any) -> None:
    """In the helper: run the comparison for its side effect, the filled caches."""
    from ..engine import compare_scene

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        compare_scene(scene)


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity on this platform
        return os.cpu_count() or 1


class Prefetcher:
    """Comparisons solved ahead in one helper process.

    Parameters
    ----------
    root : cache root of the marks
    enabled : False (no cache, or one worker) makes every method a no-op
    """

    def __init__(self, root: Any, *, enabled: bool = True) -> None:
        self.store = Store(NAMESPACE, root, enabled=enabled)
        self.enabled = enabled
        self._futures: dict[str, Future] = {}
        self._pool: ProcessPoolExecutor | None = None

    @staticmethod
    def _key(scene: Any) -> str:
        return content_key("continuum", model=scene.model, run=scene.run, continuum=scene.continuum)

    def finished_before(self, scene: Any) -> bool:
        """Whether this comparison was finished by an earlier build (marked in the cache)."""
        return self.store.get(self._key(scene)) is not None

    def start(self, scenes: Iterable[Any]) -> list[str]:
        """Submit the comparisons of ``scenes`` not finished before; returns their names."""
        if not self.enabled:
            return []
        todo = [s for s in scenes if not self.finished_before(s)]
        for scene in todo:
            try:
                if self._pool is None:
                    mp = multiprocessing.get_context("forkserver")
                    self._pool = ProcessPoolExecutor(max_workers=1, mp_context=mp)
                self._futures[scene.name] = self._pool.submit(_warm, scene)
            except Exception as e:  # noqa: BLE001 - no helper: the sections solve it themselves
                log.info("prefetch unavailable (%s: %s)", type(e).__name__, e)
                self.enabled = False
                break
        return [s.name for s in todo if s.name in self._futures]

    def wait(self, scene: Any) -> None:
        """Wait for the helper's work on ``scene`` (if any); its errors are the section's."""
        fut = self._futures.pop(scene.name, None)
        if fut is None or fut.cancel():  # not started yet: the section is as quick alone
            return
        try:
            fut.result()
        except Exception as e:  # noqa: BLE001 - the section's own comparison reports it
            log.info("prefetch of %s failed (%s: %s)", scene.name, type(e).__name__, e)

    def done(self, scene: Any) -> None:
        """Mark ``scene``'s comparison finished (a later build prefetches nothing for it)."""
        if not self.finished_before(scene):  # a warm build reads the mark, never rewrites it
            self.store.put(self._key(scene), {"done": np.ones(1)}, {"scene": scene.name})

    def close(self) -> None:
        """Stop the helper; comparisons not started are dropped."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._futures.clear()

    @classmethod
    def for_build(cls, ctx: Any, titles: Iterable[str]) -> Prefetcher:
        """The prefetcher of a build of the sections ``titles``, started."""
        titles = list(titles)
        workers = ctx.config.workers if ctx.config.workers is not None else _cores()
        pre = cls(ctx.cache_dir, enabled=ctx.config.use_cache and workers > 1)
        wanted = [n for n, sec in PREFETCH if any(t.startswith(sec) for t in titles)]
        if pre.enabled and wanted:
            pre.start(ctx.scene(n) for n in wanted)
        return pre
