"""Read a ``run`` or ``compare`` output folder back, checked, for export and animation.

A ``run`` folder holds ``result.npz`` and ``summary.json``; the lattice and the
leaders come from the scene echoed in ``summary.json`` (its ``[initial]`` table
is left out: the recorded positions already say where the elements were). A
``compare`` folder holds ``compare.npz``, ``metrics.json`` and one
``fe_<model>.npz`` per continuum model (older folders without them carry the
same mesh arrays inside ``compare.npz``).

Every problem is an :class:`ExportError` whose message names the file and what
is wrong with it, before anything is written.
"""

from __future__ import annotations

import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from discrete import Lattice, Model

from ..errors import UserError
from ..io import read_json_document
from ._fields import bond_break_steps

__all__ = [
    "ExportError",
    "RunFrames",
    "FEMesh",
    "CompareData",
    "output_kind",
    "read_run",
    "read_compare",
]

RESULT = "result.npz"
SUMMARY = "summary.json"
COMPARE = "compare.npz"
METRICS = "metrics.json"


class ExportError(UserError):
    """A folder that cannot be exported (not an output folder, missing or bad arrays)."""


@dataclass(frozen=True)
class RunFrames:
    """The recorded frames of a ``run`` output.

    Attributes
    ----------
    folder : Path
    name : str
        Scene name.
    model : discrete.Model
        Lattice and leaders of the scene.
    steps : (n,) int64
        Time step of each frame, increasing (``[0]`` for a direct solve, which has no time).
    positions : (n, *shape, d) float64
        True positions at each frame.
    broken, broken_step : (m, 2, d) int64, (m,) int64
        Every broken bond and the step it broke (0 for defects).
    energy : (t + 1,) float64 or None
        DEE at every step, if recorded.
    recorded : bool
        Whether the frames are a recorded trajectory (else only the final state).
    """

    folder: Path
    name: str
    model: Model
    steps: np.ndarray
    positions: np.ndarray
    broken: np.ndarray
    broken_step: np.ndarray
    energy: np.ndarray | None
    recorded: bool

    @property
    def lattice(self) -> Lattice:
        return self.model.lattice

    @property
    def n_frames(self) -> int:
        return int(self.steps.size)


@dataclass(frozen=True)
class FEMesh:
    """One continuum model's FE mesh: vertices (nv, 2), triangles (nt, 3), displacement (nv, 2)."""

    model: str
    points: np.ndarray
    triangles: np.ndarray
    displacement: np.ndarray


@dataclass(frozen=True)
class CompareData:
    """A ``compare`` output: lattice nodes, their displacements and the FE meshes."""

    folder: Path
    scene: str
    points: np.ndarray
    u_discrete: np.ndarray
    u_models: dict[str, np.ndarray]
    meshes: dict[str, FEMesh]


def output_kind(folder: str | Path) -> str:
    """``"run"`` or ``"compare"``: what kind of output ``folder`` is (a run wins if both)."""
    d = Path(folder)
    if not d.exists():
        raise ExportError(f"{d}: no such folder")
    if not d.is_dir():
        raise ExportError(f"{d}: not a folder (give the folder a run or compare wrote)")
    if (d / RESULT).is_file():
        return "run"
    if (d / COMPARE).is_file():
        return "compare"
    raise ExportError(
        f"{d}: not a run or compare output (no {RESULT} or {COMPARE}; "
        "make one with `centroid-fe run SCENE --out DIR` or `centroid-fe compare SCENE --out DIR`)"
    )


