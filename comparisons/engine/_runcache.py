"""On-disk cache of discrete runs for the report (content hash + code version).

A run is keyed by everything that determines its output: the model (lattice,
initial configuration incl. any file positions, leaders, pseudo-leaders,
fracture), the stepping arguments, and the code version (package version plus
a hash of the ``discrete/*.py`` sources). Changing a scene or the kernel misses
the cache; rerunning the report hits it. Entries are ``.npz`` files of plain
arrays (no pickles), written atomically.

The cache directory is ``$CENTROID_FE_CACHE/discrete`` or
``.cache/centroid-fe/discrete`` under the working directory (git-ignored).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["RunRecord", "cache_root", "code_version", "model_key", "cached_run"]

log = logging.getLogger(__name__)

_ARRAYS = (
    "positions",
    "energy",
    "broken",
    "broken_step",
    "broken_energy",
    "trajectory",
    "trajectory_steps",
    "intact",
)


@dataclass(frozen=True)
class RunRecord:
    """What the report keeps of a discrete run (a subset of ``discrete.Result``).

    Attributes
    ----------
    positions : (*shape, d) float64
        Final true positions.
    t : int
        Final time step.
    energy : (t+1,) float64 or None
        DEE of ``C^0 .. C^t`` if recorded.
    broken : (m, 2, d) int64
    broken_step : (m,) int64
    broken_energy : (m,) float64
    trajectory : (n_rec, *shape, d) float64 or None
    trajectory_steps : (n_rec,) int64 or None
    intact : (n_true, n_slots) bool or None
    split : bool
    equilibrium_reached : bool or None
    seconds : float
        Wall time of the run that produced the record (not of a cache hit).
    cached : bool
        Whether this record came from the cache.
    """

    positions: np.ndarray
    t: int
    energy: np.ndarray | None = None
    broken: np.ndarray | None = None
    broken_step: np.ndarray | None = None
    broken_energy: np.ndarray | None = None
    trajectory: np.ndarray | None = None
    trajectory_steps: np.ndarray | None = None
    intact: np.ndarray | None = None
    split: bool = False
    equilibrium_reached: bool | None = None
    seconds: float = 0.0
    cached: bool = False

    @classmethod
    def from_result(cls, result: Any, seconds: float) -> RunRecord:
        """From a ``discrete.Result`` (attributes read by name, missing ones None)."""
        kw = {name: getattr(result, name, None) for name in _ARRAYS}
        return cls(
            t=int(getattr(result, "t", 0)),
            split=bool(getattr(result, "split", False)),
            equilibrium_reached=getattr(result, "equilibrium_reached", None),
            seconds=float(seconds),
            **{k: (None if v is None else np.asarray(v)) for k, v in kw.items()},
        )


def cache_root() -> Path:
    """``$CENTROID_FE_CACHE`` or ``./.cache/centroid-fe``."""
    env = os.environ.get("CENTROID_FE_CACHE")
    return Path(env) if env else Path.cwd() / ".cache" / "centroid-fe"


@lru_cache(maxsize=1)
def code_version() -> str:
    """Package version + SHA-256 of the ``discrete`` sources (the code that makes a run)."""
    import discrete

    try:
        from importlib.metadata import version

        pkg = version("centroid-fe")
    except Exception:  # pragma: no cover - not installed
        pkg = "unknown"
    h = hashlib.sha256()
    for path in sorted(Path(discrete.__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return f"{pkg}+{h.hexdigest()[:16]}"


def model_key(model: Any, **kwargs: Any) -> str:
    """Hex digest naming a run of ``model`` with ``kwargs`` under the current code."""
    h = hashlib.sha256()
    h.update(code_version().encode())
    h.update(repr(model).encode())
    init = getattr(model, "initial", None)
    pos = getattr(init, "positions", None)
    if pos is not None:
        h.update(np.ascontiguousarray(np.asarray(pos, dtype=float)).tobytes())
    h.update(json.dumps(kwargs, sort_keys=True, default=repr).encode())
    return h.hexdigest()[:32]


def _load(path: Path) -> RunRecord:
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {name: (z[name] if name in z.files else None) for name in _ARRAYS}
    eq = meta.get("equilibrium_reached")
    return RunRecord(
        t=int(meta["t"]),
        split=bool(meta["split"]),
        equilibrium_reached=None if eq is None else bool(eq),
        seconds=float(meta["seconds"]),
        cached=True,
        **arrays,
    )


def _store(path: Path, rec: RunRecord) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "t": rec.t,
        "split": rec.split,
        "equilibrium_reached": rec.equilibrium_reached,
        "seconds": rec.seconds,
    }
    arrays = {n: getattr(rec, n) for n in _ARRAYS if getattr(rec, n) is not None}
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".npz", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta)), **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cached_run(
    model: Any,
    compute: Callable[[], RunRecord],
    *,
    use_cache: bool = True,
    root: Path | None = None,
    **kwargs: Any,
) -> RunRecord:
    """``compute()`` once per (model, kwargs, code version); later calls load it.

    Parameters
    ----------
    model : discrete.Model
    compute : callable returning RunRecord
        Does the actual run (called on a miss or with ``use_cache=False``).
    use_cache : bool
        ``False`` recomputes and overwrites the entry.
    root : Path, optional
        Cache root (default :func:`cache_root`).
    **kwargs
        The arguments of the run (JSON-able), part of the key.
    """
    path = (root or cache_root()) / "discrete" / f"{model_key(model, **kwargs)}.npz"
    if use_cache and path.exists():
        try:
            return _load(path)
        except Exception as e:  # a corrupt entry is recomputed, not fatal
            log.warning("ignoring unreadable cache entry %s (%s)", path, e)
    rec = compute()
    _store(path, rec)
    return rec
