"""Discrete runs in the cache (the ``discrete`` namespace of :mod:`._store`).

A run is keyed by everything that determines its output: the model (lattice,
initial configuration incl. any file positions, leaders, pseudo-leaders,
fracture), the stepping arguments, and the ``discrete`` code version. Changing
a scene or the kernel misses the cache; rerunning the report hits it. A read
checks every array's shape against the model's lattice.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._store import DamagedEntry, Store, cache_root, content_key, expect_shape, finite_float

if TYPE_CHECKING:  # pragma: no cover
    from discrete import Model, Result

__all__ = ["RunRecord", "cache_root", "model_key", "cached_run"]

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
    def from_result(cls, result: Result, seconds: float) -> RunRecord:
        """What the report keeps of a ``discrete.Result``."""
        return cls(
            positions=np.asarray(result.positions),
            t=int(result.t),
            energy=_array_or_none(result.energy),
            broken=np.asarray(result.broken),
            broken_step=np.asarray(result.broken_step),
            broken_energy=np.asarray(result.broken_energy),
            trajectory=_array_or_none(result.trajectory),
            trajectory_steps=_array_or_none(result.trajectory_steps),
            intact=_array_or_none(result.intact),
            split=bool(result.split),
            equilibrium_reached=result.equilibrium_reached,
            seconds=float(seconds),
        )

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded arrays by name (those that are None left out)."""
        out = {
            "positions": self.positions,
            "energy": self.energy,
            "broken": self.broken,
            "broken_step": self.broken_step,
            "broken_energy": self.broken_energy,
            "trajectory": self.trajectory,
            "trajectory_steps": self.trajectory_steps,
            "intact": self.intact,
        }
        return {name: np.asarray(v) for name, v in out.items() if v is not None}

    def meta(self) -> dict:
        return {
            "t": int(self.t),
            "split": bool(self.split),
            "equilibrium_reached": self.equilibrium_reached,
            "seconds": float(self.seconds),
        }


def _array_or_none(v: Any) -> np.ndarray | None:
    return None if v is None else np.asarray(v)


def model_key(model: Model, **kwargs: Any) -> str:
    """Hex key naming a run of ``model`` with ``kwargs`` under the current ``discrete`` code."""
    return content_key("discrete", model=model, run=kwargs)


_STORES: dict[Path, Store] = {}


def _store(root: Path | None) -> Store:
    """One store per cache root and process, so an unwritable root warns once."""
    root = Path(root) if root is not None else cache_root()
    if root not in _STORES:
        _STORES[root] = Store("discrete", root, compressed=True)
    return _STORES[root]


def _check(model: Model, arrays: dict[str, np.ndarray], meta: dict) -> None:
    """Raise :class:`DamagedEntry` unless the entry fits a run of ``model``."""
    lat = model.lattice
    d = lat.dim
    unknown = set(arrays) - set(_ARRAYS)
    if unknown:
        raise DamagedEntry(f"unexpected arrays {sorted(unknown)}")
    t = meta.get("t")
    if isinstance(t, bool) or not isinstance(t, int) or t < 0:
        raise DamagedEntry(f"t = {t!r} is not a step number")
    if not isinstance(meta.get("split"), bool):
        raise DamagedEntry("metadata 'split' is not a bool")
    if meta.get("equilibrium_reached") not in (None, True, False):
        raise DamagedEntry("metadata 'equilibrium_reached' is not a bool or null")
    finite_float(meta.get("seconds"), "seconds")
    expect_shape(arrays, "positions", (*lat.shape, d))
    if "energy" in arrays:
        expect_shape(arrays, "energy", (None,))
    if "broken" in arrays or "broken_step" in arrays or "broken_energy" in arrays:
        m = len(expect_shape(arrays, "broken", (None, 2, d)))
        expect_shape(arrays, "broken_step", (m,))
        expect_shape(arrays, "broken_energy", (m,))
    if "trajectory" in arrays or "trajectory_steps" in arrays:
        n = len(expect_shape(arrays, "trajectory", (None, *lat.shape, d)))
        expect_shape(arrays, "trajectory_steps", (n,))
    if "intact" in arrays:
        expect_shape(arrays, "intact", (lat.n_true, lat.n_slots))


def cached_run(
    model: Model,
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
        Cache root (default :func:`cache_root`); entries go to ``<root>/discrete``.
    **kwargs
        The arguments of the run (JSON-able), part of the key.
    """
    store = _store(root)
    key = model_key(model, **kwargs)
    if use_cache:
        found = store.get(key, lambda arrays, meta: _check(model, arrays, meta))
        if found is not None:
            arrays, meta = found
            return RunRecord(
                t=meta["t"],
                split=meta["split"],
                equilibrium_reached=meta["equilibrium_reached"],
                seconds=float(meta["seconds"]),
                cached=True,
                **{name: arrays.get(name) for name in _ARRAYS},
            )
    rec = compute()
    store.put(key, rec.arrays(), rec.meta())
    return rec
