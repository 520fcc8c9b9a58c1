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

**Rendering** (:class:`FigureRenderer`) keys and looks up each figure as soon
as it is added (the report adds a section's figures when the section is built)
and sends the misses to a process pool (one worker per core) right away, so
that rendering overlaps the sections still to build; each worker gets the
pickled figure and the rc parameters. A single miss, a single core, a figure
that cannot be pickled or a pool that cannot start renders in this process. A
damaged entry is a miss (the store verifies a checksum), never an error.

**Recipes** (:class:`Recipe`): most of a warm build's time went into building
matplotlib figures only to find their SVG in the cache. A section therefore
hands over a recipe -- a module-level builder of the toolkit and the inputs it
is called with -- instead of a built figure. Its key (:func:`recipe_key`) is the
SHA-256 of the builder's name, the pickled inputs (the same canonical pickler),
the rc parameters in force when the recipe was made, the matplotlib and numpy
versions and the source hash of the toolkit's packages (so any code change is a
miss, never a stale figure). A recipe whose key is stored is never built; its
size comes with its SVG. A recipe that cannot be keyed (a builder that is a
closure or lives outside the toolkit, an input that cannot be pickled) is built
at once and keyed by its content, as a figure is.
"""

from __future__ import annotations

import hashlib
import logging
import os
import pickle
from collections.abc import Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..engine._store import DamagedEntry, Store
from ..provenance import source_hash

__all__ = [
    "FIGURE_NAMESPACE",
    "FigureRenderer",
    "Recipe",
    "recipe_key",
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

#: Bump when the key or the entry changes meaning (2: entries carry the figure's size).
_FORMAT = 2

#: Packages whose builders a recipe may name (their sources are in its key).
_OWN = ("comparisons", "discrete", "continuum")


class _FigurePickler(pickle.Pickler):
    """A pickler of figures: a triangulation travels as its points and triangles.

    (matplotlib keeps a compiled helper object in a triangulation once it has
    been drawn or searched, and that object cannot be pickled; it is rebuilt
    on demand from the points and triangles.)
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        from matplotlib.tri import Triangulation

        self._triangulation = Triangulation  # resolved once: this hook runs for every object

    def reducer_override(self, obj: Any) -> Any:
        if isinstance(obj, self._triangulation):
            return (type(obj), (obj.x, obj.y, obj.triangles, obj.mask))
        return NotImplemented


def _sorted_set(obj: Any) -> tuple | None:
    """A ``persistent_id`` hook: a set written as its items sorted (a set's order depends
    on the hash seed). The C pickler calls ``reducer_override`` for no set, but
    ``persistent_id`` for every object; a key is never unpickled."""
    if not isinstance(obj, set | frozenset):
        return None
    try:
        items = sorted(obj)
    except TypeError:
        items = sorted(obj, key=repr)
    return (type(obj).__name__, items)


class _InputPickler(pickle.Pickler):
    """A pickler of a recipe's inputs whose output is a deterministic function of them
    (sets sorted). It imports nothing: a warm build need not load matplotlib's drawing
    modules."""

    def persistent_id(self, obj: Any) -> Any:
        return _sorted_set(obj)


class _KeyPickler(_FigurePickler):
    """A figure pickler whose output is a deterministic function of the figure's content."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        from matplotlib.cbook import CallbackRegistry
        from matplotlib.transforms import TransformNode

        self._callbacks, self._transform = CallbackRegistry, TransformNode

    def reducer_override(self, obj: Any) -> Any:
        if isinstance(obj, self._callbacks):
            return (dict, ())
        if isinstance(obj, self._transform):
            state = obj.__getstate__()
            state.pop("_parents", None)  # {id(parent): weakref}: ids differ between builds
            return (type(obj), (), state)
        return super().reducer_override(obj)

    def persistent_id(self, obj: Any) -> Any:
        return _sorted_set(obj)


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

    rc = matplotlib.rcParams
    # the display keys are skipped before they are read: reading "backend" resolves
    # it, which imports pyplot (most of a second)
    return {k: rc[k] for k in rc.keys() if k not in _NOT_LOOKS}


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


class Recipe:
    """A figure to build: ``builder(*args, **kwargs)`` under the rc parameters in force now.

    :meth:`figure` builds it (once); the renderer looks its :func:`recipe_key` up
    first and builds it only on a miss.
    """

    __slots__ = ("builder", "args", "kwargs", "rc", "_fig")

    def __init__(self, builder: Any, /, *args: Any, **kwargs: Any) -> None:
        self.builder = builder
        self.args = args
        self.kwargs = kwargs
        self.rc = rc_in_force()
        self._fig: Any = None

    @property
    def built(self) -> bool:
        return self._fig is not None

    def figure(self) -> Any:
        """The matplotlib figure, built on the first call with the recipe's rc parameters."""
        if self._fig is None:
            import matplotlib

            with matplotlib.rc_context(self.rc):
                self._fig = self.builder(*self.args, **self.kwargs)
        return self._fig

    def __repr__(self) -> str:
        name = getattr(self.builder, "__qualname__", repr(self.builder))
        return f"Recipe({name}, {len(self.args)} args, {sorted(self.kwargs)})"


