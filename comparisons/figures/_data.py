"""What the figure functions draw: FE fields, lattice panels, zoom panels, energy series.

Small frozen dataclasses of arrays (lengths in lattice units ``a``, times in
steps); they check their shapes when made, so a figure function never fails
half-way through drawing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._grid import PlotError, grid_shape, grid_triangles
from ._style import COLORS

__all__ = ["FEField", "Panel", "ZoomPanel", "Series"]


@dataclass(frozen=True)
class FEField:
    """A displacement field on a triangulation of the reference domain.

    Parameters
    ----------
    nodes : (N, 2) float64
        Reference coordinates of the triangulation vertices, units of ``a``.
    triangles : (M, 3) int
        Vertex indices of each triangle.
    u : (N, 2) float64
        Displacement at each vertex, units of ``a``.
    label : str
        Model name (``cauchy``, ``second_gradient``, ``homogenized``, ...).
    """

    nodes: np.ndarray
    triangles: np.ndarray
    u: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        tri = np.asarray(self.triangles, dtype=np.int64)
        u = np.asarray(self.u, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 2:
            raise PlotError(f"FEField nodes must be (N, 2) (got {nodes.shape})")
        if tri.ndim != 2 or tri.shape[1] != 3:
            raise PlotError(f"FEField triangles must be (M, 3) (got {tri.shape})")
        if u.shape != nodes.shape:
            raise PlotError(f"FEField u must have the nodes' shape {nodes.shape} (got {u.shape})")
        if tri.size and (tri.min() < 0 or tri.max() >= len(nodes)):
            raise PlotError("FEField triangles refer to nodes that do not exist")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "triangles", tri)
        object.__setattr__(self, "u", u)

    @property
    def magnitude(self) -> np.ndarray:
        """``|u|`` at the vertices, ``(N,)``."""
        return np.hypot(self.u[:, 0], self.u[:, 1])

    @classmethod
    def from_solution(cls, solution: Any, *, label: str = "", refine: int = 1) -> FEField:
        """Sample an FE solution on its own mesh (refined ``refine`` times for display).

        ``solution`` needs ``mesh`` (a scikit-fem ``MeshTri``: ``p (2, N)``,
        ``t (3, M)``) and ``evaluate(points (n, 2)) -> (n, 2)``. Refining shows the
        curvature of P2 / Argyris fields inside the elements.
        """
        mesh = solution.mesh
        if refine > 0:
            mesh = mesh.refined(refine)
        nodes = np.asarray(mesh.p, dtype=float).T
        return cls(nodes, np.asarray(mesh.t).T, np.asarray(solution.evaluate(nodes)), label)

    def coarsened(self, max_triangles: int = 8000) -> FEField:
        """The field linearly interpolated onto a structured grid of the bounding box.

        For display only: a rasterised Gouraud plot of 10^5 triangles takes
        seconds per page and shows nothing a few thousand do not. Returns
        ``self`` when it is already small. Assumes a rectangular domain (the
        grid must not leave the mesh).
        """
        if len(self.triangles) <= max_triangles:
            return self
        from matplotlib.tri import LinearTriInterpolator, Triangulation

        lo, hi = self.nodes.min(0), self.nodes.max(0)
        ext = hi - lo
        n = np.sqrt(max_triangles / 2 * ext / ext[::-1])
        nx, ny = (max(int(v), 2) + 1 for v in n)
        gx, gy = np.meshgrid(
            np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny), indexing="ij"
        )
        tri = Triangulation(self.nodes[:, 0], self.nodes[:, 1], self.triangles)
        u = np.stack(
            [
                np.ma.filled(LinearTriInterpolator(tri, self.u[:, c])(gx, gy), np.nan)
                for c in (0, 1)
            ],
            axis=-1,
        ).reshape(-1, 2)
        pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
        if np.isnan(u).any():  # a grid point outside the mesh: keep the exact field
            return self
        return FEField(pts, grid_triangles((nx, ny)), u, self.label)

    @classmethod
    def from_grid(cls, points: np.ndarray, u: np.ndarray, *, label: str = "") -> FEField:
        """A field known only at the lattice nodes, on their structured triangulation.

        Parameters
        ----------
        points : (nx * ny, 2) float64
            Lattice nodes ``X_k`` in C order (axis 0 = x index).
        u : (nx * ny, 2) float64
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        shape = grid_shape(pts)
        return cls(pts, grid_triangles(shape), np.asarray(u, dtype=float).reshape(-1, 2), label)


