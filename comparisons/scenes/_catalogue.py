"""The scenes shipped with the package, by name (no model code imported).

Kept apart from :mod:`comparisons.scenes` so that listing the catalogue
(``centroid-fe scenes``) does not load the discrete model and its compiled
kernel.
"""

from __future__ import annotations

import difflib
import tomllib
from pathlib import Path

from ..errors import SceneError

__all__ = ["SCENES_DIR", "scene_path", "shipped_scenes"]

#: Directory of the scenes shipped with the package (package data).
SCENES_DIR = Path(__file__).resolve().parent


def scene_path(name: str) -> Path:
    """Path of the shipped scene ``name`` (e.g. ``"fig8-fni"``).

    Raises
    ------
    SceneError
        If there is no such shipped scene (the message suggests close names).
    """
    path = SCENES_DIR / f"{name}.toml"
    if not path.is_file():
        names = [p.stem for p in sorted(SCENES_DIR.glob("*.toml"))]
        close = difflib.get_close_matches(name, names, n=3)
        hint = f"did you mean {', '.join(repr(c) for c in close)}? " if close else ""
        raise SceneError(
            name,
            "scene",
            f"no such file and no shipped scene of that name; {hint}"
            "`centroid-fe scenes` lists the shipped ones",
        )
    return path


def shipped_scenes() -> list[tuple[str, str]]:
    """``(name, first line of description)`` of every shipped scene, sorted by name.

    Only the description is read, so one broken file does not hide the others.
    """
    out = []
    for path in sorted(SCENES_DIR.glob("*.toml"), key=lambda p: p.stem):
        try:
            with path.open("rb") as fh:
                desc = tomllib.load(fh).get("description", "")
        except (OSError, tomllib.TOMLDecodeError) as e:  # pragma: no cover - shipped files parse
            desc = f"(unreadable: {e})"
        out.append((path.stem, _first_line(desc if isinstance(desc, str) else "")))
    return out


def _first_line(text: str) -> str:
    for line in str(text).splitlines():
        if line.strip():
            return line.strip()
    return ""
