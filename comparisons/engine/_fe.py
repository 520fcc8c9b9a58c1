"""The continuum side of a comparison: one model solved at one mesh level, cached.

:func:`solve_model` calls the solver of a model by name; :func:`fe_values`
reduces its solution to plain arrays (:class:`~comparisons.engine.FEValues`:
the displacement at the probe points, the mesh with its vertex displacement,
DOFs, energy, timings) and keeps it in the FE cache, keyed by the problem,
material, model, degree, level, probe points and ``continuum`` code version.
"""

from __future__ import annotations

import logging
import time as _time

import numpy as np

from ._cache import FECache, FEValues, solve_key
from ._mapping import ComparisonError, ContinuumSetup

__all__ = ["MODELS", "solve_model", "fe_values"]

log = logging.getLogger(__name__)

#: The continuum models a scene may name.
MODELS = ("cauchy", "second_gradient", "homogenized")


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
        hit = cache.get(key, n_values=len(probes))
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
