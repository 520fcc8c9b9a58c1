"""One content-addressed on-disk store for everything the toolkit caches.

Layout: ``<root>/<namespace>/<key>.npz`` with ``root`` = ``$CENTROID_FE_CACHE``
or ``.cache/centroid-fe`` under the working directory (git-ignored), and one
namespace per kind of result (``fe`` for finite-element solutions,
``discrete`` for lattice runs).

**Keys** (:func:`content_key`) are the SHA-256 of a canonical JSON of what
determines a result -- dataclasses by their fields, arrays by the hash of their
bytes, shape and dtype, floats exactly -- plus the code version of the package
that computes it (:func:`comparisons.provenance.code_version`). Changing a
parameter or a line of that package misses.

**Entries** are ``.npz`` archives of plain arrays (no pickles) with a JSON
metadata string and a SHA-256 checksum of the key, the arrays (names, dtypes,
shapes, bytes) and the metadata. A read verifies the checksum and the entry's
own checks (shapes, finite values); anything wrong with an entry -- truncated,
empty, a flipped byte, not an archive at all, a directory in its place, arrays
of the wrong shape, NaN values -- gives one warning, counts as a miss and is
removed, so the recomputed result replaces it.

**Writes** go through :func:`comparisons.io.write_atomic` (temporary file in the
same directory, flush, fsync, rename), so a reader never sees half an entry.
When the store cannot be written (read-only file system, full disk, the root
is a file, no permission) it warns once and stops trying: the run continues
uncached. Further stores on the same root and namespace (one per comparison
of a report) stay quiet about it unless a write succeeds again.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import logging
import math
import os
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..io import OutputError, npz_writer, write_atomic
from ..provenance import code_version

__all__ = [
    "CACHE_ENV",
    "DamagedEntry",
    "Store",
    "cache_root",
    "content_key",
    "entry_checksum",
]

log = logging.getLogger(__name__)

#: Environment variable naming the cache root.
CACHE_ENV = "CENTROID_FE_CACHE"
#: Version of the key payload and entry layout; bump when either changes meaning.
_FORMAT = 2
_META, _CHECKSUM = "__meta__", "__checksum__"


#: (namespace, root) pairs this process found unwritable and has warned about.
_UNWRITABLE: set[tuple[str, str]] = set()


class DamagedEntry(ValueError):
    """A cache entry that cannot be trusted (raised by checks, turned into a miss)."""


def cache_root() -> Path:
    """``$CENTROID_FE_CACHE`` or ``./.cache/centroid-fe``."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.cwd() / ".cache" / "centroid-fe"


