"""On-disk cache of finite-element results (SPEC 8).

A finite-element solve is identified by what determines its numbers: the
continuum problem (domain, loads, material), the model, element degree and
mesh level, the points it is evaluated at, and the code that computes it
(package version + a hash of every ``continuum/*.py`` source). The key is the
SHA-256 of a canonical JSON of those parts, so changing any of them -- a
leader displacement, the patch width, a line of a solver -- misses.

What is stored is plain data in one ``.npz`` per key: the displacement at the
probe points, the mesh (vertices, triangles) with the displacement at its
vertices for plots, and a JSON string of metadata (DOFs, energy, timings,
solver info). No skfem object is pickled, so a cache file is safe to load and
survives library upgrades. Files are written to a temporary name and moved
into place, so concurrent runs never see half a file.

Location: ``$CENTROID_FE_CACHE`` if set, else ``.cache/centroid-fe`` under the
current directory (git-ignored).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..io import json_ready

__all__ = [
    "CACHE_ENV",
    "FEValues",
    "FECache",
    "default_cache_dir",
    "code_version",
    "solve_key",
]

log = logging.getLogger(__name__)

CACHE_ENV = "CENTROID_FE_CACHE"
_FORMAT = 1


def default_cache_dir() -> Path:
    """``$CENTROID_FE_CACHE`` or ``./.cache/centroid-fe``."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.cwd() / ".cache" / "centroid-fe"


@lru_cache(maxsize=1)
def code_version() -> str:
    """Package version plus a hash of the ``continuum`` sources, e.g. ``0.1.0+3fa2...``."""
    import continuum

    try:
        from importlib.metadata import version

        pkg = version("centroid-fe")
    except Exception:  # noqa: BLE001 - not installed: the source hash still decides
        pkg = "0+unknown"
    h = hashlib.sha256()
    for path in sorted(Path(continuum.__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return f"{pkg}+{h.hexdigest()[:16]}"


def _canonical(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        d = {f.name: _canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        return {"__type__": type(obj).__name__, **d}
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items())}
    if isinstance(obj, list | tuple):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return {
            "__array__": hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest(),
            "shape": list(obj.shape),
            "dtype": str(obj.dtype),
        }
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float):
        return repr(obj)  # exact round trip, and nan/inf are representable
    return obj


def solve_key(**parts: Any) -> str:
    """SHA-256 hex key of the given parts plus :func:`code_version`.

    Parts are dataclasses (problem, material), strings, numbers and arrays
    (hashed by content, shape and dtype).
    """
    payload = {"format": _FORMAT, "code": code_version(), **parts}
    text = json.dumps(_canonical(payload), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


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
    """Directory of cached :class:`FEValues`, one ``<key>.npz`` each.

    Parameters
    ----------
    root : path, optional
        Cache directory; default :func:`default_cache_dir`.
    enabled : bool
        ``False`` makes :meth:`get` always miss and :meth:`put` a no-op
        (``--no-cache``).
    """

    def __init__(self, root: str | Path | None = None, *, enabled: bool = True) -> None:
        self.root = Path(root) if root is not None else default_cache_dir()
        self.enabled = enabled
        self.hits = 0
        self.misses = 0

    def path(self, key: str) -> Path:
        return self.root / f"{key}.npz"

    def get(self, key: str) -> FEValues | None:
        """The cached values for ``key``, or ``None`` (a damaged file counts as a miss)."""
        if not self.enabled:
            self.misses += 1
            return None
        path = self.path(key)
        if not path.is_file():
            self.misses += 1
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                extra = {name: z[f"extra_{name}"] for name in meta.get("extra", [])}
                out = FEValues(
                    model=meta["model"],
                    level=int(meta["level"]),
                    values=z["values"],
                    ndofs=int(meta["ndofs"]),
                    energy=float(meta["energy"]),
                    timings=meta.get("timings", {}),
                    info=meta.get("info", {}),
                    mesh_points=z["mesh_points"] if "mesh_points" in z else None,
                    mesh_triangles=z["mesh_triangles"] if "mesh_triangles" in z else None,
                    mesh_u=z["mesh_u"] if "mesh_u" in z else None,
                    extra=extra,
                    cached=True,
                )
        except (OSError, ValueError, KeyError) as e:
            log.warning("ignoring unreadable cache file %s (%s)", path, e)
            self.misses += 1
            return None
        self.hits += 1
        return out

    def put(self, key: str, values: FEValues) -> None:
        """Store ``values`` under ``key`` atomically (temp file + ``os.replace``)."""
        if not self.enabled:
            return
        self.root.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, np.ndarray] = {
            "values": np.asarray(values.values, dtype=float),
            "meta": np.array(json.dumps(values.meta())),
        }
        for name in ("mesh_points", "mesh_triangles", "mesh_u"):
            v = getattr(values, name)
            if v is not None:
                arrays[name] = np.asarray(v)
        for name, v in values.extra.items():
            arrays[f"extra_{name}"] = np.asarray(v, dtype=float)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".npz", dir=self.root)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **arrays)
            os.replace(tmp, self.path(key))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