@dataclass(frozen=True)
class Panel:
    """One axes of :func:`panels_figure`: a deformed lattice, an FE field, or both.

    Parameters
    ----------
    title : str
    positions : (nx, ny, 2) float64, optional
        Deformed positions of the true elements (dots + bonds).
    field : FEField, optional
        Drawn deformed and coloured by ``|u|`` under the lattice.
    bonds : (m, 2) int, optional
        C-order rank pairs of the bonds to draw; default: the orthogonal grid.
    broken : (b, 2) int, optional
        Rank pairs of broken bonds, drawn in red between the current positions.
    leaders : (k, 2) float64, optional
        Positions of the leaders whose motion is prescribed (red dots).
    free_leaders : (k, 2) float64, optional
        Positions of leaders that move freely at this time (a released leader,
        a pseudo-leader): red rings.
    hull : bool
        Draw the boundary polygon (``outline``, else the lattice's boundary),
        its convex hull and its largest convexity defect, annotated (Fig 4, 5).
    outline : (m, 2) float64, optional
        The boundary polygon for ``hull`` (e.g. the images of the lattice's
        boundary nodes under an FE displacement).
    reference : (nx, ny, 2) float64, optional
        Reference grid drawn faintly behind.
    shade : bool
        Colour the lattice's dots by ``|positions - reference|`` on the
        figure's shared colour scale, like the FE fields (needs ``reference``).
    unit : float
        Lattice step ``a``: the printed defect is in units of it.
    """

    title: str = ""
    positions: np.ndarray | None = None
    field: FEField | None = None
    bonds: np.ndarray | None = None
    broken: np.ndarray | None = None
    leaders: np.ndarray | None = None
    free_leaders: np.ndarray | None = None
    hull: bool = False
    outline: np.ndarray | None = None
    reference: np.ndarray | None = None
    shade: bool = False
    color: str = COLORS["discrete"]
    unit: float = 1.0

    def __post_init__(self) -> None:
        if self.shade and (self.positions is None or self.reference is None):
            raise PlotError(f"panel {self.title!r}: shade needs positions and a reference")
        if self.hull and self.outline is None and self.positions is None:
            raise PlotError(f"panel {self.title!r}: a hull needs positions or an outline")

    @property
    def displacement(self) -> np.ndarray | None:
        """``|positions - reference|`` per element (flat, C order) when shaded, else None."""
        if not self.shade:
            return None
        d = np.asarray(self.positions, dtype=float) - np.asarray(self.reference, dtype=float)
        return np.linalg.norm(d.reshape(-1, 2), axis=1)


@dataclass(frozen=True)
class ZoomPanel:
    """One boundary of :func:`vertex_zoom_figure` / :func:`vertex_overlay_figure`.

    Parameters
    ----------
    title : str
    loop : (m, 2) float64
        Deformed boundary polygon, vertices in order (closed implicitly).
    vertex : (2,) float64
        Deformed position of the loaded vertex the zoom centres on.
    radius : float
        Only boundary points within this distance of ``vertex`` count for the
        defect (:func:`comparisons.engine.convexity_defect` with this centre and
        radius); the view covers the boundary within ``1.3 radius``.
    color : str
        Colour of the boundary polygon (its inside is filled faintly).
    unit : float
        Lattice step ``a``: the defect is printed in units of it.
    index : int, optional
        Position of the vertex in ``loop``. When given, the zoom draws the local
        convexity measures instead of the hull defect within ``radius``: the
        boundary nodes 1-3 on each side of the vertex (marked), the convex hull
        of the vertex and those nodes, that local-hull defect, and the smallest
        turning angle (:func:`comparisons.engine.local_convexity`).
    reference : (m, 2) float64, optional
        The loop in the reference configuration (names the edges ``x`` / ``y``
        in the local measures; default: ``loop``).
    """

    title: str
    loop: np.ndarray
    vertex: np.ndarray
    radius: float = 3.0
    color: str = COLORS["discrete"]
    unit: float = 1.0
    index: int | None = None
    reference: np.ndarray | None = None

    def __post_init__(self) -> None:
        m = len(np.asarray(self.loop))
        if self.index is not None and not 0 <= self.index < m:
            raise PlotError(f"zoom {self.title!r}: vertex index {self.index} not in a loop of {m}")
        if self.reference is not None and np.shape(self.reference) != np.shape(self.loop):
            raise PlotError(f"zoom {self.title!r}: the reference loop must match the loop")


@dataclass(frozen=True)
class Series:
    """One energy history of :func:`energy_figure`.

    Parameters
    ----------
    label : str
    t : (n,) float64
        Time steps.
    energy : (n,) float64
        DEE at those steps.
    fit : (a, b), optional
        Stretched exponential ``E(t)/E(0) = exp(a t^b)`` drawn dashed.
    events : (k,) int, optional
        Steps at which a bond broke (one entry per bond); marked on the curve,
        and their cumulative count drawn on a second axis.
    markers : mapping label -> step, optional
        Vertical lines (e.g. ``{"release": 150}``).
    color : str, optional
    fit_range : (t0, t1), optional
        Times the fit was made on; the fit curve is drawn there only.
    """

    label: str
    t: np.ndarray
    energy: np.ndarray
    fit: tuple[float, float] | None = None
    events: np.ndarray | None = None
    markers: Mapping[str, float] = field(default_factory=dict)
    color: str | None = None
    fit_range: tuple[float, float] | None = None