def _load_npz(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise ExportError(f"{path}: file not found") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise ExportError(f"{path}: not a readable .npz archive ({e})") from None


def _need(arrays: dict, path: Path, key: str) -> np.ndarray:
    if key not in arrays:
        raise ExportError(f"{path}: missing array {key!r}")
    return arrays[key]


def _scene_model(summary_path: Path, doc: dict) -> tuple[str, Model]:
    """The scene's name and discrete model, rebuilt from the echo in ``summary.json``."""
    from ..scenes import SceneError, parse_scene

    echo = doc.get("scene")
    toml = echo.get("toml") if isinstance(echo, dict) else None
    if not isinstance(toml, dict):
        raise ExportError(f"{summary_path}: scene.toml: missing (the scene echo of the run)")
    toml = {k: v for k, v in toml.items() if k != "initial"}  # positions come from the frames
    source = echo.get("source")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the run already reported them
            scene = parse_scene(toml, source=source)
    except SceneError as e:
        raise ExportError(f"{summary_path}: scene echo does not parse ({e})") from None
    return scene.name, scene.model


def _check_broken(path: Path, lat: Lattice, broken: np.ndarray, steps: np.ndarray) -> None:
    d = lat.dim
    if broken.ndim != 3 or broken.shape[1:] != (2, d) or steps.shape != broken.shape[:1]:
        raise ExportError(
            f"{path}: broken must be (m, 2, {d}) with broken_step (m,) "
            f"(got {broken.shape} and {steps.shape})"
        )
    if not len(broken):
        return
    inside = np.all((broken >= 0) & (broken < np.array(lat.shape)), axis=(1, 2))
    if not inside.all():
        bad = broken[~inside][0].tolist()
        raise ExportError(f"{path}: broken bond {bad} is outside the lattice {list(lat.shape)}")
    if np.any(steps < 0):
        raise ExportError(f"{path}: broken_step has negative entries")
    try:
        bond_break_steps(lat, broken, steps)
    except ValueError:
        raise ExportError(f"{path}: a broken pair is not a bond of the scene's lattice") from None


def read_run(folder: str | Path) -> RunFrames:
    """Read and check a ``run`` output folder."""
    d = Path(folder)
    rpath = d / RESULT
    spath, doc = read_json_document(
        d, SUMMARY, ExportError, SUMMARY, "centroid-fe run SCENE --out DIR"
    )
    name, model = _scene_model(spath, doc)
    lat = model.lattice
    arrays = _load_npz(rpath)
    pos = np.asarray(_need(arrays, rpath, "positions"), dtype=float)
    grid = (*lat.shape, lat.dim)
    if pos.shape != grid:
        raise ExportError(
            f"{rpath}: positions has shape {list(pos.shape)}, but the scene's lattice "
            f"needs {list(grid)}"
        )
    t = int(np.asarray(_need(arrays, rpath, "t")).reshape(()))
    broken = np.asarray(_need(arrays, rpath, "broken"), dtype=np.int64)
    broken_step = np.asarray(_need(arrays, rpath, "broken_step"), dtype=np.int64).reshape(-1)
    _check_broken(rpath, lat, broken, broken_step)
    has_traj = "trajectory" in arrays
    if has_traj != ("trajectory_steps" in arrays):
        missing = "trajectory_steps" if has_traj else "trajectory"
        raise ExportError(f"{rpath}: missing array {missing!r} (the trajectory needs both)")
    if has_traj:
        frames = np.asarray(arrays["trajectory"], dtype=float)
        steps = np.asarray(arrays["trajectory_steps"], dtype=np.int64).reshape(-1)
        if frames.shape != (steps.size, *grid) or steps.size == 0:
            raise ExportError(
                f"{rpath}: trajectory has shape {list(frames.shape)}, expected "
                f"[{steps.size}, {', '.join(map(str, grid))}] (one frame per trajectory_steps)"
            )
        if np.any(np.diff(steps) <= 0) or steps[0] < 0:
            raise ExportError(f"{rpath}: trajectory_steps must increase from >= 0")
    else:
        frames = pos[None]
        steps = np.array([max(t, 0)], dtype=np.int64)  # a direct solve: the time leaders are held
    if not np.all(np.isfinite(frames)):
        raise ExportError(f"{rpath}: positions are not all finite")
    energy = arrays.get("energy")
    energy = None if energy is None else np.asarray(energy, dtype=float).reshape(-1)
    return RunFrames(d, name, model, steps, frames, broken, broken_step, energy, has_traj)


def _mesh_from(path: Path, arrays: dict, keys: tuple[str, str, str], model: str) -> FEMesh:
    pts = np.asarray(_need(arrays, path, keys[0]), dtype=float)
    tri = np.asarray(_need(arrays, path, keys[1]))
    u = np.asarray(_need(arrays, path, keys[2]), dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or u.shape != pts.shape:
        raise ExportError(
            f"{path}: {keys[0]} and {keys[2]} must both be (nv, 2) "
            f"(got {list(pts.shape)} and {list(u.shape)})"
        )
    if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
        raise ExportError(f"{path}: {keys[1]} must be (nt, 3) integers (got {list(tri.shape)})")
    if tri.size and (tri.min() < 0 or tri.max() >= len(pts)):
        raise ExportError(f"{path}: {keys[1]} refers to vertices outside {keys[0]}")
    return FEMesh(model, pts, tri.astype(np.int64), u)


def read_compare(folder: str | Path) -> CompareData:
    """Read and check a ``compare`` output folder."""
    d = Path(folder)
    cpath = d / COMPARE
    mpath, metrics = read_json_document(
        d, METRICS, ExportError, METRICS, "centroid-fe compare SCENE --out DIR"
    )
    arrays = _load_npz(cpath)
    points = np.asarray(_need(arrays, cpath, "points"), dtype=float)
    u_d = np.asarray(_need(arrays, cpath, "u_discrete"), dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or u_d.shape != points.shape:
        raise ExportError(
            f"{cpath}: points and u_discrete must both be (n, 2) "
            f"(got {list(points.shape)} and {list(u_d.shape)})"
        )
    models = [k[2:] for k in arrays if k.startswith("u_") and k != "u_discrete"]
    if not models:
        raise ExportError(f"{cpath}: no u_<model> array (no continuum model was compared)")
    u_models, meshes = {}, {}
    for m in models:
        u = np.asarray(arrays[f"u_{m}"], dtype=float)
        if u.shape != points.shape:
            raise ExportError(f"{cpath}: u_{m} has shape {list(u.shape)}, not {list(points.shape)}")
        u_models[m] = u
        fpath = d / f"fe_{m}.npz"
        if fpath.is_file():
            meshes[m] = _mesh_from(
                fpath, _load_npz(fpath), ("points", "triangles", "displacement"), m
            )
        elif f"mesh_points_{m}" in arrays:
            keys = (f"mesh_points_{m}", f"mesh_triangles_{m}", f"mesh_u_{m}")
            meshes[m] = _mesh_from(cpath, arrays, keys, m)
        else:
            raise ExportError(f"{fpath}: file not found (the FE mesh of {m}; run compare again)")
    scene = str(metrics.get("scene", d.name))
    return CompareData(d, scene, points, u_d, u_models, meshes)
