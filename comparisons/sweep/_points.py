"""The points of a sweep: the scene document with the axis values set, validated, hashed.

Each point is the base document with ``[set]`` and its axis values applied,
parsed like any scene file; :func:`build_points` parses every point before
anything runs, so a bad key or value is refused with one line naming the sweep
file and the key. A point's hash names its scene content, the verb and the code
version: the table's ``point`` column and the folder of its files.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import warnings
from dataclasses import dataclass, field
from typing import Any

from ..errors import SceneError
from ..provenance import code_version, scene_hash
from ._spec import SweepError, SweepSpec, _plain

__all__ = ["Point", "set_key", "point_hash", "build_points", "cell_text"]


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its grid position, axis values, scene document and hash."""

    index: int
    values: tuple[Any, ...]  # one per key of SweepSpec.keys
    document: dict = field(repr=False)
    hash: str


# ------------------------------------------------------------------ points
class _KeyProblem(Exception):
    pass


def set_key(document: dict, key: str, value: Any) -> None:
    """Set the dotted ``key`` of a scene ``document`` (in place) to ``value``.

    Array items are addressed by index (``leaders.0.at``); missing tables on the
    way are created. Raises ``ValueError`` (one line) when the path cannot be set.
    """
    parts = key.split(".")
    node: Any = document
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        here = ".".join(parts[:depth]) or "the scene"
        if isinstance(node, list):
            if not part.isdigit():
                raise ValueError(
                    f"{here} is an array: address its items by index 0..{len(node) - 1}, "
                    f"not {part!r}"
                )
            i = int(part)
            if i >= len(node):
                raise ValueError(f"{here} has {len(node)} item(s): index {i} is out of range")
        elif isinstance(node, dict):
            i = part
            if not last and i not in node:
                if parts[depth + 1].isdigit():
                    raise ValueError(f"the scene has no array {'.'.join(parts[: depth + 1])}")
                node[i] = {}
        else:
            raise ValueError(f"{here} is {_kind(node)} ({node!r}), not a table or an array")
        if last:
            node[i] = copy.deepcopy(value)
            return
        node = node[i]


def _kind(v: Any) -> str:
    return {str: "a string", bool: "a boolean", int: "an integer", float: "a number"}.get(
        type(v), type(v).__name__
    )


def point_hash(document: dict, verb: str) -> str:
    """16 hex digits naming a point: its scene content, the verb and the code version.

    The code version covers every source of the toolkit (``discrete``,
    ``continuum``, ``comparisons``), so a rerun after a code change recomputes.
    """
    text = json.dumps(
        {
            "scene": scene_hash(document),
            "verb": verb,
            "code": {p: code_version(p) for p in ("discrete", "continuum", "comparisons")},
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def build_points(spec: SweepSpec) -> list[Point]:
    """Every point of the sweep in grid order, each parsed (validated) as a scene.

    Raises
    ------
    SweepError
        At the first point that cannot be built or is not a valid scene; the
        message names the sweep file, the axis key and the value.
    """
    from ..scenes import parse_scene

    base = copy.deepcopy(spec.scene_document)
    for key, value in spec.fixed:
        try:
            set_key(base, key, value)
        except ValueError as e:
            raise SweepError(spec.source, f"set.{key}", str(e)) from None
    keys = spec.keys
    points: list[Point] = []
    seen_warnings: dict[str, Warning] = {}
    for index, combo in enumerate(itertools.product(*(a.values for a in spec.axes))):
        values = tuple(v for per_axis in combo for v in per_axis)
        doc = copy.deepcopy(base)
        for key, value in zip(keys, values, strict=True):
            try:
                set_key(doc, key, value)
            except ValueError as e:
                raise SweepError(spec.source, key, str(e)) from None
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                scene = parse_scene(doc, source=spec.scene_source)
            except SceneError as e:
                raise SweepError(
                    spec.source, _blame(keys, e.key), _where(keys, values, e)
                ) from None
        for w in caught:
            seen_warnings.setdefault(str(w.message), w.message)
        _check_verb(spec, scene, keys, values)
        points.append(Point(index, values, doc, point_hash(doc, spec.verb)))
    for message in seen_warnings.values():
        warnings.warn(message, stacklevel=2)
    return points


def _bracket(key: str) -> str:
    """``leaders.0.at`` -> ``leaders[0].at``, the form scene errors name keys in."""
    return ".".join(p if not p.isdigit() else f"[{p}]" for p in key.split(".")).replace(".[", "[")


def _blame(keys: tuple[str, ...], scene_key: str) -> str:
    """The axis key a scene error is about (the longest one that contains or is in it)."""
    hits = [
        k for k in keys if scene_key.startswith(_bracket(k)) or _bracket(k).startswith(scene_key)
    ]
    return max(hits, key=len) if hits else ", ".join(keys)


def _where(keys: tuple[str, ...], values: tuple[Any, ...], e: SceneError) -> str:
    setting = ", ".join(f"{k} = {cell_text(v)}" for k, v in zip(keys, values, strict=True))
    return f"the point {setting} is not a valid scene: {e.key}: {e.problem}"


def _check_verb(spec: SweepSpec, scene: Any, keys, values) -> None:
    setting = ", ".join(f"{k} = {cell_text(v)}" for k, v in zip(keys, values, strict=True))
    if spec.verb == "crack" and scene.model.fracture is None:
        raise SweepError(spec.source, "verb", f"crack needs a [fracture] table ({setting})")
    if spec.verb == "compare" and scene.continuum is None:
        raise SweepError(spec.source, "verb", f"compare needs a [continuum] table ({setting})")


def cell_text(value: Any) -> str:
    """A value as a CSV cell: strings as they are, everything else as JSON."""
    if isinstance(value, str):
        return value
    return json.dumps(_plain(value), separators=(", ", ": "))