def _builder_name(builder: Any) -> str | None:
    """``module:qualname`` of a module-level function of the toolkit, else None."""
    import inspect

    if not inspect.isfunction(builder):
        return None
    module, qual = builder.__module__ or "", builder.__qualname__
    if "<" in qual or module.split(".")[0] not in _OWN:
        return None  # a closure or lambda holds inputs the key cannot see
    return f"{module}:{qual}"


def recipe_key(recipe: Recipe) -> str | None:
    """SHA-256 hex key of what determines a recipe's SVG, or None when it cannot be keyed."""
    import matplotlib

    name = _builder_name(recipe.builder)
    if name is None:
        return None
    out = _HashWriter()
    head = [f"recipe {_FORMAT}", f"matplotlib {matplotlib.__version__}", f"numpy {np.__version__}"]
    head += [f"{pkg} {source_hash(pkg)}" for pkg in _OWN]
    out.h.update(("\n".join([*head, name]) + "\n").encode())
    out.h.update(_rc_text(recipe.rc).encode())
    try:
        _InputPickler(out, protocol=pickle.HIGHEST_PROTOCOL).dump(
            (recipe.args, sorted(recipe.kwargs.items()))
        )
    except (TypeError, AttributeError, pickle.PicklingError) as e:
        log.info("recipe %s not keyed (%s: %s)", name, type(e).__name__, e)
        return None
    return out.h.hexdigest()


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
    inches = meta.get("inches")
    if (
        not isinstance(inches, list)
        or len(inches) != 2
        or not all(isinstance(v, int | float) and 0 < v < 1e3 for v in inches)
    ):
        raise DamagedEntry("no figure size")


def _workers(misses: int, workers: int | None) -> int:
    """Processes for ``misses`` figures: ``workers``, else one per core this process may use."""
    if workers is None:
        try:
            workers = len(os.sched_getaffinity(0))
        except AttributeError:  # no affinity on this platform
            workers = os.cpu_count() or 1
    return max(1, min(int(workers), misses))


