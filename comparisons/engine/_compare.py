"""The comparison engine: one scene, its discrete equilibrium and its continua.

:func:`compare_scene` does, for a scene with a ``[continuum]`` table:

1. **Discrete state** (:mod:`comparisons.engine._discrete`): the direct
   equilibrium when the model allows it, else the scene stepped as its
   ``[run]`` table says, with a warning when that is not at equilibrium.
2. **Continuum problems** from the same leaders (:mod:`comparisons.engine._mapping`).
3. **FE solutions** per model, each looked up in the continuum registry
   (:func:`continuum.get_model`), on a refinement sequence
   (:func:`continuum.refine_pair`): levels ``L`` and ``L + 1`` are solved and
   ``L`` is raised until the displacement at the lattice nodes changes by at
   most ``tolerance * U`` between them (or the fixed ``refine`` level of the
   scene is used), up to the model's finest level. Reported numbers come from
   the finer level; the error estimate of *every* metric is
   ``|metric(L) - metric(L + 1)|``. Solutions are cached on disk
   (:mod:`comparisons.engine._fe`).
4. **Metrics** (:mod:`comparisons.engine._metrics`): ``rms``, ``max`` and the boundary
   Hausdorff distance between discrete and continuum shapes, all divided by
   ``U``; the convexity defect (units of ``a``) of the discrete shape and of
   each model's shape, globally and within ``radius`` (default :data:`RADIUS`
   = 3 a) of each loaded boundary vertex (every true leader on the lattice
   boundary; when more than four are loaded, e.g. a whole pulled edge, only the
   lattice corners among them); polygon areas.

Deformed boundary polygons are images of one reference loop, the lattice's
boundary nodes in counter-clockwise order (:func:`comparisons.engine._metrics.boundary_loop`),
so both sides describe the same material points. ``boundary_refine = n > 1``
additionally samples the FE fields at ``n - 1`` equally spaced reference points
between consecutive boundary nodes (the discrete shape stays the polygon of its
nodes). The files of a comparison are written by :mod:`comparisons.engine._output`.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from continuum import ContinuumError, ModelEntry, get_model, refine_pair

from ..provenance import provenance
from . import _metrics as M
from ._cache import FECache, FEValues
from ._discrete import DiscreteState, check_equilibrium, discrete_metrics, run_discrete
from ._fe import fe_values
from ._local import local_convexity
from ._mapping import ComparisonError, ContinuumSetup, continuum_setup

if TYPE_CHECKING:  # pragma: no cover
    from ..scenes import Scene

__all__ = [
    "RADIUS",
    "MAX_LEVEL",
    "START_LEVEL",
    "Comparison",
    "compare_scene",
    "flatten",
]

#: Radius (units of ``a``) of the disk around a loaded vertex for the local convexity defect:
#: three lattice steps take in the pulled vertex's neighbours on both adjacent sides, where
#: the paper's Fig. 5 shows the loss of convexity, and stay clear of the opposite corner.
RADIUS = 3.0
#: Coarsest mesh level tried when refining to a tolerance, and the finest allowed
#: for a model that names no finest level of its own (its ``max_level`` in the
#: registry: 2 for the Argyris element of the second-gradient model).
START_LEVEL = 0
MAX_LEVEL = 6


# ------------------------------------------------------------------ metrics
@dataclass
class _Geometry:
    """Reference points, loop and the loaded vertices of a comparison."""

    points: np.ndarray  # (n, 2) lattice nodes
    loop: np.ndarray  # (m,) ranks
    boundary_ref: np.ndarray  # (mb, 2) reference boundary samples (nodes + refinements)
    vertices: list[tuple[int, int]]  # loaded boundary vertices
    a: float
    radius: float  # length units


def _loaded_vertices(shape: tuple[int, int], loaded) -> list[tuple[int, int]]:
    """Loaded boundary nodes; only the lattice corners among them when there are many."""
    nx, ny = shape
    on_boundary = [k for k in loaded if k[0] in (0, nx - 1) or k[1] in (0, ny - 1)]
    if len(on_boundary) <= 4:
        return sorted(on_boundary)
    return sorted(k for k in on_boundary if k[0] in (0, nx - 1) and k[1] in (0, ny - 1))


def _boundary_samples(points: np.ndarray, loop: np.ndarray, n: int) -> np.ndarray:
    ref = points[loop]
    if n <= 1:
        return ref
    nxt = np.roll(ref, -1, axis=0)
    t = np.arange(n)[None, :, None] / n
    return (ref[:, None, :] + t * (nxt - ref)[:, None, :]).reshape(-1, 2)


def _vertex_key(k: tuple[int, int]) -> str:
    return f"{k[0]},{k[1]}"


def _shape_metrics(
    poly: np.ndarray, centres: dict[str, np.ndarray], geo: _Geometry, node_poly: np.ndarray
) -> dict:
    """Area, global and near-vertex hull defects of ``poly``; local measures of ``node_poly``.

    ``node_poly`` is the deformed boundary through the lattice's boundary nodes
    only (no finer sampling), so the local measures of every model are taken at
    the very same material points as the lattice's.
    """
    return {
        "area": M.polygon_area(poly) / geo.a**2,
        "convexity_defect": M.convexity_defect(poly, unit=geo.a),
        "convexity_defect_near": {
            name: M.convexity_defect(poly, centre=c, radius=geo.radius, unit=geo.a)
            for name, c in centres.items()
        },
        "local": _local_metrics(node_poly, geo),
    }


def _local_metrics(node_poly: np.ndarray, geo: _Geometry) -> dict:
    """Turning angles and local-hull defect at every loaded lattice corner."""
    ny = int(np.unique(geo.points[:, 1]).size)
    nx = len(geo.points) // ny
    ref = geo.points[geo.loop]
    out = {}
    for k in geo.vertices:
        if k[0] not in (0, nx - 1) or k[1] not in (0, ny - 1):
            continue  # a loaded node mid-edge has no corner to turn
        v = int(np.flatnonzero(geo.loop == k[0] * ny + k[1])[0])
        out[_vertex_key(k)] = local_convexity(node_poly, ref, v, a=geo.a)
    return out


def _model_metrics(
    u_disc: np.ndarray, disc_poly: np.ndarray, values: np.ndarray, geo: _Geometry, U: float
) -> dict:
    n = len(geo.points)
    u_nodes, u_bnd = values[:n], values[n:]
    if len(u_bnd) == 0:
        u_bnd = u_nodes[geo.loop]
    poly = geo.boundary_ref + u_bnd
    ny = int(np.unique(geo.points[:, 1]).size)
    centres = {
        _vertex_key(k): geo.points[k[0] * ny + k[1]] + u_nodes[k[0] * ny + k[1]]
        for k in geo.vertices
    }
    out = {
        "rms": M.rms_error(u_disc, u_nodes, U),
        "max": M.max_error(u_disc, u_nodes, U),
        "hausdorff": M.hausdorff(disc_poly, poly) / U,
    }
    out.update(_shape_metrics(poly, centres, geo, geo.points[geo.loop] + u_nodes[geo.loop]))
    return out


def _difference(fine: Any, coarse: Any) -> Any:
    if isinstance(fine, dict):
        return {k: _difference(v, coarse[k]) for k, v in fine.items()}
    return abs(float(fine) - float(coarse))


def flatten(tree: dict, prefix: str = "") -> dict[str, float]:
    """Nested metric dict -> ``{"a.b.c": value}`` for the numeric leaves (bools as 0/1)."""
    out: dict[str, float] = {}
    for k, v in tree.items():
        name = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flatten(v, name))
        elif isinstance(v, bool | int | float | np.floating | np.integer | np.bool_):
            out[name] = float(v)
    return out


# ------------------------------------------------------------------ engine
@dataclass
class Comparison:
    """A scene's discrete equilibrium next to its continuum counterparts.

    Attributes
    ----------
    scene : str
        Scene name.
    points : (n, 2) float64
        Lattice nodes ``X_k`` in C order (length units).
    u_discrete : (n, 2) float64
        ``x_k - X_k``.
    u_models : dict of str -> (n, 2) float64
        Each model's displacement at the nodes (finer level of the pair).
    metrics : dict
        ``{"scene", "time", "U", "a", "radius", "loaded_vertices", "discrete": {...},
        "models": {name: {"rms", "max", "hausdorff", "area", "convexity_defect",
        "convexity_defect_near": {"i,j": ...}, "error": {same keys}, "fe": {...}}}}``;
        lengths in units of ``a``, shape errors in units of ``U``.
    fe : dict of str -> FEValues
        Finer-level FE values per model (mesh arrays included, for plots).
    fe_coarse : dict of str -> FEValues
        The level below, from which the error estimates come.
    discrete : DiscreteState
    setup : ContinuumSetup
    loop : (m,) int64
        Boundary loop (ranks into ``points``).
    provenance : dict
        :func:`comparisons.provenance.provenance` of the scene, stamped into ``metrics.json``.
    """

    scene: str
    points: np.ndarray
    u_discrete: np.ndarray
    u_models: dict[str, np.ndarray]
    metrics: dict
    fe: dict[str, FEValues]
    fe_coarse: dict[str, FEValues]
    discrete: DiscreteState
    setup: ContinuumSetup
    loop: np.ndarray
    timings: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        """One line: scene, U, and each model's rms / U (no arrays)."""
        m = self.metrics
        rms = ", ".join(f"{k}={v['rms']:.4g}" for k, v in m.get("models", {}).items())
        return (
            f"Comparison(scene={self.scene!r}, nodes={len(self.points)}, "
            f"U={m.get('U', float('nan')):.4g}, discrete={self.discrete.method!r}, "
            f"rms/U: {rms or 'no models'})"
        )

    def flat_metrics(self) -> dict[str, float]:
        """Every metric as ``{"discrete.convexity_defect": v, "cauchy.rms": v, ...}``."""
        m = self.metrics
        out = {f"discrete.{k}": v for k, v in flatten(m["discrete"]).items()}
        for name, mm in m["models"].items():
            vals = {k: v for k, v in mm.items() if k not in ("error", "fe")}
            out.update({f"{name}.{k}": v for k, v in flatten(vals).items()})
        return out

    def flat_errors(self) -> dict[str, float]:
        """FE error estimate of every model metric, keyed as :meth:`flat_metrics`."""
        out = {}
        for name, mm in self.metrics["models"].items():
            out.update({f"{name}.{k}": v for k, v in flatten(mm["error"]).items()})
        return out


