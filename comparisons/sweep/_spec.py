"""Sweep files: a base scene, a verb and axes of values set on the scene's TOML document.

A sweep file is TOML::

    scene = "fig14-crack-stable"     # shipped scene name, or a path relative to this file
    verb = "run"                     # run | compare | crack          [run]
    name = "..."                     # names the default output folder [file stem]
    description = "..."
    [set]                            # optional: keys set on every point
    "run.record" = ["final", "broken"]
    [[axes]]
    key = "fracture.threshold"       # a dotted path into the scene document
    values = [1.10, 1.12, 1.14]      # or linspace = [start, stop, n]
    [[axes]]                         # a zipped axis: several keys change together
    key = ["lattice.shape", "leaders.1.at"]
    values = [[[8, 8], [[7, 7]]], [[12, 12], [[11, 11]]]]   # one list per point
    [figure]                         # optional: how the figures label their axes
    x_label = "s_c - s_f"
    reference = 2.5791972851         # plot reference - value on x instead of the value
    x_log = true                     # also y_log, y_label

Key paths walk tables by name and arrays by index: ``leaders.0.motion.velocity``
is the velocity of the first ``[[leaders]]`` group. A missing table on the way is
created (``fracture.threshold`` on a scene without ``[fracture]``); a missing
array item is an error.

The points are every combination of axis values (the last axis varies fastest).
Each point is the base document with ``[set]`` and its axis values applied,
parsed like any scene file; :func:`build_points` parses every point before
anything runs, so a bad key or value is refused with one line naming the sweep
file and the key.

``linspace = [start, stop, n]`` gives ``n`` evenly spaced numbers, rounded to 12
significant digits (so ``1.15`` is written as ``1.15``, not
``1.1500000000000001``); when ``start`` and ``stop`` are integers and every value
is whole, the values are integers (step counts, stop times).
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import SceneError
from ._errors import SweepError

__all__ = [
    "VERB_NAMES",
    "SweepError",
    "Axis",
    "FigureSpec",
    "SweepSpec",
    "load_sweep",
    "parse_sweep",
]

#: The verbs a sweep can run on each point.
VERB_NAMES = ("run", "compare", "crack")

_TOP_KEYS = ("name", "description", "scene", "verb", "set", "axes", "figure")
_AXIS_KEYS = ("key", "values", "linspace")
_FIGURE_KEYS = ("x_label", "y_label", "reference", "x_log", "y_log")


@dataclass(frozen=True)
class Axis:
    """One axis: the keys it sets (several for a zipped axis) and one value per key per point.

    ``values[i][j]`` is the value of ``keys[j]`` at the axis' ``i``-th position.
    """

    keys: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]

    @property
    def zipped(self) -> bool:
        return len(self.keys) > 1


@dataclass(frozen=True)
class FigureSpec:
    """Labels and scales of the sweep figures (all optional)."""

    x_label: str | None = None
    y_label: str | None = None
    reference: float | None = None
    x_log: bool = False
    y_log: bool = False


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file."""

    name: str
    description: str
    verb: str
    source: Path
    scene_source: Path
    scene_document: dict = field(repr=False)
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    figure: FigureSpec = FigureSpec()

    @property
    def keys(self) -> tuple[str, ...]:
        """Every axis key, in file order (the CSV's axis columns)."""
        return tuple(k for a in self.axes for k in a.keys)

    @property
    def size(self) -> int:
        return math.prod(len(a.values) for a in self.axes)


