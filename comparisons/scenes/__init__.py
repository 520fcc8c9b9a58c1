"""Scene files: the dataclasses, the parser, the catalogue and the shipped TOML scenes."""

from __future__ import annotations

from ._catalogue import (
    SCENES_DIR,
    scene_path,
    shipped_scenes,
)
from ._load import (
    load_scene,
    parse_scene,
)
from ._spec import (
    RECORDS,
    SCENE_KEYS,
    ContinuumSpec,
    RunSpec,
    Scene,
    SceneError,
    SceneWarning,
)

__all__ = [
    "SCENES_DIR",
    "scene_path",
    "shipped_scenes",
    "load_scene",
    "parse_scene",
    "SceneError",
    "SceneWarning",
    "RunSpec",
    "ContinuumSpec",
    "Scene",
    "RECORDS",
    "SCENE_KEYS",
]
