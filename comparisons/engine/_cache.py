"""Finite-element results in the cache (the ``fe`` namespace of :mod:`._store`).

A finite-element solve is identified by what determines its numbers: the
continuum problem (domain, loads, material), the model, element degree and
mesh level, the points it is evaluated at, and the ``continuum`` code version.
:func:`solve_key` hashes those parts, so changing any of them -- a leader
displacement, the patch width, a line of a solver -- misses.

What is stored is plain data: the displacement at the probe points, the mesh
(vertices, triangles) with the displacement at its vertices for plots, and the
metadata (DOFs, energy, timings, solver info). No skfem object is pickled, so
an entry is safe to load and survives library upgrades. A read checks the
shapes against each other and against the number of probe points asked for.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import json_ready
from ._store import CACHE_ENV, DamagedEntry, Store, content_key, expect_shape, finite_float

__all__ = [
    "CACHE_ENV",
    "FEValues",
    "FECache",
    "solve_key",
]

_MESH = ("mesh_points", "mesh_triangles", "mesh_u")


def solve_key(**parts: Any) -> str:
    """Key of a finite-element solve: SHA-256 of ``parts`` and the ``continuum`` code version.

    Parts are dataclasses (problem, material), strings, numbers and arrays
    (hashed by content, shape and dtype).
    """
    return content_key("continuum", **parts)


@dataclass
class FEValues:
    """A finite-element solution reduced to plain arrays.

    Attributes
    ----------
    model : str
    level : int
        Mesh refinement level.
    values : (n, 2) float64
        Displacement at the probe points (length units).
    ndofs : int
    energy : float
        Stored energy (per unit thickness).
    timings : dict
        Seconds per phase of the solve that produced it.
    info : dict
        Solver diagnostics (residual, solver name, ...).
    mesh_points : (nv, 2) float64
        Mesh vertices (physical coordinates).
    mesh_triangles : (nt, 3) int64
    mesh_u : (nv, 2) float64
        Displacement at the mesh vertices (for plots).
    extra : dict of arrays
        Other evaluations stored with it, e.g. ``"boundary"`` (m, 2).
    cached : bool
        ``True`` when loaded from the cache rather than solved now.
    """

    model: str
    level: int
    values: np.ndarray
    ndofs: int
    energy: float
    timings: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    mesh_points: np.ndarray | None = None
    mesh_triangles: np.ndarray | None = None
    mesh_u: np.ndarray | None = None
    extra: dict = field(default_factory=dict)
    cached: bool = False

    def meta(self) -> dict:
        return {
            "model": self.model,
            "level": int(self.level),
            "ndofs": int(self.ndofs),
            "energy": float(self.energy),
            "timings": json_ready(self.timings, other=repr),
            "info": json_ready(self.info, other=repr),
            "extra": sorted(self.extra),
        }


class FECache:
    """The cached :class:`FEValues`, one entry per :func:`solve_key`.

    Parameters
    ----------
    root : path, optional
        Cache root (entries go to ``<root>/fe``); default
        :func:`comparisons.engine.cache_root`.
    enabled : bool
        ``False`` makes :meth:`get` always miss and :meth:`put` a no-op
        (``--no-cache``).
    """

    def __init__(self, root: str | Path | None = None, *, enabled: bool = True) -> None:
        self.store = Store("fe", root, enabled=enabled)
        self.root = self.store.root
        self.enabled = enabled

    @property
    def hits(self) -> int:
        return self.store.hits

    @property
    def misses(self) -> int:
        return self.store.misses

    def path(self, key: str) -> Path:
        return self.store.path(key)

    def get(self, key: str, *, n_values: int | None = None) -> FEValues | None:
        """The cached values for ``key``, or ``None`` (a damaged entry counts as a miss).

        ``n_values`` is the number of probe points the caller evaluates at; an
        entry with another number of values is damaged.
        """
        found = self.store.get(key, lambda arrays, meta: _check(arrays, meta, n_values))
        if found is None:
            return None
        arrays, meta = found
        return FEValues(
            model=meta["model"],
            level=int(meta["level"]),
            values=arrays["values"],
            ndofs=int(meta["ndofs"]),
            energy=float(meta["energy"]),
            timings=meta["timings"],
            info=meta["info"],
            mesh_points=arrays.get("mesh_points"),
            mesh_triangles=arrays.get("mesh_triangles"),
            mesh_u=arrays.get("mesh_u"),
            extra={name: arrays[f"extra_{name}"] for name in meta["extra"]},
            cached=True,
        )

    def put(self, key: str, values: FEValues) -> bool:
        """Store ``values`` under ``key``; False when the cache is off or cannot be written."""
        arrays: dict[str, np.ndarray] = {"values": np.asarray(values.values, dtype=float)}
        mesh = (values.mesh_points, values.mesh_triangles, values.mesh_u)
        if all(v is not None for v in mesh):
            arrays.update({name: np.asarray(v) for name, v in zip(_MESH, mesh, strict=True)})
        for name, v in values.extra.items():
            arrays[f"extra_{name}"] = np.asarray(v, dtype=float)
        return self.store.put(key, arrays, values.meta())


def _check(arrays: dict[str, np.ndarray], meta: dict, n_values: int | None) -> None:
    """Raise :class:`DamagedEntry` unless the entry is a whole, consistent FE result."""
    for name in ("model", "level", "ndofs", "energy", "timings", "info", "extra"):
        if name not in meta:
            raise DamagedEntry(f"metadata has no {name!r}")
    if not isinstance(meta["model"], str) or not isinstance(meta["extra"], list):
        raise DamagedEntry("metadata 'model' or 'extra' has the wrong type")
    for name in ("level", "ndofs"):
        if isinstance(meta[name], bool) or not isinstance(meta[name], int):
            raise DamagedEntry(f"metadata {name!r} = {meta[name]!r} is not an integer")
    finite_float(meta["energy"], "energy")
    expect_shape(arrays, "values", (n_values, 2))
    present = [name for name in _MESH if name in arrays]
    if present:
        pts = expect_shape(arrays, "mesh_points", (None, 2))
        expect_shape(arrays, "mesh_u", pts.shape)
        tri = expect_shape(arrays, "mesh_triangles", (None, 3))
        if not np.issubdtype(tri.dtype, np.integer) or (
            tri.size and (tri.min() < 0 or tri.max() >= len(pts))
        ):
            raise DamagedEntry("mesh_triangles are not vertex indices of mesh_points")
    for name in meta["extra"]:
        expect_shape(arrays, f"extra_{name}", (None, 2))
