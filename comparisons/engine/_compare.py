"""The comparison engine: one scene, its discrete equilibrium and its continua (SPEC 5).

:func:`compare_scene` does, for a scene with a ``[continuum]`` table:

1. **Discrete state.** With no fracture, no pseudo-leader and every leader
   held at the end of its motion, the state compared with a static continuum
   is the equilibrium, obtained directly (:func:`discrete.equilibrium`, one
   sparse solve). Otherwise the scene is stepped as its ``[run]`` table says
   and a :class:`EquilibriumWarning` is issued when the final state is not at
   equilibrium (largest centroid residual above ``1e-6 U``).
2. **Continuum problems** from the same leaders (:mod:`comparisons.engine._mapping`).
3. **FE solutions** per model on a refinement sequence: levels ``L`` and
   ``L + 1`` are solved and ``L`` is raised until the displacement at the
   lattice nodes changes by at most ``tolerance * U`` between them (or the
   fixed ``refine`` level of the scene is used). Reported numbers come from
   the finer level; the error estimate of *every* metric is
   ``|metric(L) - metric(L + 1)|``. Solutions are cached on disk
   (:mod:`comparisons.engine._cache`).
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
nodes).

:func:`write_comparison` writes ``compare.npz`` and ``metrics.json`` (SPEC 3).
"""

from __future__ import annotations

import logging
import time as _time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..provenance import provenance
from . import _metrics as M
from ._cache import FECache, FEValues, solve_key
from ._mapping import ComparisonError, ContinuumSetup, comparison_time, continuum_setup

if TYPE_CHECKING:  # pragma: no cover
    from ..scenes import Scene

__all__ = [
    "RADIUS",
    "MAX_LEVEL",
    "LEVEL_CAP",
    "START_LEVEL",
    "MODELS",
    "EquilibriumWarning",
    "DiscreteState",
    "Comparison",
    "run_discrete",
    "equilibrium_residual",
    "discrete_metrics",
    "solve_model",
    "fe_values",
    "compare_scene",
    "write_comparison",
    "comparison_files",
    "comparison_arrays",
    "flatten",
]

log = logging.getLogger(__name__)

#: Radius (units of ``a``) of the disk around a loaded vertex for the local convexity defect:
#: three lattice steps take in the pulled vertex's neighbours on both adjacent sides, where
#: the paper's Fig. 5 shows the loss of convexity, and stay clear of the opposite corner.
RADIUS = 3.0
#: Coarsest mesh level tried when refining to a tolerance, and the finest allowed.
START_LEVEL = 0
MAX_LEVEL = 6
#: Per-model cap on the mesh level (memory and time): the Argyris system at level 2
#: of a 12 x 12 scene has ~1.3e5 DOFs and a ~1 GB LU factor; level 3 does not fit a
#: small machine.
LEVEL_CAP = {"cauchy": MAX_LEVEL, "homogenized": MAX_LEVEL, "second_gradient": 2}
#: A stepped state is "at equilibrium" when its largest centroid residual is below this times U.
EQUILIBRIUM_RTOL = 1e-6
MODELS = ("cauchy", "second_gradient", "homogenized")


class EquilibriumWarning(UserWarning):
    """The discrete state compared with a static continuum is not at equilibrium."""


# ------------------------------------------------------------------ discrete
@dataclass
class DiscreteState:
    """The discrete configuration a comparison uses.

    Attributes
    ----------
    positions : (*shape, d) float64
        True element positions (length units).
    time : float
        Comparison time ``T`` (steps): the run's final step, or the end of every
        leader motion for a direct equilibrium solve.
    method : str
        ``"direct"`` (sparse equilibrium solve) or ``"step"`` (time stepping).
    residual : float
        Largest ``|centroid(k) - x_k|`` over true non-leader elements (length units).
    result : discrete.Result or None
        The stepping result (``None`` for a direct solve).
    seconds : float
    """

    positions: np.ndarray
    time: float
    method: str
    residual: float
    result: Any = None
    seconds: float = 0.0

    @property
    def intact(self) -> np.ndarray | None:
        return None if self.result is None else self.result.intact


