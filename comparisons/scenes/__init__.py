"""Scene files: the dataclasses, the parser, the catalogue and the shipped TOML scenes."""

from __future__ import annotations

from ._catalogue import (
    SCENES_DIR,
    scene_path,
    shipped_scenes,
)
from ._parse import (
    CONTINUUM_MODELS,
    RECORDS,
    ContinuumSpec,
    RunSpec,
    Scene,
    SceneError,
    SceneWarning,
    load_scene,
    parse_scene,
)

__all__ = [
    "SCENES_DIR",
    "scene_path",
    "shipped_scenes",
    "SceneError",
    "SceneWarning",
    "RunSpec",
    "ContinuumSpec",
    "Scene",
    "load_scene",
    "parse_scene",
    "RECORDS",
    "CONTINUUM_MODELS",
]