# ------------------------------------------------------------------ reading
def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (not its points: see :func:`build_points`).

    ``path`` is a file, or the name of a shipped sweep (:func:`shipped_sweeps`).
    """
    from ._catalogue import sweep_file

    path = sweep_file(path)
    if path.is_dir():
        raise SweepError(path, "sweep", "is a directory, not a sweep file")
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise SweepError(path, "sweep", "file not found") from None
    except OSError as e:
        raise SweepError(path, "sweep", f"cannot read the file ({e.strerror or e})") from None
    except UnicodeDecodeError as e:
        raise SweepError(path, "syntax", f"not UTF-8 text ({e.reason})") from None
    try:
        doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError) as e:
        raise SweepError(path, "syntax", f"invalid TOML: {e}") from None
    return parse_sweep(doc, source=path)


def parse_sweep(doc: dict, *, source: str | Path) -> SweepSpec:
    """Check a sweep document (a ``dict`` as from :mod:`tomllib`) read from ``source``."""
    src = Path(source)

    def fail(key: str, problem: str):
        raise SweepError(src, key, problem)

    _no_unknown(doc, _TOP_KEYS, "", fail)
    name = doc.get("name", src.stem)
    if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
        fail("name", f"must be a plain folder name (got {name!r})")
    description = doc.get("description", "")
    if not isinstance(description, str):
        fail("description", "must be a string")
    verb = doc.get("verb", "run")
    if verb not in VERB_NAMES:
        fail("verb", f"must be one of {', '.join(VERB_NAMES)} (got {verb!r})")
    if "scene" not in doc:
        fail("scene", "missing: name a shipped scene or a scene file")
    scene_source, scene_doc = _read_scene(doc["scene"], src, fail)

    fixed = doc.get("set", {})
    if not isinstance(fixed, dict):
        fail("set", 'must be a table of dotted keys, e.g. "run.steps" = 500')
    fixed_items = []
    for key, value in fixed.items():
        _check_key(key, f"set.{key}", fail)
        fixed_items.append((key, value))

    raw_axes = doc.get("axes")
    if not isinstance(raw_axes, list) or not raw_axes:
        fail("axes", "missing: give at least one [[axes]] table with key and values")
    axes = tuple(_axis(a, i, fail) for i, a in enumerate(raw_axes))
    seen: dict[str, str] = {}
    for i, a in enumerate(axes):
        for k in a.keys:
            if k in seen:
                fail(f"axes[{i}].key", f"{k!r} is already set by {seen[k]}")
            if k in fixed:
                fail(f"axes[{i}].key", f"{k!r} is also set in [set]")
            seen[k] = f"axes[{i}]"
    return SweepSpec(
        name=name,
        description=description,
        verb=verb,
        source=src,
        scene_source=scene_source,
        scene_document=scene_doc,
        fixed=tuple(fixed_items),
        axes=axes,
        figure=_figure(doc.get("figure", {}), fail),
    )


def _no_unknown(table: dict, allowed: tuple[str, ...], prefix: str, fail) -> None:
    for k in table:
        if k not in allowed:
            fail(prefix + k, f"unknown key; allowed: {', '.join(allowed)}")


def _read_scene(value: Any, sweep_file: Path, fail) -> tuple[Path, dict]:
    from ..scenes._catalogue import scene_path

    if not isinstance(value, str) or not value:
        fail("scene", f"must be a shipped scene name or a path (got {value!r})")
    candidate = (sweep_file.parent / value).resolve()
    if candidate.is_file():
        path = candidate
    elif value.endswith(".toml") or "/" in value or "\\" in value:
        fail("scene", f"{value!r}: file not found (paths are relative to the sweep file)")
    else:
        try:
            path = scene_path(value)
        except SceneError as e:
            fail("scene", f"{value!r}: {e.problem}")
    try:
        return path, tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        fail("scene", f"{path}: cannot read the scene ({e})")
    raise AssertionError  # pragma: no cover - fail() raised


def _check_key(key: Any, where: str, fail) -> None:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        fail(where, f"must be a dotted key path like 'fracture.threshold' (got {key!r})")


def _axis(a: Any, i: int, fail) -> Axis:
    where = f"axes[{i}]"
    if not isinstance(a, dict):
        fail(where, "must be a table with key and values (or linspace)")
    _no_unknown(a, _AXIS_KEYS, where + ".", fail)
    if "key" not in a:
        fail(f"{where}.key", "missing")
    raw_keys = a["key"]
    keys = tuple(raw_keys) if isinstance(raw_keys, list) else (raw_keys,)
    if not keys:
        fail(f"{where}.key", "an empty list of keys")
    for k in keys:
        _check_key(k, f"{where}.key", fail)
    if len(set(keys)) != len(keys):
        fail(f"{where}.key", "a key appears twice")
    if ("values" in a) == ("linspace" in a):
        fail(where, "give exactly one of values = [...] or linspace = [start, stop, n]")
    if "linspace" in a:
        if len(keys) > 1:
            fail(f"{where}.linspace", "a zipped axis (several keys) needs values = [[...], ...]")
        values = [(v,) for v in _linspace(a["linspace"], f"{where}.linspace", fail)]
    else:
        raw = a["values"]
        if not isinstance(raw, list) or not raw:
            fail(f"{where}.values", "must be a non-empty list")
        if len(keys) == 1:
            values = [(v,) for v in raw]
        else:
            values = []
            for j, v in enumerate(raw):
                if not isinstance(v, list) or len(v) != len(keys):
                    fail(
                        f"{where}.values[{j}]",
                        f"a zipped axis of {len(keys)} keys needs a list of {len(keys)} "
                        f"values per point (got {v!r})",
                    )
                values.append(tuple(v))
    texts = [json.dumps(_plain(v), sort_keys=True) for v in values]
    if len(set(texts)) != len(texts):
        fail(f"{where}.values", "a value appears twice (each point must be distinct)")
    return Axis(keys=keys, values=tuple(values))


def _linspace(v: Any, where: str, fail) -> list:
    def number(x):
        return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)

    if not (isinstance(v, list) and len(v) == 3 and number(v[0]) and number(v[1])):
        fail(where, f"must be [start, stop, n] with finite numbers (got {v!r})")
    start, stop, n = v
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        fail(where, f"n must be an integer >= 1 (got {n!r})")
    if n == 1:
        vals = [float(start)]
    else:
        vals = [start + (stop - start) * k / (n - 1) for k in range(n)]
    vals = [float(f"{x:.12g}") for x in vals]
    if isinstance(start, int) and isinstance(stop, int) and all(x == int(x) for x in vals):
        return [int(x) for x in vals]
    return vals


def _figure(t: Any, fail) -> FigureSpec:
    if not isinstance(t, dict):
        fail("figure", "must be a table")
    _no_unknown(t, _FIGURE_KEYS, "figure.", fail)
    for k in ("x_label", "y_label"):
        if k in t and not isinstance(t[k], str):
            fail(f"figure.{k}", "must be a string")
    for k in ("x_log", "y_log"):
        if k in t and not isinstance(t[k], bool):
            fail(f"figure.{k}", "must be true or false")
    ref = t.get("reference")
    if ref is not None and not (isinstance(ref, int | float) and not isinstance(ref, bool)):
        fail("figure.reference", "must be a number")
    return FigureSpec(
        x_label=t.get("x_label"),
        y_label=t.get("y_label"),
        reference=None if ref is None else float(ref),
        x_log=bool(t.get("x_log", False)),
        y_log=bool(t.get("y_log", False)),
    )


def _plain(v: Any) -> Any:
    from ..io import json_ready

    return json_ready(v, other=str)