def _direct_possible(model) -> bool:
    if model.fracture_active or model.pseudo_leaders or not model.leaders:
        return False
    if any(g.release is not None for g in model.leaders):
        return False
    return all(np.isfinite(g.motion.end_time) for g in model.leaders)


def _prescribed_flat(model, time: float) -> np.ndarray:
    lat = model.lattice
    idx = [
        lat.flat(k)
        for g in model.leaders
        if g.release is None or g.release >= time
        for k in g.indices
    ]
    return np.asarray(idx, dtype=np.int64)


def equilibrium_residual(
    model, state: np.ndarray, intact: np.ndarray | None = None, *, time: float = np.inf
) -> float:
    """Largest distance of a free true element from the centroid of its neighbours.

    Parameters
    ----------
    model : discrete.Model
    state : (n_padded, d) float64
        Padded positions (fictitious elements included, as ``Result.state``).
    intact : (n_true, n_slots) bool, optional
        Bond table; a broken bond's slot contributes ``x_k + rho_f (q - k)``.
    time : float
        Leaders prescribed at this time are excluded.

    Returns
    -------
    float
        Length units; 0 at an exact fixed point of the time step.
    """
    lat = model.lattice
    x = np.asarray(state, dtype=float)
    k = lat.true_flat
    nb = x[k[:, None] + lat.flat_offsets[None, :]]  # (n_true, nslot, d)
    if intact is not None:
        q_true = lat.padded_is_true[k[:, None] + lat.flat_offsets[None, :]]
        broken = q_true & ~np.asarray(intact, dtype=bool)
        crack = x[k][:, None, :] + model.rho * lat.offsets[None, :, :]
        nb = np.where(broken[..., None], crack, nb)
    r = np.linalg.norm(nb.mean(axis=1) - x[k], axis=1)
    free = ~np.isin(k, _prescribed_flat(model, time))
    return float(r[free].max()) if free.any() else 0.0


def run_discrete(scene: Scene, *, prefer_direct: bool = True, record=None) -> DiscreteState:
    """The discrete state of a scene for comparisons.

    Parameters
    ----------
    scene : Scene
    prefer_direct : bool
        Solve the equilibrium directly when the model allows it (no fracture,
        no pseudo-leader, every leader eventually held). ``False`` follows the
        scene's ``[run]`` table (its ``method = "direct"`` still solves directly).
    record : tuple of str, optional
        Passed to :func:`discrete.simulate`; default the scene's record list.
    """
    import discrete

    model, run = scene.model, scene.run
    t0 = _time.perf_counter()
    direct = _direct_possible(model) and (prefer_direct or run.method == "direct")
    if direct:
        x = discrete.equilibrium(model)
        T = comparison_time(model)
        res = equilibrium_residual(model, _padded_with_leaders(model, x, T), time=T)
        return DiscreteState(x, T, "direct", res, None, _time.perf_counter() - t0)
    rec = tuple(run.record) if record is None else tuple(record)
    result = discrete.simulate(model, **run.simulate_options(record=rec))
    res = equilibrium_residual(model, result.state, result.intact, time=result.t)
    return DiscreteState(
        result.positions, float(result.t), "step", res, result, _time.perf_counter() - t0
    )


def _padded_with_leaders(model, x: np.ndarray, time: float) -> np.ndarray:
    """Padded state with fictitious leaders at their prescribed positions."""
    lat = model.lattice
    state = lat.pad(x)
    x0 = lat.pad(model.x0())
    for g in model.leaders:
        u = np.asarray(g.motion.displacement(np.array(float(time))), dtype=float).reshape(-1)
        for k in g.indices:
            if not lat.is_true(k):
                f = lat.flat(k)
                state[f] = x0[f] + u
    return state


