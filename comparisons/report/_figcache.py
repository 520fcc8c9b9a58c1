"""The report's figures as SVG: rendered once per content, cached, rendered in parallel.

Writing a matplotlib figure as SVG (text layout, mathtext, constrained layout)
costs far more than building it, and most figures of a report are the same
from one build to the next. A figure is therefore keyed by what determines its
SVG -- the figure object itself, the matplotlib version and the rc parameters
in force -- and its SVG is kept in the cache store (namespace ``figures``): a
figure whose key is stored is not rendered again.

**The key** (:func:`figure_key`) is the SHA-256 of the pickled figure, pickled
with a few canonical substitutions so that the same figure built twice (in one
process or in two) gives the same bytes: matplotlib's callback registries
(whose pickling advances a counter) are left out, the back references of
transform nodes (keyed by object ids) are dropped, and sets are written
sorted. Pickling does no text layout, so it costs milliseconds per figure.

**Rendering** (:func:`render_svgs`) looks every figure up, and renders the misses
in a process pool (one worker per core, at most one per miss) when there are
at least two misses and more than one core; each worker gets the pickled
figure and the rc parameters. A single miss, a single core or a pool that
cannot start renders in this process. A damaged entry is a miss (the store
verifies a checksum), never an error.
"""

from __future__ import annotations

import hashlib
import logging
import os
import pickle
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..engine._store import DamagedEntry, Store

__all__ = [
    "FIGURE_NAMESPACE",
    "RenderStats",
    "figure_bytes",
    "figure_key",
    "rc_in_force",
    "render_svgs",
    "svg_bytes",
]

log = logging.getLogger(__name__)

#: Store namespace of the rendered figures.
FIGURE_NAMESPACE = "figures"

#: Bump when the key or the entry changes meaning.
_FORMAT = 1


class _FigurePickler(pickle.Pickler):
    """A pickler of figures: a triangulation travels as its points and triangles.

    (matplotlib keeps a compiled helper object in a triangulation once it has
    been drawn or searched, and that object cannot be pickled; it is rebuilt
    on demand from the points and triangles.)
    """

    def reducer_override(self, obj: Any) -> Any:
        from matplotlib.tri import Triangulation

        if isinstance(obj, Triangulation):
            return (type(obj), (obj.x, obj.y, obj.triangles, obj.mask))
        return NotImplemented


class _KeyPickler(_FigurePickler):
    """A figure pickler whose output is a deterministic function of the figure's content."""

    def reducer_override(self, obj: Any) -> Any:
        from matplotlib.cbook import CallbackRegistry
        from matplotlib.transforms import TransformNode

        if isinstance(obj, CallbackRegistry):
            return (dict, ())
        if isinstance(obj, TransformNode):
            state = obj.__getstate__()
            state.pop("_parents", None)  # {id(parent): weakref}: ids differ between builds
            return (type(obj), (), state)
        if isinstance(obj, set | frozenset):
            try:
                items = sorted(obj)
            except TypeError:
                items = sorted(obj, key=repr)
            return (type(obj), (items,))
        return super().reducer_override(obj)


def figure_bytes(fig: Any) -> bytes:
    """``fig`` pickled for another process (see :class:`_FigurePickler`)."""
    import io

    buf = io.BytesIO()
    _FigurePickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(fig)
    return buf.getvalue()


class _HashWriter:
    def __init__(self) -> None:
        self.h = hashlib.sha256()

    def write(self, data: Any) -> int:  # bytes, or a PickleBuffer of a large array
        self.h.update(data)
        return memoryview(data).nbytes


#: rc parameters that say where a figure is shown, not how it looks.
_NOT_LOOKS = ("backend", "backend_fallback", "interactive", "toolbar")


def rc_in_force() -> dict[str, Any]:
    """The rc parameters a figure is saved with, without the display settings."""
    import matplotlib

    return {k: v for k, v in matplotlib.rcParams.items() if k not in _NOT_LOOKS}


def _rc_text(rc: Mapping[str, Any]) -> str:
    return "\n".join(f"{k}={rc[k]!r}" for k in sorted(rc) if k not in _NOT_LOOKS)


def figure_key(fig: Any, rc: Mapping[str, Any] | None = None) -> str:
    """SHA-256 hex key of what determines ``fig``'s SVG.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Not drawn yet or drawn: the key is taken from the figure's content.
    rc : mapping, optional
        The rc parameters the figure is saved with (default: those in force).
    """
    import matplotlib

    if rc is None:
        rc = rc_in_force()
    out = _HashWriter()
    out.h.update(f"format {_FORMAT}\nmatplotlib {matplotlib.__version__}\n".encode())
    out.h.update(_rc_text(rc).encode())
    _KeyPickler(out, protocol=pickle.HIGHEST_PROTOCOL).dump(fig)
    return out.h.hexdigest()


