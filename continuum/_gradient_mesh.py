"""Meshes and bases of the strain-gradient solver: the unit map, local refinement.

The Argyris basis of scikit-fem is built from monomials, so the solver works on
the domain mapped to unit size around the origin (:func:`mapped_mesh`), and
refines the tensor mesh towards the points where the solution is singular
(:func:`singular_points`, :func:`refine_towards`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from .mesh import patch_box
from .problem import EdgeLoad, PatchLoad, PointLoad, Problem

__all__ = ["mapped_mesh", "new_basis", "singular_points", "refine_towards"]


def mapped_mesh(mesh: Any, centre: np.ndarray, scale: float) -> Any:
    """The mesh mapped to ``(x - centre) / scale`` with column-sorted ``t``.

    scikit-fem orients each Argyris edge normal from the element's vertex
    order; with sorted ``t`` (as ``MeshTri`` makes it) both triangles of an
    edge agree, so the normal-derivative DOF is conforming.
    """
    p = (mesh.p - centre[:, None]) / scale
    t = mesh.t
    if not np.all(np.diff(t, axis=0) > 0):
        t = np.sort(t, axis=0)
    return replace(mesh, doflocs=p, t=t)


def new_basis(mesh: Any, intorder: int, local: bool = True) -> Any:
    """A vector Argyris basis on ``mesh`` with a *new* element instance."""
    from skfem import Basis, ElementVector

    from ._argyris import MeshBoundArgyris

    return Basis(mesh, ElementVector(MeshBoundArgyris(local=local)), intorder=intorder)


def singular_points(problem: Problem) -> np.ndarray:
    """Points where the solution is singular: ends of every prescribed boundary part.

    Corners of each (clipped) patch that are not domain corners (there the
    rigid patch meets free material at a corner or on a straight edge), the
    two ends of each loaded side, and the point loads.

    Returns
    -------
    (m, 2) float64
        Physical coordinates (duplicates removed).
    """
    d = problem.domain
    corners = {(d.x0, d.y0), (d.x1, d.y0), (d.x0, d.y1), (d.x1, d.y1)}
    pts: list[tuple[float, float]] = []
    for load in problem.loads:
        if isinstance(load, PatchLoad):
            x0, x1, y0, y1 = patch_box(load, d, degenerate=True)
            pts += [q for q in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)) if q not in corners]
        elif isinstance(load, EdgeLoad):
            side = {
                "left": ((d.x0, d.y0), (d.x0, d.y1)),
                "right": ((d.x1, d.y0), (d.x1, d.y1)),
                "bottom": ((d.x0, d.y0), (d.x1, d.y0)),
                "top": ((d.x0, d.y1), (d.x1, d.y1)),
            }[load.side]
            pts += list(side)
        elif isinstance(load, PointLoad):
            pts.append(tuple(float(v) for v in load.point))
    return np.unique(np.array(pts, dtype=float).reshape(-1, 2), axis=0)


def refine_towards(mesh: Any, points: np.ndarray, depth: int, radius: float = 1.5) -> Any:
    """Refine ``depth`` times the triangles within ``radius`` diameters of ``points``.

    Each pass bisects (red-green-blue, :meth:`skfem.MeshTri.refined`) every
    triangle whose centroid lies closer than ``radius`` times its longest
    edge to one of the points, so the mesh size shrinks geometrically (ratio
    1/2) towards them.  Edges are split, never moved: patch sides and load
    points stay conforming.  Named boundaries and subdomains are dropped (the
    solver finds sides and patches by coordinates).

    Parameters
    ----------
    mesh : skfem.MeshTri
    points : (m, 2) float64
    depth : int
    radius : float

    Returns
    -------
    skfem.MeshTri
    """
    if depth <= 0 or len(points) == 0:
        return mesh
    mesh = replace(mesh, _boundaries=None, _subdomains=None)
    pts = np.asarray(points, dtype=float)
    for _ in range(int(depth)):
        c = mesh.p[:, mesh.t]
        h = np.sqrt(((c - np.roll(c, 1, axis=1)) ** 2).sum(axis=0)).max(axis=0)
        cen = c.mean(axis=1)
        dist = np.hypot(cen[0][:, None] - pts[:, 0], cen[1][:, None] - pts[:, 1]).min(axis=1)
        marked = np.flatnonzero(dist < radius * h)
        if len(marked) == 0:
            break
        mesh = mesh.refined(marked)
    return mesh
