"""Scene files: TOML in, frozen dataclasses out, parsed once.

A scene is one TOML file. :func:`load_scene` reads a shipped scene by name
(``"fig8-fni"``, see :func:`~comparisons.scenes.shipped_scenes`) or any file by
path, checks every key and turns it into a :class:`~comparisons.scenes.Scene`:
a :class:`discrete.Model` plus how far to run it and, optionally, its
finite-element counterparts. Nothing downstream looks at the raw TOML again (it
is kept in ``Scene.raw`` only to echo it in run summaries).

Every problem is reported as a :class:`~comparisons.errors.SceneError` whose
message is one line, ``<file>: <key>: <problem>``, where ``key`` is the path of
the offending entry, e.g. ``leaders[1].motion.velocity`` (array indices count
from 0). The keys, their types and defaults are documented in ``docs/scenes.md``.
"""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

from discrete.lattice import LatticeError
from discrete.leaders import MotionError
from discrete.model import Model, ModelError

from ..errors import SceneError
from . import _bounds
from ._catalogue import scene_path
from ._leaders import LeaderTables
from ._model import ModelTables
from ._run import RunTables
from ._spec import _NAME_RE, _TOP_KEYS, Scene

__all__ = ["load_scene", "parse_scene"]


class _Parser(ModelTables, LeaderTables, RunTables):
    """All table readers of one scene file."""


# ------------------------------------------------------------------ loading
def load_scene(name_or_path: str | Path) -> Scene:
    """Read and validate a scene: a shipped name or a path to a TOML file.

    A string that names an existing file, ends in ``.toml`` or contains a path
    separator is a path; anything else is looked up among the shipped scenes.

    Raises
    ------
    SceneError
        On the first problem found: ``<file>: <key>: <problem>``.
    """
    path = _resolve(name_or_path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SceneError(
            _shown(path), "scene", f"cannot read the file ({e.strerror or e})"
        ) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SceneError(path, "syntax", f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(path, "syntax", f"invalid TOML: {e}") from None
    except RecursionError:  # brackets nested beyond what the TOML reader can follow
        raise SceneError(
            path,
            "syntax",
            f"arrays or tables nested too deep to read; a scene needs at most "
            f"{_bounds.MAX_DEPTH} levels",
        ) from None
    return parse_scene(doc, source=path)


def _resolve(name_or_path: str | Path) -> Path:
    try:
        if isinstance(name_or_path, Path):
            path = name_or_path
        else:
            s = str(name_or_path)
            p = Path(s)
            if not (p.is_file() or s.endswith(".toml") or "/" in s or "\\" in s):
                return scene_path(s)
            path = p
        if not path.is_file():
            what = "is a directory, not a scene file" if path.is_dir() else "file not found"
            raise SceneError(path, "scene", what)
    except OSError as e:  # e.g. a file name longer than the file system allows
        why = e.strerror or type(e).__name__
        raise SceneError(_shown(name_or_path), "scene", f"cannot open the file ({why})") from None
    except ValueError as e:  # an embedded NUL byte
        raise SceneError(_shown(name_or_path), "scene", f"not a usable file name ({e})") from None
    return path


def _shown(name: str | Path, limit: int = 120) -> str:
    """A file name fit for a one-line message: the middle of a very long one is elided."""
    s = str(name)
    return s if len(s) <= limit else f"{s[: limit // 2]}...{s[-limit // 2 :]} ({len(s)} chars)"


# ------------------------------------------------------------------ parsing
def parse_scene(doc: dict, *, source: str | Path | None = None) -> Scene:
    """Validate a TOML document (a ``dict`` as from :mod:`tomllib`) into a :class:`Scene`.

    ``source`` names the file in messages and anchors relative paths
    (``[initial] path``); without it they are relative to the working directory.
    """
    src = Path(source) if source is not None else None
    p = _Parser(src)
    if not isinstance(doc, dict):
        p.fail("scene", "the document must be a TOML table")
    deep = _bounds.too_deep(doc)
    if deep is not None:
        p.fail(deep, f"nested more than {_bounds.MAX_DEPTH} levels deep; no scene key needs that")
    p.keys(doc, "", _TOP_KEYS)

    name = doc.get("name", src.stem if src is not None else "scene")
    name = p.string(name, "name")
    if not _NAME_RE.match(name):
        p.fail(
            "name",
            f"{name!r} must not contain '/' or '\\' nor start with '.' (it names a directory)",
        )
    description = p.string(doc.get("description", ""), "description")

    lattice = p.lattice(p.table(doc, "lattice", required=True))
    initial = p.initial(p.table(doc, "initial"), lattice)
    leaders = p.leaders(doc.get("leaders"), lattice)
    fracture = p.fracture(p.table(doc, "fracture"), lattice)
    run, pseudo = p.run(p.table(doc, "run", required=True), lattice)
    p.run_memory(run, lattice, fracture)
    p.check_starts(lattice, leaders, pseudo)
    p.check_run_against_model(run, leaders, fracture, pseudo)
    continuum = p.continuum(p.table(doc, "continuum"), lattice, leaders)

    try:
        model = Model(
            lattice=lattice,
            initial=initial,
            leaders=tuple(g for g, _ in leaders),
            pseudo_leaders=pseudo,
            fracture=fracture,
        )
    except ModelError as e:
        p.fail(e.key or "scene", _without_key(str(e), e.key))
    except (LatticeError, MotionError) as e:  # pragma: no cover - the readers check first
        p.fail("scene", str(e))
    if initial.kind in ("scaled", "random", "spectral"):  # cheap; an overflow is a bad input
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            try:
                model.x0()
            except ModelError as e:
                p.fail(e.key or "initial", str(e))
    return Scene(
        name=name,
        description=description,
        model=model,
        run=run,
        continuum=continuum,
        source=src,
        raw=doc,
    )


def _without_key(msg: str, key: str | None) -> str:
    """Drop a leading ``defects[0]: `` when the key already says it."""
    head, sep, rest = msg.partition(": ")
    return rest if sep and key and key.endswith(head) else msg
