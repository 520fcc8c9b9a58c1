"""Prescribed displacements on Lagrange vector bases (loads and supports).

* :class:`~continuum.problem.PatchLoad`: a rigid translation on the closed
  patch (clipped to the domain): every DOF of every node, edge and triangle in
  it (for P2 the edge DOFs too).  A patch without area (a point or a segment)
  is refused (:func:`require_patch_areas`): like a point load, it has no mesh
  limit in second-order elasticity;
* :class:`~continuum.problem.EdgeLoad`: the displacement on every DOF of that
  side (``clamped`` only matters for the gradient model);
* :class:`~continuum.problem.PointLoad`: refused for the Cauchy and
  homogenized models, whose point displacement has no mesh limit (the
  capacity of a point is zero in 2D for a second-order operator), unless
  ``force_point=True``; then the value is prescribed at the node with a warning.

Lagrange DOFs are point values, so a constant translation is prescribed by
giving every constrained DOF of component ``c`` the value ``displacement[c]``.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from .mesh import load_node, patch_box, patch_elements, patch_facets, patch_nodes
from .problem import ContinuumError, EdgeLoad, PatchLoad, PointLoad, Problem

if TYPE_CHECKING:  # pragma: no cover
    import skfem

__all__ = ["dof_components", "load_dofs", "dirichlet", "require_patch_areas"]


def require_patch_areas(problem: Problem) -> None:
    """Refuse patches that degenerate to a point or a segment (key ``continuum.patch``).

    Called by the Lagrange solvers before any mesh is built.
    """
    for load in problem.loads:
        if isinstance(load, PatchLoad):
            patch_box(load, problem.domain)


def dof_components(basis: skfem.CellBasis) -> np.ndarray:
    """Component (0 = x, 1 = y) of every DOF of a 2-component vector basis, ``(N,) int``."""
    comp = np.full(basis.N, -1, dtype=np.int64)
    parts = basis.split_indices()
    if len(parts) != 2:
        raise ContinuumError(f"expected a 2-component vector basis, got {len(parts)} components")
    for c, idx in enumerate(parts):
        comp[idx] = c
    return comp


def _dofs_of(basis: skfem.CellBasis, nodes=None, facets=None, elements=None) -> np.ndarray:
    parts = []
    if nodes is not None and basis.nodal_dofs.size:
        parts.append(basis.nodal_dofs[:, nodes].ravel())
    if facets is not None and basis.facet_dofs.size:
        parts.append(basis.facet_dofs[:, facets].ravel())
    if elements is not None and basis.interior_dofs.size:
        parts.append(basis.interior_dofs[:, elements].ravel())
    if not parts:
        return np.zeros(0, dtype=np.int64)
    return np.unique(np.concatenate(parts)).astype(np.int64)


def load_dofs(
    basis: skfem.CellBasis, load: PatchLoad | EdgeLoad | PointLoad, problem: Problem
) -> np.ndarray:
    """Every DOF a load constrains (both components), sorted ``(m,) int``."""
    mesh = basis.mesh
    d = problem.domain
    if isinstance(load, PatchLoad):
        return _dofs_of(
            basis,
            nodes=patch_nodes(mesh, load, d),
            facets=patch_facets(mesh, load, d),
            elements=patch_elements(mesh, load, d),
        )
    if isinstance(load, EdgeLoad):
        if mesh.boundaries is None or load.side not in mesh.boundaries:
            raise ContinuumError(
                f"mesh has no boundary named {load.side!r}; build it with square_mesh(problem)"
            )
        facets = mesh.boundaries[load.side]
        nodes = np.unique(mesh.facets[:, facets])
        return _dofs_of(basis, nodes=nodes, facets=facets)
    if isinstance(load, PointLoad):
        return _dofs_of(basis, nodes=np.array([load_node(mesh, load, d)]))
    raise ContinuumError(f"unknown load type {type(load).__name__}")


def dirichlet(
    basis: skfem.CellBasis, problem: Problem, *, model: str, force_point: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Constrained DOFs and the prescribed DOF vector for a Lagrange vector basis.

    Parameters
    ----------
    basis : skfem.CellBasis
        ``ElementVector`` of a Lagrange element on a mesh from
        :func:`continuum.mesh.square_mesh`.
    problem : Problem
    model : str
        Name used in messages (``"cauchy"``, ``"homogenized"``).
    force_point : bool
        Accept point loads (prescribed at the node, with a warning).

    Returns
    -------
    D : (m,) int
        Sorted constrained DOF indices.
    x : (N,) float64
        Prescribed values on ``D`` (displacement units), zero elsewhere.

    Raises
    ------
    ContinuumError
        For a point load without ``force_point``, or two loads prescribing
        different displacements on a shared DOF (touching patches / edges).
    """
    comp = dof_components(basis)
    x = np.zeros(basis.N)
    owner = np.full(basis.N, -1, dtype=np.int64)
    for i, load in enumerate(problem.loads):
        if isinstance(load, PointLoad):
            if not force_point:
                raise ContinuumError(
                    f"loads[{i}]: a point displacement in the {model} model has no mesh limit "
                    "(it vanishes as the mesh is refined); use a PatchLoad, or pass "
                    "force_point=True to prescribe it at the node anyway"
                )
            warnings.warn(
                f"loads[{i}]: point displacement prescribed at one node of the {model} model; "
                "the result depends on the mesh and has no limit under refinement",
                stacklevel=3,
            )
        dofs = load_dofs(basis, load, problem)
        if dofs.size == 0:
            raise ContinuumError(f"loads[{i}] ({type(load).__name__}) constrains no DOF")
        values = np.asarray(load.displacement, dtype=float)[comp[dofs]]
        shared = dofs[owner[dofs] >= 0]
        if shared.size:
            clash = np.abs(x[shared] - np.asarray(load.displacement, float)[comp[shared]])
            if np.any(clash > 1e-12 * max(problem.scale, 1e-300)):
                j = int(owner[shared[np.argmax(clash)]])
                raise ContinuumError(
                    f"loads[{j}] and loads[{i}] touch and prescribe different displacements "
                    "on shared points (a displacement jump); shrink the patch half-width"
                )
        x[dofs] = values
        owner[dofs] = i
    D = np.flatnonzero(owner >= 0)
    return D, x