def _check_equilibrium(state: DiscreteState, scale: float, scene_name: str) -> None:
    if state.method == "direct":
        return
    reached = getattr(state.result, "equilibrium_reached", None)
    if state.residual > EQUILIBRIUM_RTOL * scale or reached is False:
        warnings.warn(
            f"{scene_name}: the discrete state at t = {state.time:g} is not at equilibrium "
            f"(largest centroid residual {state.residual:.3g} = {state.residual / scale:.3g} U); "
            "the comparison with a static continuum is not meaningful -- run longer "
            "(until = 'equilibrium')",
            EquilibriumWarning,
            stacklevel=3,
        )


def discrete_metrics(scene: Scene, state: DiscreteState | None = None) -> dict:
    """Deterministic numbers of a discrete run (for scenes without continuum, and the check).

    Returns
    -------
    dict
        ``t``, ``dee`` (final), ``method``, ``residual``; with fracture ``broken``
        and ``split``; when the energy is recorded ``dee_max`` and the
        stretched-exponential fit ``fit_a``, ``fit_b``, ``fit_residual``; in 2D
        the boundary polygon's ``area`` and ``convexity_defect`` (units of
        ``a``); in 1D the chain ``length``.
    """
    import discrete

    model = scene.model
    lat = model.lattice
    if state is None:
        state = run_discrete(scene, prefer_direct=False)
    x = np.asarray(state.positions, dtype=float)
    out: dict[str, Any] = {
        "method": state.method,
        "t": float(state.time),
        "residual": float(state.residual),
        "dee": float(discrete.dee(lat, x, state.intact)),
    }
    r = state.result
    if r is not None and model.fracture_active:
        out["broken"] = int(len(r.broken))
        out["split"] = bool(r.split)
    if r is not None and r.energy is not None and len(r.energy) >= 3:
        e = np.asarray(r.energy, dtype=float)
        out["dee_max"] = float(e.max())
        if e[0] > 0:
            try:
                fit = M.fit_stretched_exponential(np.arange(e.size), e)
                out.update(fit_a=fit.a, fit_b=fit.b, fit_residual=fit.residual)
            except M.MetricError as err:
                log.info("no stretched-exponential fit for %s: %s", scene.name, err)
    if lat.dim == 2 and min(lat.shape) >= 2:
        poly = x.reshape(-1, 2)[M.boundary_loop(lat.shape)]
        out["area"] = M.polygon_area(poly)
        out["convexity_defect"] = M.convexity_defect(poly, unit=lat.spacing)
    elif lat.dim == 1:
        out["length"] = float(x[-1, 0] - x[0, 0])
    return out


# --------------------------------------------------------------------- FE
def solve_model(
    model: str, problem, material, *, level: int, degree: int = 2, force_point: bool = False
):
    """Solve one continuum model at one mesh level; returns a ``continuum`` Solution."""
    if model == "cauchy":
        from continuum.cauchy import solve_cauchy

        # no condition estimate: comparisons need the field, and it costs a third of the solve
        return solve_cauchy(
            problem, material, degree=degree, level=level, force_point=force_point, condition=False
        )
    if model == "homogenized":
        from continuum.homogenized import solve_homogenized

        return solve_homogenized(
            problem, degree=degree, level=level, force_point=force_point, condition=False
        )
    if model == "second_gradient":
        from continuum.gradient import solve_gradient

        return solve_gradient(problem, material, level=level)
    raise ComparisonError(f"continuum model {model!r} unknown; pick one of {list(MODELS)}")


