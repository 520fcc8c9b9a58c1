"""Typed readers of TOML values: each one returns a checked value or fails with the key.

:class:`Reader` is the base of the table readers (:mod:`._model`, :mod:`._run`).
A failure raises :class:`~comparisons.errors.SceneError`, one line
``<file>: <key>: <problem>``; a harmless inconsistency (a key without effect)
is a :class:`~comparisons.errors.SceneWarning`.
"""

from __future__ import annotations

import difflib
import math
import reprlib
import warnings
from pathlib import Path
from typing import Any

from ..errors import SceneError, SceneWarning
from . import _bounds

__all__: list[str] = []


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


class Reader:
    """Typed accessors that raise :class:`SceneError` with the key path."""

    def __init__(self, source: Path | None) -> None:
        self.source = source
        self.file = str(source) if source is not None else "<scene>"

    def fail(self, key: str, problem: str) -> None:
        raise SceneError(self.file, key, problem)

    def warn(self, key: str, problem: str) -> None:
        """A harmless inconsistency (a key that has no effect): say so, go on."""
        warnings.warn(f"{self.file}: {key}: {problem}", SceneWarning, stacklevel=4)

    def memory(self, key: str, parts: dict[str, int], advice: str) -> None:
        """Refuse when the estimated ``parts`` (bytes by name) exceed the memory available."""
        need = sum(parts.values())
        avail = _bounds.available_memory()
        if avail is None or need <= avail:
            return
        detail = ", ".join(f"{k} {_bounds.size_text(b)}" for k, b in parts.items() if b)
        self.fail(
            key,
            f"needs about {_bounds.size_text(need)} of memory ({detail}), more than the "
            f"{_bounds.size_text(avail)} available; {advice}",
        )

    # ---------------------------------------------------------- primitives
    def keys(self, table: dict, prefix: str, allowed: tuple[str, ...]) -> None:
        for k in table:
            if k not in allowed:
                close = difflib.get_close_matches(k, allowed, n=1, cutoff=0.6)
                hint = (
                    f"did you mean {close[0]!r}?" if close else f"known keys: {', '.join(allowed)}"
                )
                self.fail(_join(prefix, k), f"unknown key; {hint}")

    def table(self, doc: dict, key: str, *, required: bool = False) -> dict | None:
        if key not in doc:
            if required:
                self.fail(key, f"missing; the scene needs a [{key}] table")
            return None
        t = doc[key]
        if not isinstance(t, dict):
            self.fail(key, f"must be a table [{key}] (got {_type(t)})")
        return t

    def string(self, v: Any, key: str, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(v, str):
            self.fail(key, f"must be a string (got {_type(v)})")
        if choices is not None and v not in choices:
            close = difflib.get_close_matches(v, choices, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            self.fail(key, f"{_show(v)} unknown; {hint}pick one of {list(choices)}")
        return v

    def integer(
        self, v: Any, key: str, *, minimum: int | None = None, maximum: int | None = None
    ) -> int:
        """An integer in ``[minimum, maximum]``; a float is refused even when whole."""
        if isinstance(v, bool) or not isinstance(v, int):
            whole = isinstance(v, float) and v.is_integer()
            if whole and (maximum is None or abs(v) <= maximum):
                extra = f"; write {int(v)}"
            elif whole:
                extra = f"; at most {_bound(maximum)}"
            else:
                extra = ""
            self.fail(key, f"must be an integer (got {_type(v)} {_show(v)}{extra})")
        if minimum is not None and v < minimum:
            self.fail(key, f"must be >= {minimum} (got {_show(v)})")
        if maximum is not None and v > maximum:
            self.fail(key, f"must be <= {_bound(maximum)} (got {_show(v)})")
        return v

    def number(
        self,
        v: Any,
        key: str,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
        allow_inf: bool = False,
    ) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            self.fail(key, f"must be a number (got {_type(v)} {_show(v)})")
        x = float(v)
        if math.isnan(x):
            self.fail(key, "must be a number, not nan")
        if math.isinf(x) and not (allow_inf and x > 0):
            self.fail(key, f"must be finite (got {x})")
        if positive and not x > 0:
            self.fail(key, f"must be > 0 (got {x})")
        if minimum is not None and x < minimum:
            self.fail(key, f"must be >= {minimum} (got {x})")
        if maximum is not None and x > maximum:
            self.fail(key, f"must be <= {_bound(maximum)} (got {x:g})")
        return x

    def boolean(self, v: Any, key: str) -> bool:
        if not isinstance(v, bool):
            self.fail(key, f"must be true or false (got {_type(v)} {_show(v)})")
        return v

    def array(self, v: Any, key: str) -> list:
        if not isinstance(v, list):
            self.fail(key, f"must be an array (got {_type(v)} {_show(v)})")
        return v

    def index(self, v: Any, key: str, dim: int) -> tuple[int, ...]:
        """One element index: an array of ``dim`` integers."""
        arr = self.array(v, key)
        if len(arr) != dim:
            self.fail(key, f"an index of this {dim}D lattice has {dim} entries (got {_show(arr)})")
        return tuple(self.integer(c, f"{key}[{i}]") for i, c in enumerate(arr))

    def vector(self, v: Any, key: str, dim: int, what: str, where: str = "") -> tuple[float, ...]:
        arr = self.array(v, key)
        if len(arr) != dim:
            self.fail(key, f"{what} needs {dim} component(s){where} (got {len(arr)}: {_show(arr)})")
        return tuple(self.number(c, f"{key}[{i}]") for i, c in enumerate(arr))


def _type(v: Any) -> str:
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, int):
        return "integer"
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    if isinstance(v, dict):
        return "table"
    return type(v).__name__


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxdict = 3, 6, 4
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = 60, 40, 40


def _show(v: Any) -> str:
    """``repr(v)``, cut short for values that would make a message longer than a line."""
    return _SHORT.repr(v)


def _bound(n: int | float) -> str:
    """A limit in words: ``2**53`` reads better than its sixteen digits."""
    if n == _bounds.MAX_STEP:
        return "2**53 (= 9.0e15; counts beyond it are not exact in the kernel's clock)"
    return f"{n:g}" if isinstance(n, float) else str(n)
