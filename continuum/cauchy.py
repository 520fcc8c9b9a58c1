"""Cauchy linear elasticity on the rectangle, P1 / P2 Lagrange triangles.

Energy density ``W = 1/2 lam (tr e)^2 + mu e:e`` with ``e = sym grad u`` and
``(lam, mu) = Material.lame()``: the plane-strain pair, or the plane-stress pair
``lam* = 2 lam mu / (lam + 2 mu) = E nu / (1 - nu^2)``.  scikit-fem's own
``plane_stress`` helper is not used (its meaning changed in 12.0.2).

Boundary conditions: the problem's loads (rigid patches, edges) as Dirichlet
data, every other boundary part traction free.  An optional body force serves
the manufactured-solution tests.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ._assemble import (
    body_force_vector,
    build_basis,
    elasticity_matrix,
    rigid_modes,
)
from .budget import Estimate, check_budget, lagrange_estimate
from .linalg import solve_dirichlet
from .loads import dirichlet, require_patch_areas
from .mesh import square_mesh
from .problem import ContinuumError, Material, Problem
from .registry import register_model
from .solution import Solution

__all__ = ["solve_cauchy"]


def solve_cauchy(
    problem: Problem,
    material: Material,
    *,
    degree: int = 2,
    level: int = 2,
    mesh=None,
    solver: str = "auto",
    force_point: bool = False,
    body_force: Callable[[np.ndarray], np.ndarray] | None = None,
    condition: bool = True,
) -> Solution:
    """Solve the Cauchy elasticity problem.

    Parameters
    ----------
    problem : Problem
        Domain and prescribed displacements.
    material : Material
        ``young`` (stress unit), ``poisson``, ``plane``.
    degree : {1, 2}
        Lagrange degree.
    level : int
        Refinement level of :func:`continuum.mesh.square_mesh` (ignored when
        ``mesh`` is given).
    mesh : skfem.MeshTri, optional
        A mesh from :func:`~continuum.mesh.square_mesh` (named boundaries).
    solver : {"auto", "direct", "amg"}
        See :mod:`continuum.linalg`.
    force_point : bool
        Accept point loads (mesh-dependent result, warned).
    body_force : callable, optional
        ``f(x) -> (2, ...)`` with ``x`` of shape ``(2, ...)``: force per unit area.
    condition : bool
        Estimate the condition number of the reduced system.

    Returns
    -------
    Solution
        ``model="cauchy"``; ``energy = 1/2 u.K u`` (energy per unit thickness).
    """
    if degree not in (1, 2):
        raise ContinuumError(f"degree must be 1 or 2 (got {degree!r})", key="continuum.degree")
    require_patch_areas(problem)
    lam, mu = material.lame()
    if mesh is None:  # refuse a level beyond memory before anything is allocated
        check_budget(
            lagrange_estimate(problem, level, degree=degree), what=f"cauchy at level {level}"
        )
    timings = {}
    t0 = time.perf_counter()
    if mesh is None:
        mesh = square_mesh(problem, level=level)
    else:
        level = -1
    timings["mesh"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    basis = build_basis(mesh, degree)
    timings["basis"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    K = elasticity_matrix(basis, lam, mu)
    f = np.zeros(basis.N) if body_force is None else body_force_vector(basis, body_force)
    D, x = dirichlet(basis, problem, model="cauchy", force_point=force_point)
    timings["assembly"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    u, info = solve_dirichlet(
        K, f, D, x, solver=solver, near_nullspace=rigid_modes(basis), condition=condition
    )
    timings["solve"] = time.perf_counter() - t0 - info.get("condition_seconds", 0.0)
    energy = 0.5 * float(u @ (K @ u))
    info.update({"degree": degree, "lame": (lam, mu), "plane": material.plane})
    return Solution(
        model="cauchy",
        mesh=mesh,
        basis=basis,
        u=u,
        ndofs=int(basis.N),
        energy=energy,
        timings=timings,
        level=level,
        info=info,
    )


def _size(problem: Problem, level: int, *, degree: int = 2, **_: object) -> Estimate:
    return lagrange_estimate(problem, level, degree=degree)


register_model(
    "cauchy",
    solve_cauchy,
    options=("young", "poisson", "plane", "degree"),
    loads=("patch", "edge"),
    keywords=("degree", "solver", "force_point", "body_force", "condition"),
    estimate=_size,
    summary="Cauchy linear elasticity, P1/P2 Lagrange triangles",
)
