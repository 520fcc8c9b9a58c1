"""Triangle meshes of the rectangular domain that conform to every load.

The mesh is the triangulation of a tensor grid (``skfem.MeshTri.init_tensor``:
each grid rectangle split along its ``(1, 1)`` diagonal).  The grid lines of
each axis contain

* the domain ends,
* both sides of every :class:`~continuum.problem.PatchLoad` square, clipped to
  the domain, so a patch is exactly a union of triangles and its closed
  boundary is made of mesh edges,
* the coordinates of every :class:`~continuum.problem.PointLoad`, so each load
  point is a mesh node.

Between two consecutive such lines the spacing is at most ``h0``; with
``grading=True`` it shrinks geometrically (ratio :data:`GROWTH`) towards every
patch side, load point coordinate and domain end, down to
``h0 / 2**GRADING_DEPTH``, because that is where the solution is singular
(corners of the Dirichlet patches, ends of clamped edges, domain corners).
Refinement ``level`` then splits every interval into ``2**level`` equal parts,
so each level halves every mesh size while keeping the grading pattern: the
meshes of a refinement sequence are nested.

Because the grid is symmetric whenever the loads are, and every diagonal has
the direction ``(1, 1)``, the mesh keeps the mirror symmetry about ``y = x``
and the point symmetry about the domain centre of symmetric problems (the
opposed-corner scene of the paper).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .problem import ContinuumError, EdgeLoad, PatchLoad, PointLoad, Problem, Rectangle

if TYPE_CHECKING:  # pragma: no cover - typing only
    import skfem

__all__ = [
    "square_mesh",
    "grid_lines",
    "patch_box",
    "patch_nodes",
    "patch_facets",
    "patch_elements",
    "load_node",
    "SIDES",
    "GROWTH",
    "GRADING_DEPTH",
]

SIDES = ("left", "right", "bottom", "top")
#: ratio between neighbouring interval lengths in a graded layer
GROWTH = 1.6
#: the smallest interval next to a focus line is ``h0 / 2**GRADING_DEPTH``
GRADING_DEPTH = 3
#: number of base intervals across the longer side when ``h0`` is not given
DEFAULT_DIVISIONS = 8


def _tolerance(domain: Rectangle) -> float:
    return 1e-9 * domain.size


def patch_box(
    load: PatchLoad, domain: Rectangle, *, degenerate: bool = False
) -> tuple[float, float, float, float]:
    """The closed square of a patch, extended to the sides it reaches, clipped to the domain.

    Parameters
    ----------
    load : PatchLoad
    domain : Rectangle
    degenerate : bool
        Accept a patch without area (a point or a segment: ``half_width = 0``
        without reach on that axis).  Its sides are then equal numbers.

    Returns
    -------
    (x0, x1, y0, y1) : floats, same length unit as the domain.

    Raises
    ------
    ContinuumError
        (key ``continuum.patch``) if the patch lies outside the domain, or has
        no area and ``degenerate`` is false.
    """
    cx, cy = load.centre
    w = load.half_width
    reach = load.reach
    box = [
        domain.x0 if "left" in reach else max(cx - w, domain.x0),
        domain.x1 if "right" in reach else min(cx + w, domain.x1),
        domain.y0 if "bottom" in reach else max(cy - w, domain.y0),
        domain.y1 if "top" in reach else min(cy + w, domain.y1),
    ]
    tol = _tolerance(domain)
    widths = (box[1] - box[0], box[3] - box[2])
    if min(widths) < -tol or (min(widths) <= tol and w > tol):
        raise ContinuumError(
            f"patch at {load.centre} with half_width {w} does not overlap the domain "
            f"[{domain.x0}, {domain.x1}] x [{domain.y0}, {domain.y1}]; move it inside",
            key="continuum.patch",
        )
    for axis, width in enumerate(widths):
        if width <= tol:  # a point or a segment: both sides on the centre line
            box[2 * axis] = box[2 * axis + 1] = float(load.centre[axis])
    if min(widths) <= tol and not degenerate:
        shape = "a point" if max(widths) <= tol else "a segment"
        raise ContinuumError(
            f"patch at {load.centre} with half_width {w} is {shape}, not an area: a rigid "
            "patch of the Cauchy and homogenized models needs area (a point or line "
            "displacement has no mesh limit); give patch > 0",
            key="continuum.patch",
        )
    return box[0], box[1], box[2], box[3]


def _breaks_and_foci(problem: Problem, axis: int) -> tuple[list[float], list[float]]:
    """Grid lines that must appear on one axis and the lines to grade towards."""
    d = problem.domain
    lo, hi = (d.x0, d.x1) if axis == 0 else (d.y0, d.y1)
    breaks = [lo, hi]
    for load in problem.loads:
        if isinstance(load, PatchLoad):
            box = patch_box(load, d, degenerate=True)
            breaks += [box[2 * axis], box[2 * axis + 1]]
        elif isinstance(load, PointLoad):
            c = float(load.point[axis])
            if not (lo <= c <= hi):
                raise ContinuumError(f"point load at {load.point} lies outside the domain")
            breaks.append(c)
        elif not isinstance(load, EdgeLoad):
            raise ContinuumError(f"unknown load type {type(load).__name__}")
    return breaks, list(breaks)


def _unique(values: list[float], tol: float) -> np.ndarray:
    v = np.sort(np.asarray(values, dtype=float))
    keep = np.concatenate(([True], np.diff(v) > tol))
    return v[keep]


def _ramp(limit: float, h0: float, hmin: float) -> list[float]:
    """Interval lengths growing by GROWTH from ``hmin`` while below ``h0``, total <= limit."""
    sizes: list[float] = []
    s, total = hmin, 0.0
    while s < h0 and total + s <= limit * (1 + 1e-12):
        sizes.append(s)
        total += s
        s *= GROWTH
    return sizes


def _interval(length: float, h0: float, left: bool, right: bool, grading: bool) -> list[float]:
    """Interval lengths covering one gap between break lines."""
    if not grading or not (left or right):
        n = max(1, math.ceil(length / h0 - 1e-9))
        return [length / n] * n
    hmin = h0 / 2**GRADING_DEPTH
    limit = length / 2 if (left and right) else length
    ramp_l = _ramp(limit, h0, hmin) if left else []
    ramp_r = _ramp(limit, h0, hmin) if right else []
    rest = length - sum(ramp_l) - sum(ramp_r)
    biggest = max(ramp_l + ramp_r + [hmin])
    if rest < 0.5 * biggest:
        # no room for a middle part: stretch the ramps over the gap
        sizes = ramp_l + ramp_r[::-1]
        if not sizes:
            return [length]
        scale = length / sum(sizes)
        return [s * scale for s in sizes]
    n = max(1, math.ceil(rest / h0 - 1e-9))
    return ramp_l + [rest / n] * n + ramp_r[::-1]


def grid_lines(
    problem: Problem, *, level: int = 0, h0: float | None = None, grading: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates of the tensor grid lines of :func:`square_mesh`.

    Parameters
    ----------
    problem : Problem
    level : int
        Uniform refinement level, each level halves every interval.
    h0 : float, optional
        Largest interval at level 0 (length unit of the domain); default
        ``domain.size / 8``.
    grading : bool
        Grade geometrically towards patch sides, load points and domain ends.

    Returns
    -------
    x : (nx,) float64, y : (ny,) float64
        Strictly increasing grid coordinates, domain ends included.
    """
    if int(level) != level or level < 0:
        raise ContinuumError(f"level must be an integer >= 0 (got {level!r})")
    d = problem.domain
    if h0 is None:
        h0 = d.size / DEFAULT_DIVISIONS
    if not (h0 > 0 and math.isfinite(h0)):
        raise ContinuumError(f"h0 must be a positive length (got {h0!r})")
    tol = _tolerance(d)
    lines = []
    for axis in (0, 1):
        breaks, foci = _breaks_and_foci(problem, axis)
        knots = _unique(breaks, tol)
        foci_arr = _unique(foci, tol)

        def is_focus(v: float, foci_arr: np.ndarray = foci_arr) -> bool:
            return bool(np.any(np.abs(foci_arr - v) <= tol))

        coords = [knots[0]]
        for a, b in zip(knots[:-1], knots[1:], strict=True):
            sizes = _interval(b - a, h0, is_focus(a), is_focus(b), grading)
            inner = a + np.cumsum(sizes)[:-1]
            coords.extend(inner.tolist())
            coords.append(b)  # exact break value, no accumulated round-off
        base = np.asarray(coords)
        n_sub = 2 ** int(level)
        frac = np.arange(n_sub) / n_sub
        fine = (base[:-1, None] + np.diff(base)[:, None] * frac[None, :]).ravel()
        lines.append(np.concatenate((fine, base[-1:])))
    return lines[0], lines[1]


