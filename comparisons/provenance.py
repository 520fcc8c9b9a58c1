"""Where a result came from: versions, git revision, source hashes, scene hash.

One function, :func:`provenance`, stamps every JSON output of the toolkit
(``summary.json``, ``metrics.json``, ``crack.json``, ``bench.json``, the
regression baseline, ...) with the same block:

``{"centroid-fe": "0.1.0", "git": "<sha>[+dirty]" | null, "python": ..., "packages":
{"numpy": ..., ...}, "code": {"discrete": "<hash>", "continuum": "<hash>"},
"scene": "<sha256 of the scene's TOML document>" | absent}``

The source hashes (:func:`source_hash`) are the ones the caches key on, so a
cached number and the provenance of a file agree about which code made them.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import platform
import subprocess
from pathlib import Path
from typing import Any

__all__ = [
    "PACKAGES",
    "version",
    "git_revision",
    "package_versions",
    "source_hash",
    "code_version",
    "scene_hash",
    "provenance",
]

#: Distributions whose versions a result depends on.
PACKAGES = ("numpy", "scipy", "numba", "scikit-fem", "meshio", "matplotlib")

_ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def version() -> str:
    """The installed distribution's version (``0+unknown`` when run from a bare source tree)."""
    try:
        return importlib.metadata.version("centroid-fe")
    except importlib.metadata.PackageNotFoundError:
        return "0+unknown"


@functools.cache
def git_revision() -> str | None:
    """``<sha>`` of the source tree (``+dirty`` with modified tracked files); None outside git."""
    try:
        rev = subprocess.run(
            ["git", "-C", str(_ROOT), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
        if rev.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "-C", str(_ROOT), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
        return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


@functools.cache
def package_versions() -> dict[str, str | None]:
    """Python and :data:`PACKAGES` versions, from the installed metadata (imports nothing)."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in PACKAGES:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    return out


@functools.cache
def source_hash(package: str) -> str:
    """First 16 hex digits of the SHA-256 of a top-level package's ``.py`` sources."""
    root = _ROOT / package
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def code_version(package: str) -> str:
    """``<version>+<source hash>`` of ``discrete`` or ``continuum``: what a cache keys on."""
    return f"{version()}+{source_hash(package)}"


def scene_hash(document: dict) -> str:
    """SHA-256 of a scene's TOML document (canonical JSON, sorted keys)."""
    text = json.dumps(document, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def provenance(scene_document: dict | None = None) -> dict[str, Any]:
    """The provenance block stamped into every JSON output."""
    out: dict[str, Any] = {
        "centroid-fe": version(),
        "git": git_revision(),
        "packages": package_versions(),
        "code": {p: source_hash(p) for p in ("discrete", "continuum")},
    }
    if scene_document is not None:
        out["scene"] = scene_hash(scene_document)
    return out
