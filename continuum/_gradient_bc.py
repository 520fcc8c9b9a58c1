"""Prescribed displacements on the DOFs of the vector Argyris basis.

Per node the scalar DOFs are ``u, u_x, u_y, u_xx, u_xy, u_yy``, per edge the
normal derivative, each per component:

* :class:`~continuum.problem.PatchLoad` (rigid translation): every DOF of every
  node and edge in the closed patch; values = the translation, derivatives = 0.
  A patch that degenerates to a segment or a point fixes the DOFs on it (a
  clamped line or point, well posed for the fourth-order operator);
* :class:`~continuum.problem.EdgeLoad` with ``clamped=True`` (``u = g``,
  ``du/dn = 0``): value, tangential derivative, normal derivative, mixed
  derivative, second tangential derivative and the edge normal derivatives;
  the second normal derivative stays free;
* :class:`~continuum.problem.EdgeLoad` with ``clamped=False`` (``u = g`` only):
  value, tangential and second tangential derivative;
* :class:`~continuum.problem.PointLoad`: the two value DOFs at that node (a
  point value is well posed for the fourth-order operator in 2D).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .mesh import patch_box
from .problem import ContinuumError, EdgeLoad, PatchLoad, PointLoad, Problem

__all__ = ["gradient_dirichlet"]

# scalar Argyris nodal DOF order of scikit-fem: u, u_x, u_y, u_xx, u_xy, u_yy
_U, _UX, _UY, _UXX, _UXY, _UYY = range(6)
# DOFs that a side condition fixes; "normal" is the axis normal to the side
_SIDE_AXIS = {"left": 0, "right": 0, "bottom": 1, "top": 1}
_VALUE_FIXES = {0: (_U, _UY, _UYY), 1: (_U, _UX, _UXX)}  # u = g along the side
_CLAMP_FIXES = {0: (_UX, _UXY), 1: (_UY, _UXY)}  # du/dn = 0 along the side


def _side_nodes_facets(mesh: Any, side: str, tol: float) -> tuple[np.ndarray, np.ndarray]:
    x0, y0 = mesh.p.min(axis=1)
    x1, y1 = mesh.p.max(axis=1)
    axis = _SIDE_AXIS[side]
    where = {"left": x0, "right": x1, "bottom": y0, "top": y1}[side]
    on = np.abs(mesh.p[axis] - where) <= tol
    facets = np.flatnonzero(on[mesh.facets[0]] & on[mesh.facets[1]])
    return np.flatnonzero(on), facets


def _box_nodes_facets(
    mesh: Any, box: tuple[float, float, float, float], tol: float
) -> tuple[np.ndarray, np.ndarray]:
    x0, x1, y0, y1 = box
    p = mesh.p
    inside = (p[0] >= x0 - tol) & (p[0] <= x1 + tol) & (p[1] >= y0 - tol) & (p[1] <= y1 + tol)
    facets = np.flatnonzero(inside[mesh.facets[0]] & inside[mesh.facets[1]])
    return np.flatnonzero(inside), facets


class _Constraints:
    """Collects prescribed DOF values and rejects contradictory ones."""

    def __init__(self, n: int) -> None:
        self.value = np.full(n, np.nan)
        self.owner = np.full(n, -1)

    def fix(self, dofs: np.ndarray, values: float | np.ndarray, who: int) -> None:
        dofs = np.asarray(dofs, dtype=np.int64).ravel()
        values = np.broadcast_to(np.asarray(values, dtype=float), dofs.shape)
        old = self.value[dofs]
        clash = ~np.isnan(old) & (np.abs(old - values) > 1e-12 * (1 + np.abs(values)))
        if np.any(clash):
            other = int(self.owner[dofs[np.argmax(clash)]])
            raise ContinuumError(
                f"loads {other} and {who} prescribe different values on the same DOFs "
                "(overlapping patches / edges with different displacements); separate them"
            )
        self.value[dofs] = values
        self.owner[dofs] = who

    @property
    def dofs(self) -> np.ndarray:
        return np.flatnonzero(~np.isnan(self.value))


def gradient_dirichlet(
    basis: Any, problem: Problem, centre: np.ndarray, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """Prescribed DOFs and their values in mapped units."""
    mesh = basis.mesh
    nodal, facet = basis.nodal_dofs, basis.facet_dofs  # (12, nv), (2, nf)
    tol = 1e-9
    cons = _Constraints(basis.N)
    d = problem.domain
    for who, load in enumerate(problem.loads):
        g = np.asarray(load.displacement, dtype=float) / scale
        if isinstance(load, PatchLoad):
            box = patch_box(load, d, degenerate=True)
            mbox = (
                (box[0] - centre[0]) / scale,
                (box[1] - centre[0]) / scale,
                (box[2] - centre[1]) / scale,
                (box[3] - centre[1]) / scale,
            )
            nodes, facets = _box_nodes_facets(mesh, mbox, tol)
            has_area = box[1] > box[0] and box[3] > box[2]
            if len(nodes) == 0 or (has_area and len(facets) == 0):
                raise ContinuumError(
                    f"patch {who} at {load.centre} contains no mesh edge; build the mesh "
                    "with continuum.mesh.square_mesh(problem) so it conforms to the patch"
                )
            for c in range(2):
                cons.fix(nodal[2 * _U + c, nodes], g[c], who)
                for k in range(1, 6):
                    cons.fix(nodal[2 * k + c, nodes], 0.0, who)
                cons.fix(facet[c, facets], 0.0, who)
        elif isinstance(load, EdgeLoad):
            nodes, facets = _side_nodes_facets(mesh, load.side, tol)
            axis = _SIDE_AXIS[load.side]
            fixed = _VALUE_FIXES[axis] + (_CLAMP_FIXES[axis] if load.clamped else ())
            for c in range(2):
                for k in fixed:
                    cons.fix(nodal[2 * k + c, nodes], g[c] if k == _U else 0.0, who)
                if load.clamped:
                    cons.fix(facet[c, facets], 0.0, who)
        elif isinstance(load, PointLoad):
            q = (np.asarray(load.point, dtype=float) - centre) / scale
            dist = np.hypot(mesh.p[0] - q[0], mesh.p[1] - q[1])
            node = int(np.argmin(dist))
            if dist[node] > 1e-6:
                raise ContinuumError(
                    f"point load {who} at {load.point} is not a mesh node; build the mesh "
                    "with continuum.mesh.square_mesh(problem)"
                )
            for c in range(2):
                cons.fix(nodal[2 * _U + c, [node]], g[c], who)
        else:
            raise ContinuumError(f"unknown load type {type(load).__name__}")
    dofs = cons.dofs
    return dofs, cons.value[dofs]