def square_mesh(
    problem: Problem, *, level: int = 0, h0: float | None = None, grading: bool = True
) -> skfem.MeshTri:
    """Triangulate the problem's rectangle conforming to every load.

    Parameters
    ----------
    problem : Problem
        Domain and loads; patches (clipped to the domain) become unions of
        triangles, point loads become nodes.
    level : int
        Uniform refinement level (each level halves every mesh size).
    h0 : float, optional
        Largest mesh size at level 0; default ``domain.size / 8``.
    grading : bool
        Geometric grading towards patch sides, point loads and domain ends.

    Returns
    -------
    skfem.MeshTri
        With ``mesh.boundaries`` ``"left"``, ``"right"``, ``"bottom"``,
        ``"top"`` (facet indices) and ``mesh.subdomains`` ``"patch<i>"``
        (element indices inside the patch of ``problem.loads[i]``).
    """
    from skfem import MeshTri

    x, y = grid_lines(problem, level=level, h0=h0, grading=grading)
    mesh = MeshTri.init_tensor(x, y)
    d = problem.domain
    tol = _tolerance(d)
    mesh = mesh.with_boundaries(
        {
            "left": lambda p: np.abs(p[0] - d.x0) <= tol,
            "right": lambda p: np.abs(p[0] - d.x1) <= tol,
            "bottom": lambda p: np.abs(p[1] - d.y0) <= tol,
            "top": lambda p: np.abs(p[1] - d.y1) <= tol,
        }
    )
    subdomains = {
        f"patch{i}": patch_elements(mesh, load, d, degenerate=True)
        for i, load in enumerate(problem.loads)
        if isinstance(load, PatchLoad)
    }
    if subdomains:
        mesh = mesh.with_subdomains(subdomains)
    return mesh