def _plan(spec, tolerance: float | None) -> dict[str, Any]:
    """The refinement asked for: a tolerance (the argument's, else the scene's) or a level."""
    if tolerance is None and spec.refine is not None:
        return {"level": spec.refine}
    return {"tolerance": tolerance if tolerance is not None else spec.tolerance}


def _entries(names: tuple[str, ...], source: str) -> dict[str, ModelEntry]:
    try:
        return {name: get_model(name) for name in names}
    except ContinuumError as e:
        raise ComparisonError.from_continuum(e, file=source) from None


def compare_scene(
    scene: Scene,
    *,
    models: tuple[str, ...] | list[str] | None = None,
    tolerance: float | None = None,
    cache: FECache | bool | None = True,
    radius: float = RADIUS,
    boundary_refine: int = 1,
    max_level: int = MAX_LEVEL,
) -> Comparison:
    """Compare a scene's discrete equilibrium with its continuum models.

    Parameters
    ----------
    scene : Scene
        Must have a ``[continuum]`` table (2D lattice).
    models : sequence of str, optional
        Subset/override of the scene's models.
    tolerance : float, optional
        Target FE error relative to ``U`` (overrides the scene's tolerance and
        its ``refine`` level).
    cache : FECache, bool or None
        ``True``: the default cache directory; ``False``/``None``: no caching.
    radius : float
        Radius around each loaded vertex for the local convexity defect, units of ``a``.
    boundary_refine : int
        FE boundary samples per boundary segment (1 = the lattice nodes only).
    max_level : int
        Finest mesh level the refinement may reach.

    Returns
    -------
    Comparison
    """
    spec = scene.continuum
    if spec is None:
        raise ComparisonError(
            f"{scene.name}: the scene has no [continuum] table; add one (models = [...]) to compare"
        )
    source = str(scene.source) if scene.source is not None else scene.name
    names = tuple(models) if models else tuple(spec.models)
    entries = _entries(names, source)
    if cache is True:
        cache = FECache()
    elif cache is False:
        cache = None
    lat = scene.model.lattice
    if lat.dim != 2 or min(lat.shape) < 2:
        raise ComparisonError(f"{scene.name}: continuum comparisons need a 2D lattice >= 2 x 2")
    timings: dict[str, float] = {}

    state = run_discrete(scene)
    timings["discrete"] = state.seconds
    T = state.time if state.method == "step" else None
    try:
        setup = continuum_setup(scene.model, spec, time=T, source=scene.source or scene.name)
    except ContinuumError as e:
        raise ComparisonError.from_continuum(e, "continuum problem", file=source) from e
    U, a = setup.scale, lat.spacing
    check_equilibrium(state, U, scene.name)

    points = lat.reference().reshape(-1, 2)
    u_disc = np.asarray(state.positions, dtype=float).reshape(-1, 2) - points
    loop = M.boundary_loop(lat.shape)
    geo = _Geometry(
        points=points,
        loop=loop,
        boundary_ref=_boundary_samples(points, loop, int(boundary_refine)),
        vertices=_loaded_vertices(lat.shape, setup.loaded),
        a=a,
        radius=float(radius) * a,
    )
    probes = points if boundary_refine <= 1 else np.vstack([points, geo.boundary_ref])
    disc_poly = points[loop] + u_disc[loop]
    ny = lat.shape[1]
    centres = {
        _vertex_key(k): points[k[0] * ny + k[1]] + u_disc[k[0] * ny + k[1]] for k in geo.vertices
    }
    disc = discrete_metrics(scene, state)
    disc.update(_shape_metrics(disc_poly, centres, geo, disc_poly))
    disc["residual"] = state.residual / U
    disc["dee"] = float(disc["dee"])

    kw = {"degree": spec.degree, "force_point": spec.force_point}
    plan = _plan(spec, tolerance)
    u_models, fe, fe_coarse, per_model = {}, {}, {}, {}
    for name, entry in entries.items():
        t0 = _time.perf_counter()
        try:
            out = refine_pair(
                lambda L, name=name: fe_values(
                    name, setup, probes, level=L, cache=cache, source=source, **kw
                ),
                values=lambda fv: fv.values,
                scale=setup.scale,
                min_level=START_LEVEL,
                max_level=min(max_level, entry.max_level or MAX_LEVEL),
                size=lambda L, entry=entry: entry.size(setup.problem, L, **kw),
                label=name,
                **plan,
            )
        except ContinuumError as e:
            raise ComparisonError.from_continuum(e, name, file=source) from e
        fine, coarse = out.fine, out.coarse
        info = {
            "tolerance": out.tolerance,
            "refine": out.refine,
            "error_estimate": out.error_estimate,
            "converged": out.converged,
        }
        m_fine = _model_metrics(u_disc, disc_poly, fine.values, geo, U)
        m_coarse = _model_metrics(u_disc, disc_poly, coarse.values, geo, U)
        m_fine["error"] = _difference(m_fine, m_coarse)
        m_fine["fe"] = {
            "level": fine.level,
            "ndofs": fine.ndofs,
            "energy": fine.energy,
            **info,
            "cached": bool(fine.cached and coarse.cached),
            "solver": str(fine.info.get("solver", "")),
            "seconds": _time.perf_counter() - t0,
        }
        u_models[name] = fine.values[: len(points)]
        fe[name], fe_coarse[name] = fine, coarse
        per_model[name] = m_fine
        timings[name] = m_fine["fe"]["seconds"]

    metrics = {
        "scene": scene.name,
        "time": setup.time,
        "U": U,
        "a": a,
        "radius": float(radius),
        "boundary_refine": int(boundary_refine),
        "loaded_vertices": [list(k) for k in geo.vertices],
        "discrete": disc,
        "models": per_model,
    }
    return Comparison(
        scene=scene.name,
        points=points,
        u_discrete=u_disc,
        u_models=u_models,
        metrics=metrics,
        fe=fe,
        fe_coarse=fe_coarse,
        discrete=state,
        setup=setup,
        loop=loop,
        timings=timings,
        provenance=provenance(scene.raw),
    )
