"""The continuum side of a comparison: one model solved at one mesh level, cached.

Models are looked up by name in the continuum registry
(:func:`continuum.get_model`), so a model a user registered is compared like
the built-in ones. :func:`solve_model` solves one; :func:`fe_values` reduces its
solution to plain arrays (:class:`~comparisons.engine.FEValues`: the
displacement at the probe points, the mesh with its vertex displacement, DOFs,
energy, timings) and keeps it in the FE cache, keyed by the problem, material,
model, the solver keywords it takes (degree, ``force_point``), level, probe
points and ``continuum`` code version. A model whose solver lives outside
``continuum`` is keyed by its solver's source text too, and is not cached when
that source cannot be read.
"""

from __future__ import annotations

import hashlib
import inspect
import logging
import time as _time

import numpy as np

from continuum import ContinuumError, ModelEntry, get_model

from ._cache import FECache, FEValues, solve_key
from ._mapping import ComparisonError, ContinuumSetup

__all__ = ["solve_model", "fe_values"]

log = logging.getLogger(__name__)


def solve_model(
    model: str, problem, material, *, level: int, degree: int = 2, force_point: bool = False
):
    """Solve one registered continuum model at one mesh level; returns a ``continuum`` Solution.

    Keywords the model does not take (``degree`` for the Argyris element) are
    left out by the registry. No condition estimate: a comparison needs the
    field, and the estimate costs about a third of the solve.
    """
    return get_model(model).solve(
        problem, material, level=level, degree=degree, force_point=force_point, condition=False
    )


def _solver_code(entry: ModelEntry) -> str | None:
    """What identifies a model's code beyond the ``continuum`` version every key holds.

    ``""`` for a solver of the ``continuum`` package, the hash of its module
    name and source text for any other, ``None`` when the source cannot be read.
    """
    module = inspect.getmodule(entry.solver)
    name = module.__name__ if module is not None else ""
    if name == "continuum" or name.startswith("continuum."):
        return ""
    try:
        source = inspect.getsource(entry.solver)
    except (OSError, TypeError):
        return None
    return hashlib.sha256(f"{name}\0{source}".encode()).hexdigest()


def _mesh_arrays(sol) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mesh vertices (physical), triangles and the displacement at the vertices.

    The vertex values are read from the nodal value DOFs when the element has
    them first (Lagrange, Argyris: ``u^1, u^2``); point evaluation at every
    vertex would cost more than the solve.
    """
    p = np.asarray(sol.mesh.p, dtype=float).T
    pts = np.asarray(sol.origin, dtype=float) + sol.length_scale * p
    tri = np.asarray(sol.mesh.t, dtype=np.int64).T
    names = list(getattr(sol.basis.elem, "dofnames", []))[:2]
    if names == ["u^1", "u^2"]:
        u = np.asarray(sol.u)[sol.basis.nodal_dofs[:2]].T * sol.displacement_scale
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
    source: str | None = None,
) -> FEValues:
    """The FE displacement of ``model`` at ``probes`` on mesh ``level``, cached.

    The cache key is the continuum problem, material, model, the keywords of
    ``degree`` and ``force_point`` the model takes, level, the probe points and
    the code version. ``source`` names the scene file in error messages: an
    ill-posed problem raises :class:`ComparisonError` keyed by the setting to
    change (``continuum.patch``, ``continuum.refine``, ...).
    """
    try:
        entry = get_model(model)
    except ContinuumError as e:
        raise ComparisonError.from_continuum(e, "continuum model", file=source) from None
    passed = {"degree": int(degree), "force_point": bool(force_point)}
    code = _solver_code(entry)
    if code is None:
        cache = None  # nothing to tell two versions of the solver apart
    parts = {k: v for k, v in passed.items() if k in entry.keywords}
    if code:
        parts["solver_code"] = code
    key = solve_key(
        problem=setup.problem,
        material=setup.material,
        model=model,
        level=int(level),
        probes=np.ascontiguousarray(probes, dtype=float),
        **parts,
    )
    if cache is not None:
        hit = cache.get(key, n_values=len(probes))
        if hit is not None:
            log.debug("FE cache hit %s level %d (%s)", model, level, key[:12])
            return hit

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
        what = f"{model} at mesh level {level}"
        raise ComparisonError.from_continuum(e, what, file=source) from e
    values = sol.evaluate(np.asarray(probes, dtype=float))
    mp, mt, mu = _mesh_arrays(sol)
    timings = dict(sol.timings)
    timings["total"] = _time.perf_counter() - t0
    out = FEValues(
        model=model,
        level=int(level),
        values=values,
        ndofs=int(sol.ndofs),
        energy=float(sol.energy),
        timings=timings,
        info=dict(sol.info),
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