class FigureRenderer:
    """Figures added as they are built, rendered while the next ones are built.

    :meth:`add` keys each figure (or :class:`Recipe`) and looks it up; a recipe
    found is never built. A miss goes to the process pool at once (when there is
    more than one worker), so that rendering overlaps whatever the caller computes
    next. :meth:`finish` waits for the pool, renders here what could not go to a
    worker, stores the new SVGs and returns them all in the order added;
    :attr:`sizes` then holds each one's size in inches.

    Parameters
    ----------
    root : the cache root (default: the toolkit's cache root)
    use_cache : False renders every figure and stores nothing
    workers : worker processes (default: one per core); 1 renders every miss in
        this process, in :meth:`finish`
    """

    def __init__(
        self, *, root: str | Path | None = None, use_cache: bool = True, workers: int | None = None
    ) -> None:
        self.store = Store(FIGURE_NAMESPACE, root, enabled=use_cache, compressed=True)
        self.workers = _workers(1 << 30, workers)
        self.stats = RenderStats()
        self.sizes: list[tuple[float, float]] = []
        self._items: list[Any] = []  # as added: figures or recipes
        self._keys: list[str | None] = []
        self._rc: list[dict[str, Any]] = []
        self._first: dict[str | int, int] = {}  # content -> first figure with it
        self._svg: dict[int, bytes] = {}
        self._size: dict[int, tuple[float, float]] = {}
        self._futures: dict[int, Future] = {}
        self._pool: ProcessPoolExecutor | None = None
        self._held: int | None = None

    @property
    def figures(self) -> list[Any]:
        """What was added (figures or recipes), in the order added (that of :meth:`finish`)."""
        return list(self._items)

    def _figure(self, n: int) -> Any:
        item = self._items[n]
        return item.figure() if isinstance(item, Recipe) else item

    def _keyed(self, item: Any, rc_now: dict[str, Any]) -> tuple[str | None, dict[str, Any]]:
        """The key of a figure or recipe and the rc it is rendered with."""
        if not isinstance(item, Recipe):
            return _key_or_none(item, rc_now), rc_now
        key = recipe_key(item)
        if key is None:  # built now and keyed by what it holds
            key = _key_or_none(item.figure(), item.rc)
        return key, item.rc

    def add(self, figs: Sequence[Any]) -> None:
        """Key, look up and (on a miss) send figures or recipes to the pool."""
        rc_now: dict[str, Any] | None = None
        for item in figs:
            if rc_now is None and not isinstance(item, Recipe):
                rc_now = rc_in_force()
            n = len(self._items)
            self._items.append(item)
            key, rc = self._keyed(item, rc_now or {})
            self._keys.append(key)
            self._rc.append(rc)
            first = self._first.setdefault(n if key is None else key, n)
            if first != n:  # the same content again: whatever the first one gets
                if first in self._svg:
                    self.stats.hits += 1
                else:
                    self.stats.rendered += 1
                continue
            got = None if key is None else self.store.get(key, check=_check_svg)
            if got is not None:
                self._svg[n] = got[0]["svg"].tobytes()
                self._size[n] = (float(got[1]["inches"][0]), float(got[1]["inches"][1]))
                self.stats.hits += 1
                continue
            self.stats.rendered += 1
            self._figure(n)  # a recipe missed: build it now, while the pool is busy
            if key is None or self.workers < 2:  # a figure that cannot be pickled stays here
                continue
            if self._pool is None and self._held is None:
                self._held = n  # one miss alone is rendered here: a pool would cost more
                continue
            for m in ([self._held] if self._held is not None else []) + [n]:
                fut = self._submit(self._figure(m), self._rc[m])
                if fut is not None:
                    self._futures[m] = fut
            self._held = None

    def _submit(self, fig: Any, rc: dict[str, Any]) -> Future | None:
        try:
            if self._pool is None:
                self._pool = _pool(self.workers)
            return self._pool.submit(_render_pickled, figure_bytes(fig), rc)
        except Exception as e:  # noqa: BLE001 - a pool that cannot run: render here
            log.info("figure pool unavailable (%s: %s); rendering here", type(e).__name__, e)
            self.workers = 1
            return None

    def close(self) -> None:
        """Stop the pool (pending figures are dropped); :meth:`finish` does it too."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def finish(self) -> tuple[list[bytes], RenderStats]:
        """The SVG of every figure added, in order, and what it took."""
        self.stats.damaged = self.store.damaged
        self.stats.workers = min(self.workers, len(self._futures)) if self._futures else 1
        try:
            for n, fut in self._futures.items():
                try:
                    self._svg[n] = fut.result()
                except Exception as e:  # noqa: BLE001 - a worker lost: render it here
                    log.info("figure worker failed (%s: %s); rendering here", type(e).__name__, e)
        finally:
            self.close()
        new = [n for n in self._first.values() if n not in self._svg or n in self._futures]
        for n in new:
            fig = self._figure(n)
            if n not in self._svg:
                self._svg[n] = svg_bytes(fig)
            w, h = (float(v) for v in fig.get_size_inches())
            self._size[n] = (w, h)
            key = self._keys[n]
            if key is not None:
                svg = self._svg[n]
                self.store.put(
                    key,
                    {"svg": np.frombuffer(svg, dtype=np.uint8)},
                    {"bytes": len(svg), "inches": [w, h]},
                )
        out, self.sizes = [], []
        for n, key in enumerate(self._keys):
            first = self._first[n if key is None else key]
            out.append(self._svg[first])
            self.sizes.append(self._size[first])
        return out, self.stats


def render_svgs(
    figs: Sequence[Any],
    *,
    root: str | Path | None = None,
    use_cache: bool = True,
    workers: int | None = None,
) -> tuple[list[bytes], RenderStats]:
    """The SVG of every figure, from the cache or rendered (in parallel when it pays).

    The one-call form of :class:`FigureRenderer`.

    Returns
    -------
    (svgs, stats) : the SVG bytes in the order of ``figs``, and the counts
    """
    r = FigureRenderer(root=root, use_cache=use_cache, workers=workers)
    r.add(figs)
    return r.finish()


def _pool(workers: int) -> ProcessPoolExecutor:
    import multiprocessing

    # a fresh server process imports this module once; workers fork from it ready to draw
    # (forking this process instead could inherit locks held by its other threads)
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([__name__])
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
