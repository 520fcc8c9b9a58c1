"""The identifications behind the re-judged claims: reduced fits, or full ones left on disk.

The report cannot afford a full-size identification per lattice and model
(minutes each), so by default it runs a *reduced* one: every FE solve on the
fixed coarsest mesh level (:data:`REDUCED_LEVEL`), the toolkit's fit for the
Cauchy and homogenized models, and for the second-gradient model a scan of the
gradient length at a held patch (an Argyris solve costs seconds even there).
When ``centroid-fe identify`` has left a full-size result for the same scene,
model and fitted names under ``reports/``, that one is used instead, with its
date. All FE solves go through the report's FE cache, so a warm build re-solves
nothing.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..engine import FECache, Store, content_key
from ..identify import Objective, identify, parameters_for
from ..provenance import scene_hash, source_hash

__all__ = [
    "REDUCED_LEVEL",
    "LENGTHS",
    "TINY_LENGTHS",
    "RESULTS_ROOT",
    "Fit",
    "with_model",
    "full_result",
    "fit_model",
    "scan_length",
    "identify_command",
    "result_key",
]

#: FE mesh level of every reduced identification (the coarsest).
REDUCED_LEVEL = 0
#: Gradient lengths (units of a) of the reduced second-gradient scan; the first is the Cauchy limit
#: (three Argyris solves, about 4 s each on the coarsest mesh).
LENGTHS = (0.01, 0.3, 1.0)
#: The scan of the tiny (CI) report: the Cauchy limit and the scenes' own length.
TINY_LENGTHS = (0.01, 1.0)
#: Where ``centroid-fe identify`` writes by default; searched for full-size results.
RESULTS_ROOT = Path("reports")


@dataclass
class Fit:
    """One lattice fitted by one continuum model.

    Attributes
    ----------
    scene, model : str
    fitted : tuple of str
        The parameters fitted (or scanned).
    values : dict
        Identified value of each fitted parameter (and the held ones of a scan).
    rms : float
        rms / U at the identified values.
    rms_default : float or None
        rms / U at the scene's own values (None for a scan: not solved, to save an
        Argyris solve).
    interval : dict
        The 1 % profile interval of each fitted parameter, ``None`` for a scan.
    flags : list of str
        ``"<name> at bound"``, ``"<name> flat"``, ``"degenerate"``, ``"scan"``.
    source : str
        ``"reduced"`` or ``"full"``.
    date : str or None
        Date of a full-size result.
    level : int
        FE mesh level of the fit.
    u : (n, 2) float64
        The model's displacement at the lattice nodes at the identified values.
    U : float
    profile : list of (l, rms)
        rms / U over the gradient length (second gradient only).
    seconds : float
    poisson_2d : float or None
    held : dict
        Parameters held at a value during a scan, with where the value came from.
    points, u_discrete : (n, 2) float64
        The lattice nodes and the lattice's displacement there (the fitted target).
    """

    scene: str
    model: str
    fitted: tuple[str, ...]
    values: dict[str, float]
    rms: float
    rms_default: float | None
    interval: dict[str, tuple[float, float] | None]
    flags: list[str]
    source: str
    level: int
    u: np.ndarray
    U: float
    date: str | None = None
    profile: list[tuple[float, float]] = field(default_factory=list)
    seconds: float = 0.0
    poisson_2d: float | None = None
    held: dict[str, str] = field(default_factory=dict)
    points: np.ndarray | None = None
    u_discrete: np.ndarray | None = None

    @property
    def node_error(self) -> np.ndarray:
        """``|u_D - u_C| / U`` at every node."""
        return np.linalg.norm(self.u_discrete - self.u, axis=1) / self.U


def with_model(scene: Any, model: str) -> Any:
    """The scene with ``model`` added to its ``[continuum]`` models (the same lattice and load)."""
    models = tuple(scene.continuum.models)
    if model in models:
        return scene
    cont = dataclasses.replace(scene.continuum, models=(*models, model))
    return dataclasses.replace(scene, continuum=cont)


def identify_command(scene: str, model: str, names: tuple[str, ...]) -> str:
    """The command that leaves a full-size result where :func:`full_result` finds it."""
    return f"centroid-fe identify {scene} --model {model} --fit {','.join(names)}"


def full_result(
    scene: Any, model: str, names: tuple[str, ...], root: Path | None = None
) -> tuple[dict, str] | None:
    """The newest ``identify.json`` under ``root`` for this scene, model and names, and its date.

    Only a document whose scene hash is that of ``scene`` counts (a result of
    an edited scene is stale). Returns ``None`` when there is none.
    """
    root = RESULTS_ROOT if root is None else Path(root)
    if not root.is_dir():
        return None
    want = scene_hash(scene.raw)
    found = []
    for path in root.rglob("identify.json"):
        try:
            doc = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if (
            doc.get("scene") == scene.name
            and doc.get("model") == model
            and tuple(doc.get("fit", ())) == tuple(names)
            and doc.get("provenance", {}).get("scene") == want
        ):
            found.append((path.stat().st_mtime, doc))
    if not found:
        return None
    mtime, doc = max(found, key=lambda f: f[0])
    day = _dt.datetime.fromtimestamp(mtime, tz=_dt.UTC).strftime("%Y-%m-%d")
    return doc, day


def _objective(scene: Any, model: str, names: tuple[str, ...], cache: FECache) -> Objective:
    params = parameters_for(model, list(names), scene.name)
    return Objective(scene=scene, model=model, params=params, cache=cache)


def _flags(at_bound: dict, notes: list[str]) -> list[str]:
    out = [f"{k} at bound" for k, v in at_bound.items() if v]
    for note in notes:
        if "not identifiable" in note:
            out.append(f"{note.split()[0]} flat")
        if "degenerate" in note:
            out.append("degenerate")
    return out


def fit_model(
    scene: Any, model: str, names: tuple[str, ...], cache: FECache, store: Store | None = None
) -> Fit:
    """The toolkit's identification of ``names`` (full-size result if one is on disk).

    A reduced fit is kept in ``store`` (keyed by the scene, the model, the names,
    the mesh level and the code), so a warm report re-fits nothing.
    """
    t0 = time.perf_counter()
    scene = with_model(scene, model)
    full = full_result(scene, model, names)
    if full is None:
        key = result_key("fit", scene, model=model, names=list(names))
        return _stored(store, key, lambda: _reduced_fit(scene, model, names, cache))
    obj = _objective(scene, model, names, cache)
    doc, day = full
    vals = tuple(float(doc["parameters"][n]) for n in names)
    u, U = obj.field(vals, int(doc["level"]))
    intervals = {n: tuple(doc["interval"][n]) for n in names}
    return Fit(
        scene.name,
        model,
        tuple(names),
        dict(zip(names, vals, strict=True)),
        float(doc["rms"]),
        float(doc["rms_default"]),
        intervals,
        _flags(doc.get("at_bound", {}), list(doc.get("notes", []))),
        "full",
        int(doc["level"]),
        u,
        U,
        date=day,
        profile=[tuple(p) for p in doc.get("profiles", {}).get("length", [])],
        seconds=time.perf_counter() - t0,
        poisson_2d=doc.get("poisson_2d"),
        points=obj.points,
        u_discrete=obj.target,
    )


def _reduced_fit(scene: Any, model: str, names: tuple[str, ...], cache: FECache) -> Fit:
    t0 = time.perf_counter()
    obj = _objective(scene, model, names, cache)
    ident = identify(scene, model, list(names), cache=cache, level=REDUCED_LEVEL)
    vals = tuple(ident.parameters[n] for n in names)
    u, U = obj.field(vals, REDUCED_LEVEL)
    return Fit(
        scene.name,
        model,
        tuple(names),
        dict(ident.parameters),
        ident.rms,
        ident.rms_default,
        {n: tuple(ident.interval[n]) for n in names},
        _flags(ident.at_bound, ident.notes),
        "reduced",
        REDUCED_LEVEL,
        u,
        U,
        profile=list(ident.profiles.get("length", [])),
        seconds=time.perf_counter() - t0,
        poisson_2d=ident.poisson_2d,
        points=obj.points,
        u_discrete=obj.target,
    )


def scan_length(
    scene: Any,
    patch: float,
    lengths: tuple[float, ...],
    cache: FECache,
    held_from: str,
    store: Store | None = None,
) -> Fit:
    """Second gradient: rms / U over ``lengths`` at the held ``patch`` (full result if on disk).

    The identified length is the scan's best; it is flagged at bound when that
    is the first (smallest) or the last scanned length.
    """
    names = ("length", "patch")
    scene = with_model(scene, "second_gradient")
    if full_result(scene, "second_gradient", names) is not None:
        return fit_model(scene, "second_gradient", names, cache)
    key = result_key("scan", scene, patch=float(patch), lengths=[float(v) for v in lengths])
    return _stored(
        store, key, lambda: _reduced_scan(scene, float(patch), lengths, cache, held_from)
    )


def _reduced_scan(
    scene: Any, patch: float, lengths: tuple[float, ...], cache: FECache, held_from: str
) -> Fit:
    names = ("length", "patch")
    t0 = time.perf_counter()
    obj = _objective(scene, "second_gradient", names, cache)
    ls = sorted(float(v) for v in lengths)
    profile = [(v, obj.rms((v, patch), REDUCED_LEVEL)) for v in ls]
    k = int(np.argmin([r for _, r in profile]))
    best = ls[k]
    u, U = obj.field((best, patch), REDUCED_LEVEL)
    flags = ["scan"] + (["length at bound"] if k in (0, len(ls) - 1) else [])
    return Fit(
        scene.name,
        "second_gradient",
        ("length",),
        {"length": best, "patch": float(patch)},
        profile[k][1],
        None,
        {"length": None},
        flags,
        "reduced",
        REDUCED_LEVEL,
        u,
        U,
        profile=profile,
        seconds=time.perf_counter() - t0,
        held={"patch": held_from},
        points=obj.points,
        u_discrete=obj.target,
    )


# ------------------------------------------------------------ result store

_ARRAYS = ("u", "points", "u_discrete")


def result_key(kind: str, scene: Any, **parts: Any) -> str:
    """Cache key of a reduced result (or of the job that makes it): what it is computed
    from, and every code it runs."""
    return content_key(
        "continuum",
        kind=kind,
        scene=scene_hash(scene.raw),
        models=list(scene.continuum.models),
        level=REDUCED_LEVEL,
        discrete=source_hash("discrete"),
        comparisons=source_hash("comparisons"),
        **parts,
    )


def _stored(store: Store | None, key: str, compute) -> Fit:
    """The stored :class:`Fit` under ``key``, else ``compute()`` stored there."""
    if store is not None:
        got = store.get(key, check=_check)
        if got is not None:
            arrays, meta = got
            return _from_meta(arrays, meta)
    fit = compute()
    if store is not None:
        arrays = {name: np.asarray(getattr(fit, name), dtype=float) for name in _ARRAYS}
        store.put(key, arrays, _meta(fit))
    return fit


def _meta(f: Fit) -> dict:
    return {
        "scene": f.scene,
        "model": f.model,
        "fitted": list(f.fitted),
        "values": {k: float(v) for k, v in f.values.items()},
        "rms": float(f.rms),
        "rms_default": None if f.rms_default is None else float(f.rms_default),
        "interval": {
            k: None if v is None else [float(x) for x in v] for k, v in f.interval.items()
        },
        "flags": list(f.flags),
        "source": f.source,
        "level": int(f.level),
        "U": float(f.U),
        "profile": [[float(a), float(b)] for a, b in f.profile],
        "seconds": float(f.seconds),
        "poisson_2d": None if f.poisson_2d is None else float(f.poisson_2d),
        "held": dict(f.held),
    }


def _check(arrays: dict, meta: dict) -> None:
    shapes = {name: arrays[name].shape for name in _ARRAYS}
    if len(set(shapes.values())) != 1 or shapes["u"][-1:] != (2,):
        raise ValueError(f"inconsistent stored fit arrays {shapes}")


def _from_meta(arrays: dict, meta: dict) -> Fit:
    return Fit(
        meta["scene"],
        meta["model"],
        tuple(meta["fitted"]),
        dict(meta["values"]),
        float(meta["rms"]),
        None if meta["rms_default"] is None else float(meta["rms_default"]),
        {k: None if v is None else tuple(v) for k, v in meta["interval"].items()},
        list(meta["flags"]),
        meta["source"],
        int(meta["level"]),
        arrays["u"],
        float(meta["U"]),
        profile=[tuple(p) for p in meta["profile"]],
        seconds=float(meta["seconds"]),
        poisson_2d=meta["poisson_2d"],
        held=dict(meta["held"]),
        points=arrays["points"],
        u_discrete=arrays["u_discrete"],
    )