def _key_or_none(fig: Any, rc: Mapping[str, Any]) -> str | None:
    """:func:`figure_key`, or None for a figure holding something that cannot be pickled."""
    try:
        return figure_key(fig, rc)
    except (TypeError, AttributeError, pickle.PicklingError) as e:
        log.info("figure not cached (%s: %s)", type(e).__name__, e)
        return None


def svg_bytes(fig: Any) -> bytes:
    """``fig`` saved as SVG (with the rc parameters in force)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="svg")
    return buf.getvalue()


def _render_pickled(data: bytes, rc: dict[str, Any]) -> bytes:
    """Worker: unpickle a figure and save it as SVG with the given rc parameters."""
    import matplotlib

    matplotlib.use("agg")
    with matplotlib.rc_context(rc):
        return svg_bytes(pickle.loads(data))


@dataclass
class RenderStats:
    """What :func:`render_svgs` did: figures from the cache, figures rendered, workers."""

    hits: int = 0
    rendered: int = 0
    workers: int = 1
    damaged: int = 0


def _check_svg(arrays: dict[str, np.ndarray], meta: dict) -> None:
    svg = arrays.get("svg")
    if svg is None or svg.dtype != np.uint8 or svg.ndim != 1:
        raise DamagedEntry("no SVG bytes")
    if b"<svg" not in svg[:4096].tobytes():
        raise DamagedEntry("not an SVG document")


def _workers(misses: int, workers: int | None) -> int:
    if workers is None:
        env = os.environ.get("CENTROID_FE_REPORT_WORKERS")
        workers = int(env) if env else (os.cpu_count() or 1)
    return max(1, min(int(workers), misses))


def render_svgs(
    figs: Sequence[Any],
    *,
    root: str | Path | None = None,
    use_cache: bool = True,
    workers: int | None = None,
) -> tuple[list[bytes], RenderStats]:
    """The SVG of every figure, from the cache or rendered (in parallel when it pays).

    Parameters
    ----------
    figs : matplotlib figures
    root : the cache root (default: the toolkit's cache root)
    use_cache : False renders every figure and stores nothing
    workers : processes for the misses (default: the cores, or
        ``$CENTROID_FE_REPORT_WORKERS``); 1 renders in this process

    Returns
    -------
    (svgs, stats) : the SVG bytes in the order of ``figs``, and the counts
    """
    rc = rc_in_force()
    store = Store(FIGURE_NAMESPACE, root, enabled=use_cache, compressed=True)
    keys = [_key_or_none(f, rc) for f in figs]
    out: list[bytes | None] = [None] * len(figs)
    todo: list[int] = []
    for n, key in enumerate(keys):
        got = None if key is None else store.get(key, check=_check_svg)
        if got is None:
            todo.append(n)
        else:
            out[n] = got[0]["svg"].tobytes()
    stats = RenderStats(hits=len(figs) - len(todo), rendered=len(todo), damaged=store.damaged)
    first_seen: dict[str | int, int] = {}
    ident = [n if k is None else k for n, k in enumerate(keys)]  # an uncacheable figure: itself
    unique = [n for n in todo if first_seen.setdefault(ident[n], n) == n]
    # a figure that cannot be pickled cannot travel to a worker either
    remote = [n for n in unique if keys[n] is not None]
    stats.workers = _workers(len(remote), workers) if remote else 1
    rendered: dict[int, bytes] = {}
    if stats.workers > 1:
        try:
            rendered = _render_in_pool([figs[n] for n in remote], rc, stats.workers, remote)
        except Exception as e:  # noqa: BLE001 - a pool that cannot run: render here
            log.info("figure pool unavailable (%s: %s); rendering serially", type(e).__name__, e)
            rendered, stats.workers = {}, 1
    for n in unique:
        if n not in rendered:
            rendered[n] = svg_bytes(figs[n])
    for n in todo:
        svg = rendered[first_seen[ident[n]]]
        out[n] = svg
        if keys[n] is not None and n == first_seen[ident[n]]:
            store.put(keys[n], {"svg": np.frombuffer(svg, dtype=np.uint8)}, {"bytes": len(svg)})
    return [s for s in out if s is not None], stats


def _render_in_pool(
    figs: Sequence[Any], rc: dict[str, Any], workers: int, index: Sequence[int]
) -> dict[int, bytes]:
    import multiprocessing

    payload = [figure_bytes(f) for f in figs]
    # biggest first, so that one long figure does not finish last alone
    order = sorted(range(len(figs)), key=lambda k: -len(payload[k]))
    # a fresh server process imports this module once; workers fork from it ready to draw
    # (forking this process instead could inherit locks held by its other threads)
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([__name__])
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {k: pool.submit(_render_pickled, payload[k], rc) for k in order}
        return {index[k]: fut.result() for k, fut in futures.items()}
