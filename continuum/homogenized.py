"""The homogenized limit of the centroid lattice.

Each displacement component is harmonic, ``W = 1/2 E |grad u|^2`` (two
decoupled Laplace problems), with the problem's loads as Dirichlet data and a
free (homogeneous Neumann) boundary elsewhere.  The lattice equilibrium puts
every element at the centroid of its neighbours, a discrete Laplacian per
coordinate, whose continuum limit this is.

Of the :class:`~continuum.problem.Material` only ``young`` (``E``, the
stiffness unit, default 1) enters: it scales the energy and the stiffness, so
the displacement under prescribed displacements does not depend on it.  The
model has no Poisson effect and no internal length: ``poisson``, ``plane``,
``length`` and ``mindlin`` are ignored.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ._assemble import body_force_vector, build_basis, component_constants, laplace_matrix
from .budget import Estimate, check_budget, lagrange_estimate
from .linalg import solve_dirichlet
from .loads import dirichlet, require_patch_areas
from .mesh import square_mesh
from .problem import ContinuumError, Material, Problem
from .registry import register_model
from .solution import Solution

__all__ = ["solve_homogenized"]


def solve_homogenized(
    problem: Problem,
    material: Material | None = None,
    *,
    degree: int = 2,
    level: int = 2,
    mesh=None,
    solver: str = "auto",
    force_point: bool = False,
    body_force: Callable[[np.ndarray], np.ndarray] | None = None,
    condition: bool = True,
) -> Solution:
    """Solve ``-E Laplace u = f`` per component with the problem's Dirichlet loads.

    Parameters
    ----------
    problem : Problem
    material : Material, optional
        Only ``young`` (``E``) is used, see the module notes; default ``Material()``
        (``E = 1``).
    degree : {1, 2}
        Lagrange degree.
    level : int
        Refinement level of :func:`continuum.mesh.square_mesh` (ignored with ``mesh``).
    mesh : skfem.MeshTri, optional
    solver : {"auto", "direct", "amg"}
    force_point : bool
        Accept point loads (mesh-dependent, warned).
    body_force : callable, optional
        ``f(x) -> (2, ...)`` source per unit area (manufactured solutions).
    condition : bool
        Estimate the condition number.

    Returns
    -------
    Solution
        ``model="homogenized"``; ``energy = 1/2 E int |grad u|^2``.
    """
    if degree not in (1, 2):
        raise ContinuumError(f"degree must be 1 or 2 (got {degree!r})", key="continuum.degree")
    require_patch_areas(problem)
    if mesh is None:  # refuse a level beyond memory before anything is allocated
        check_budget(
            lagrange_estimate(problem, level, degree=degree), what=f"homogenized at level {level}"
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
    young = 1.0 if material is None else float(material.young)
    K = young * laplace_matrix(basis)  # exact for E = 1: the same numbers as a bare Laplacian
    f = np.zeros(basis.N) if body_force is None else body_force_vector(basis, body_force)
    D, x = dirichlet(basis, problem, model="homogenized", force_point=force_point)
    timings["assembly"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    u, info = solve_dirichlet(
        K, f, D, x, solver=solver, near_nullspace=component_constants(basis), condition=condition
    )
    timings["solve"] = time.perf_counter() - t0 - info.get("condition_seconds", 0.0)
    info["degree"] = degree
    return Solution(
        model="homogenized",
        mesh=mesh,
        basis=basis,
        u=u,
        ndofs=int(basis.N),
        energy=0.5 * float(u @ (K @ u)),
        timings=timings,
        level=level,
        info=info,
    )


def _size(problem: Problem, level: int, *, degree: int = 2, **_: object) -> Estimate:
    return lagrange_estimate(problem, level, degree=degree)


register_model(
    "homogenized",
    solve_homogenized,
    options=("young", "degree"),
    loads=("patch", "edge"),
    keywords=("degree", "solver", "force_point", "body_force", "condition"),
    estimate=_size,
    summary="homogenized lattice limit: each component harmonic, P1/P2 Lagrange",
)