def _canonical(obj: Any) -> Any:
    """``obj`` as plain JSON values that determine it (the basis of every key)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = {
            f.name: _canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init
        }
        return {"__type__": type(obj).__name__, **fields}
    if isinstance(obj, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, list | tuple):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return {
            "__array__": hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest(),
            "shape": list(obj.shape),
            "dtype": str(obj.dtype),
        }
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return repr(obj)  # exact round trip; nan and inf are representable
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    raise TypeError(f"cannot key on a {type(obj).__name__} ({obj!r})")


def content_key(package: str, **parts: Any) -> str:
    """SHA-256 hex key of ``parts`` computed by ``package`` (``"continuum"`` or ``"discrete"``).

    Parts are dataclasses, mappings, sequences, strings, numbers and arrays
    (hashed by content, shape and dtype); the package's code version is part
    of the key.
    """
    payload = {"format": _FORMAT, "code": code_version(package), **parts}
    text = json.dumps(_canonical(payload), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def entry_checksum(key: str, arrays: Mapping[str, np.ndarray], meta_text: str) -> str:
    """SHA-256 of an entry: its key, every array (name, dtype, shape, bytes) and its metadata."""
    h = hashlib.sha256()
    h.update(key.encode())
    h.update(meta_text.encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _finite(arrays: Mapping[str, np.ndarray]) -> str | None:
    """The name of the first floating array with a NaN or inf, or None."""
    for name, a in arrays.items():
        if np.issubdtype(a.dtype, np.inexact) and not np.all(np.isfinite(a)):
            return name
    return None


class Store:
    """A namespace of the cache: ``get`` and ``put`` of checked, atomically written entries.

    Parameters
    ----------
    namespace : str
        Subdirectory of the root (``"fe"``, ``"discrete"``).
    root : path, optional
        Cache root; default :func:`cache_root`.
    enabled : bool
        ``False``: :meth:`get` always misses and :meth:`put` writes nothing.
    compressed : bool
        Write compressed archives (smaller, slower to read).
    """

    def __init__(
        self,
        namespace: str,
        root: str | Path | None = None,
        *,
        enabled: bool = True,
        compressed: bool = False,
    ) -> None:
        if not namespace or Path(namespace).name != namespace:
            raise ValueError(f"a store namespace is a plain name (got {namespace!r})")
        self.namespace = namespace
        self.root = Path(root) if root is not None else cache_root()
        self.directory = self.root / namespace
        self.enabled = enabled
        self.compressed = compressed
        self.writable = True
        self.hits = 0
        self.misses = 0
        self.damaged = 0

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.npz"

    def get(
        self, key: str, check: Callable[[dict[str, np.ndarray], dict], None] | None = None
    ) -> tuple[dict[str, np.ndarray], dict] | None:
        """``(arrays, meta)`` stored under ``key``, or None (missing, disabled or damaged).

        ``check(arrays, meta)`` raises :class:`DamagedEntry` (or any error) when the
        content does not fit what the caller expects (shapes, keys); the entry is
        then treated like a damaged file.
        """
        path = self.path(key)
        if not self.enabled or not os.path.lexists(path):
            self.misses += 1
            return None
        try:
            arrays, meta = self._read(key, path)
            if check is not None:
                check(arrays, meta)
        except Exception as e:  # noqa: BLE001 - whatever is wrong with an entry, it is a miss
            self.misses += 1
            self.damaged += 1
            log.warning(
                "damaged %s cache entry %s (%s: %s); recomputing it",
                self.namespace,
                path,
                type(e).__name__,
                " ".join(str(e).split()) or "no detail",
            )
            self._discard(path)
            return None
        self.hits += 1
        return arrays, meta

    def put(self, key: str, arrays: Mapping[str, np.ndarray], meta: dict) -> bool:
        """Store an entry atomically; False when it was not stored (disabled, unwritable).

        Arrays with NaN or inf are not stored: a read would reject them anyway.
        """
        if not self.enabled or not self.writable:
            return False
        arrays = {name: np.asarray(v) for name, v in arrays.items()}
        bad = _finite(arrays)
        if bad is not None:
            log.info("not caching %s entry %s: %r is not finite", self.namespace, key[:12], bad)
            return False
        try:
            meta_text = json.dumps(meta, sort_keys=True, allow_nan=False)
        except ValueError:
            log.info(
                "not caching %s entry %s: its metadata is not finite", self.namespace, key[:12]
            )
            return False
        content = {
            **arrays,
            _META: np.array(meta_text),
            _CHECKSUM: np.array(entry_checksum(key, arrays, meta_text)),
        }
        path = self.path(key)
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            if path.is_dir() and not path.is_symlink():
                self._discard(path)
            write_atomic(path, npz_writer(content, compressed=self.compressed))
        except (OSError, OutputError) as e:
            self.writable = False
            where = (self.namespace, os.path.abspath(self.root))
            if where not in _UNWRITABLE:  # several stores on one root (a report): one warning
                _UNWRITABLE.add(where)
                log.warning(
                    "cannot write the %s cache under %s (%s); continuing without caching",
                    self.namespace,
                    self.root,
                    " ".join(str(e).split()),
                )
            return False
        _UNWRITABLE.discard((self.namespace, os.path.abspath(self.root)))
        return True

    @staticmethod
    def _read(key: str, path: Path) -> tuple[dict[str, np.ndarray], dict]:
        with np.load(path, allow_pickle=False) as z:
            if not isinstance(z, np.lib.npyio.NpzFile):  # pragma: no cover - np.load opened .npy
                raise DamagedEntry("not an .npz archive")
            names = list(z.files)
            if _META not in names or _CHECKSUM not in names:
                raise DamagedEntry("no metadata or checksum")
            arrays = {n: z[n] for n in names if n not in (_META, _CHECKSUM)}
            meta_text = str(z[_META][()])
            stored = str(z[_CHECKSUM][()])
        if entry_checksum(key, arrays, meta_text) != stored:
            raise DamagedEntry("checksum mismatch")
        meta = json.loads(meta_text)
        if not isinstance(meta, dict):
            raise DamagedEntry("metadata is not a JSON object")
        bad = _finite(arrays)
        if bad is not None:
            raise DamagedEntry(f"array {bad!r} is not finite")
        return arrays, meta

    @staticmethod
    def _discard(path: Path) -> None:
        """Remove a damaged entry (a file, or a directory that took its name)."""
        with contextlib.suppress(OSError):
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink()


def finite_float(value: Any, name: str) -> float:
    """``value`` as a finite float, else :class:`DamagedEntry` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise DamagedEntry(f"{name} = {value!r} is not a finite number")
    return float(value)


def expect_shape(arrays: Mapping[str, np.ndarray], name: str, shape: tuple) -> np.ndarray:
    """``arrays[name]`` if its shape matches ``shape`` (None entries match any size)."""
    a = arrays.get(name)
    if a is None:
        raise DamagedEntry(f"array {name!r} is missing")
    if a.ndim != len(shape) or any(
        s is not None and s != n for s, n in zip(shape, a.shape, strict=True)
    ):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise DamagedEntry(f"array {name!r} has shape {a.shape}, expected {want}")
    return a