def _domain_of(mesh: skfem.MeshTri, domain: Rectangle | None) -> Rectangle:
    """The given domain, or the mesh's bounding box (a square_mesh covers its domain)."""
    if domain is not None:
        return domain
    lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
    return Rectangle(float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def _inside(points: np.ndarray, box: tuple[float, float, float, float], tol: float) -> np.ndarray:
    x0, x1, y0, y1 = box
    return (
        (points[0] >= x0 - tol)
        & (points[0] <= x1 + tol)
        & (points[1] >= y0 - tol)
        & (points[1] <= y1 + tol)
    )


def patch_nodes(
    mesh: skfem.MeshTri, load: PatchLoad, domain: Rectangle | None = None
) -> np.ndarray:
    """Indices of the mesh nodes in the closed (clipped) patch, ``(m,) int``.

    ``domain`` defaults to the mesh's bounding box (used to clip the patch).
    """
    domain = _domain_of(mesh, domain)
    return np.flatnonzero(_inside(mesh.p, patch_box(load, domain), _tolerance(domain)))


def patch_facets(
    mesh: skfem.MeshTri, load: PatchLoad, domain: Rectangle | None = None
) -> np.ndarray:
    """Indices of the mesh edges whose both ends lie in the closed patch, ``(m,) int``."""
    domain = _domain_of(mesh, domain)
    node_in = _inside(mesh.p, patch_box(load, domain), _tolerance(domain))
    return np.flatnonzero(node_in[mesh.facets[0]] & node_in[mesh.facets[1]])


def patch_elements(
    mesh: skfem.MeshTri,
    load: PatchLoad,
    domain: Rectangle | None = None,
    *,
    degenerate: bool = False,
) -> np.ndarray:
    """Indices of the triangles whose three vertices lie in the closed patch, ``(m,) int``.

    ``degenerate=True`` accepts a patch without area (then no triangle is in it).
    """
    domain = _domain_of(mesh, domain)
    box = patch_box(load, domain, degenerate=degenerate)
    node_in = _inside(mesh.p, box, _tolerance(domain))
    return np.flatnonzero(node_in[mesh.t].all(axis=0))


def load_node(mesh: skfem.MeshTri, load: PointLoad, domain: Rectangle | None = None) -> int:
    """Index of the mesh node at a point load (the mesh has one there by construction)."""
    domain = _domain_of(mesh, domain)
    dist = np.hypot(mesh.p[0] - load.point[0], mesh.p[1] - load.point[1])
    k = int(np.argmin(dist))
    if dist[k] > 1e-6 * domain.size:
        raise ContinuumError(
            f"no mesh node at point load {load.point}; build the mesh with square_mesh(problem)"
        )
    return k