def _mesh_arrays(sol) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mesh vertices (physical), triangles and the displacement at the vertices.

    The vertex values are read from the nodal value DOFs when the element has
    them first (Lagrange, Argyris: ``u^1, u^2``); point evaluation at every
    vertex would cost more than the solve.
    """
    p = np.asarray(sol.mesh.p, dtype=float).T
    origin = np.asarray(getattr(sol, "origin", (0.0, 0.0)), dtype=float)
    pts = origin + getattr(sol, "length_scale", 1.0) * p
    tri = np.asarray(sol.mesh.t, dtype=np.int64).T
    names = list(getattr(sol.basis.elem, "dofnames", []))[:2]
    if names == ["u^1", "u^2"]:
        u = np.asarray(sol.u)[sol.basis.nodal_dofs[:2]].T * getattr(sol, "displacement_scale", 1.0)
    else:  # pragma: no cover - an element without nodal values
        u = sol.evaluate(pts)
    return pts, tri, u


def fe_values(
    model: str,
    setup: ContinuumSetup,
    probes: np.ndarray,
    *,
    level: int,
    degree: int = 2,
    force_point: bool = False,
    cache: FECache | None = None,
) -> FEValues:
    """The FE displacement of ``model`` at ``probes`` on mesh ``level``, cached.

    The cache key is the continuum problem, material, model, degree, level,
    ``force_point``, the probe points and the code version.
    """
    key = solve_key(
        problem=setup.problem,
        material=setup.material,
        model=model,
        degree=int(degree) if model != "second_gradient" else 5,
        level=int(level),
        force_point=bool(force_point),
        probes=np.ascontiguousarray(probes, dtype=float),
    )
    if cache is not None:
        hit = cache.get(key)
        if hit is not None:
            log.debug("FE cache hit %s level %d (%s)", model, level, key[:12])
            return hit
    from continuum.problem import ContinuumError

    t0 = _time.perf_counter()
    try:
        sol = solve_model(
            model,
            setup.problem,
            setup.material,
            level=level,
            degree=degree,
            force_point=force_point,
        )
    except ContinuumError as e:  # an ill-posed continuum problem is the scene's to fix
        raise ComparisonError(f"{model} (mesh level {level}): {e}") from e
    values = sol.evaluate(np.asarray(probes, dtype=float))
    mp, mt, mu = _mesh_arrays(sol)
    timings = dict(getattr(sol, "timings", {}) or {})
    timings["total"] = _time.perf_counter() - t0
    out = FEValues(
        model=model,
        level=int(level),
        values=values,
        ndofs=int(sol.ndofs),
        energy=float(sol.energy),
        timings=timings,
        info=dict(getattr(sol, "info", {}) or {}),
        mesh_points=mp,
        mesh_triangles=mt,
        mesh_u=mu,
    )
    log.info(
        "%s level %d: %d DOFs, %.2f s (%s)",
        model,
        level,
        out.ndofs,
        timings["total"],
        out.info.get("solver", "?"),
    )
    if cache is not None:
        cache.put(key, out)
    return out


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


def _shape_metrics(poly: np.ndarray, centres: dict[str, np.ndarray], geo: _Geometry) -> dict:
    return {
        "area": M.polygon_area(poly) / geo.a**2,
        "convexity_defect": M.convexity_defect(poly, unit=geo.a),
        "convexity_defect_near": {
            name: M.convexity_defect(poly, centre=c, radius=geo.radius, unit=geo.a)
            for name, c in centres.items()
        },
    }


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
    out.update(_shape_metrics(poly, centres, geo))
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


def _levels(
    model: str, setup, probes, spec, tolerance: float | None, cache, max_level: int
) -> tuple[FEValues, FEValues, dict]:
    kw = {"degree": int(getattr(spec, "degree", 2)), "force_point": bool(spec.force_point)}
    U = setup.scale
    refine = getattr(spec, "refine", None)
    if tolerance is None and refine is not None:
        coarse = fe_values(model, setup, probes, level=int(refine), cache=cache, **kw)
        fine = fe_values(model, setup, probes, level=int(refine) + 1, cache=cache, **kw)
        est = float(np.max(np.linalg.norm(fine.values - coarse.values, axis=1))) / U
        return (
            fine,
            coarse,
            {"tolerance": None, "refine": int(refine), "error_estimate": est, "converged": None},
        )
    tol = float(tolerance if tolerance is not None else (spec.tolerance or 1e-3))
    level = START_LEVEL
    coarse = fe_values(model, setup, probes, level=level, cache=cache, **kw)
    while True:
        fine = fe_values(model, setup, probes, level=level + 1, cache=cache, **kw)
        est = float(np.max(np.linalg.norm(fine.values - coarse.values, axis=1))) / U
        if est <= tol or level + 1 >= max_level:
            break
        level += 1
        coarse = fine
    converged = est <= tol
    if not converged:
        warnings.warn(
            f"{model}: FE error estimate {est:.3g} U at level {level + 1} is above the "
            f"tolerance {tol:g} (max level {max_level} reached)",
            UserWarning,
            stacklevel=4,
        )
    return (
        fine,
        coarse,
        {"tolerance": tol, "refine": None, "error_estimate": est, "converged": converged},
    )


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
    names = tuple(models) if models else tuple(spec.models)
    bad = [m for m in names if m not in MODELS]
    if bad:
        raise ComparisonError(f"unknown continuum models {bad}; pick from {list(MODELS)}")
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
    setup = continuum_setup(scene.model, spec, time=state.time if state.method == "step" else None)
    U, a = setup.scale, lat.spacing
    _check_equilibrium(state, U, scene.name)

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
    disc.update(_shape_metrics(disc_poly, centres, geo))
    disc["residual"] = state.residual / U
    disc["dee"] = float(disc["dee"])

    u_models, fe, fe_coarse, per_model = {}, {}, {}, {}
    for name in names:
        t0 = _time.perf_counter()
        cap = min(max_level, LEVEL_CAP.get(name, max_level))
        fine, coarse, info = _levels(name, setup, probes, spec, tolerance, cache, cap)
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


# -------------------------------------------------------------------- output
def comparison_arrays(cmp: Comparison) -> dict[str, np.ndarray]:
    """The arrays of ``compare.npz``: ``points``, ``u_discrete``, ``u_<model>``, plus the
    boundary ``loop`` and each model's FE mesh (``mesh_points_<model>``,
    ``mesh_triangles_<model>``, ``mesh_u_<model>``) for plots."""
    arrays: dict[str, np.ndarray] = {
        "points": cmp.points,
        "u_discrete": cmp.u_discrete,
        "loop": cmp.loop,
    }
    for name, u in cmp.u_models.items():
        arrays[f"u_{name}"] = u
        fe = cmp.fe[name]
        if fe.mesh_points is not None:
            arrays[f"mesh_points_{name}"] = fe.mesh_points
            arrays[f"mesh_triangles_{name}"] = fe.mesh_triangles
            arrays[f"mesh_u_{name}"] = fe.mesh_u
    return arrays


def comparison_files(cmp: Comparison) -> dict:
    """``{"compare.npz": writer, "metrics.json": writer, "fe_<model>.npz": writer, ...}`` for
    :func:`comparisons.io.write_outputs`.

    ``fe_<model>.npz`` holds one model's FE mesh, for ``centroid-fe export``: ``points``
    (nv, 2) vertices, ``triangles`` (nt, 3) vertex indices and ``displacement`` (nv, 2) at
    the vertices (finer mesh level). The JSON is serialised here, so a value JSON cannot hold
    fails before any file is written.
    """
    from ..io import json_writer, npz_writer

    files = {
        "compare.npz": npz_writer(comparison_arrays(cmp)),
        "metrics.json": json_writer({**cmp.metrics, "provenance": cmp.provenance}),
    }
    for name, fe in cmp.fe.items():
        if fe.mesh_points is not None:
            mesh = {"points": fe.mesh_points, "triangles": fe.mesh_triangles}
            files[f"fe_{name}.npz"] = npz_writer({**mesh, "displacement": fe.mesh_u})
    return files


def write_comparison(cmp: Comparison, out_dir: str | Path, extra: dict | None = None) -> list[Path]:
    """Write ``DIR/compare.npz`` and ``DIR/metrics.json`` atomically (all or nothing).

    ``extra`` adds more ``{file name: writer}`` (e.g. figures) to the same all-or-nothing write.
    """
    from ..io import write_outputs

    return write_outputs(out_dir, {**comparison_files(cmp), **(extra or {})})
