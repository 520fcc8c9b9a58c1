"""Publication figures: deformed lattices, FE overlays, vertex zooms, DEE histories.

Every function takes arrays (or the small dataclasses below) and returns a
:class:`matplotlib.figure.Figure`; none reads a scene file, runs a model or
touches pyplot's global state, so figures can be built in worker code and saved
to PDF (vector) or PNG. Draw and save inside :func:`comparisons.figures._style.figure_style`
for the toolkit's look. Lengths are in lattice units (``a``), times in steps.

Figures of the paper (Della Corte et al. 2017) and the functions drawing them:

=============  ===============================================================
Fig 4          :func:`panels_figure` with discrete and FE :class:`Panel` s
Fig 5          :func:`vertex_zoom_figure` (convex hull + defect annotated)
Fig 6, 7, 9    :func:`panels_figure` (snapshots), :func:`energy_figure`
Fig 8          :func:`panels_figure` with panels holding a lattice *and* a field
Fig 9-12       :func:`energy_figure` with the stretched-exponential fit
Fig 13-18      :func:`snapshots_figure` (broken bonds), :func:`energy_figure`
               with break ``events``
=============  ===============================================================

matplotlib is imported inside the functions: importing this module is cheap and
never happens in a discrete-only run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ._style import COLORS, FIG_SQUARE, FIG_WIDE, MODEL_LABELS, model_color

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "PlotError",
    "FEField",
    "Panel",
    "Series",
    "ZoomPanel",
    "new_figure",
    "grid_shape",
    "grid_triangles",
    "lattice_bonds",
    "grid_boundary_loop",
    "hull_defect",
    "draw_lattice",
    "draw_field",
    "panels_figure",
    "overlay_figure",
    "vertex_zoom_figure",
    "energy_figure",
    "snapshots_figure",
    "lattices_figure",
    "stretched_exponential",
]


class PlotError(ValueError):
    """The data handed to a figure function do not fit together."""


# --------------------------------------------------------------------- data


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
        Positions to mark as leaders (red dots).
    hull : bool
        Draw the convex hull of the deformed lattice boundary (Fig 5).
    reference : (nx, ny, 2) float64, optional
        Reference grid drawn faintly behind.
    """

    title: str = ""
    positions: np.ndarray | None = None
    field: FEField | None = None
    bonds: np.ndarray | None = None
    broken: np.ndarray | None = None
    leaders: np.ndarray | None = None
    hull: bool = False
    reference: np.ndarray | None = None
    color: str = COLORS["discrete"]


@dataclass(frozen=True)
class ZoomPanel:
    """One axes of :func:`vertex_zoom_figure`.

    Parameters
    ----------
    title : str
    loop : (m, 2) float64
        Deformed boundary polygon, vertices in order (closed implicitly).
    vertex : (2,) float64
        Deformed position of the loaded vertex the zoom centres on.
    radius : float
        Only boundary points within this distance of ``vertex`` count for the
        annotated defect; the view is a square of half-width ``1.25 radius``.
    color : str
        Colour of the boundary polygon (its inside is filled faintly).
    defect : float, optional
        The defect to print (e.g. the exact value of
        :func:`comparisons.engine._metrics.convexity_defect`); default: the largest
        vertex distance of :func:`hull_defect`.
    """

    title: str
    loop: np.ndarray
    vertex: np.ndarray
    radius: float = 3.0
    color: str = COLORS["discrete"]
    defect: float | None = None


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


# ---------------------------------------------------------------- geometry


def grid_shape(points: np.ndarray) -> tuple[int, int]:
    """``(nx, ny)`` of lattice nodes given in C order (axis 0 = x index), ``(n, 2)``."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    nx = len(np.unique(np.round(pts[:, 0], 9)))
    ny = len(np.unique(np.round(pts[:, 1], 9)))
    if nx * ny != len(pts):
        raise PlotError(f"{len(pts)} points are not a full {nx} x {ny} grid")
    return nx, ny


def grid_triangles(shape: tuple[int, int]) -> np.ndarray:
    """Two triangles per grid cell of a C-ordered ``(nx, ny)`` grid, ``(2 (nx-1)(ny-1), 3)``."""
    nx, ny = shape
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    k = (i * ny + j).ravel()
    a, b, c, d = k, k + ny, k + ny + 1, k + 1  # (i,j) (i+1,j) (i+1,j+1) (i,j+1)
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int64)


def lattice_bonds(
    shape: tuple[int, ...],
    *,
    diagonals: bool = False,
    intact: np.ndarray | None = None,
    offsets: np.ndarray | None = None,
) -> np.ndarray:
    """Rank pairs of the bonds to draw for a C-ordered lattice.

    Parameters
    ----------
    shape : (nx, ny) or (n,)
    diagonals : bool
        Also the Chebyshev-1 diagonals (the FNI bonds that close the squares).
    intact : (n_true, n_slots) bool, optional
        Bond table (``discrete.Result.intact``); with ``offsets`` it removes
        the broken bonds from the drawing.
    offsets : (n_slots, d) int, optional
        ``Lattice.offsets``, the slot order of ``intact``.

    Returns
    -------
    (m, 2) int64
        Each bond once, ``rank_k < rank_q``.
    """
    shape = tuple(int(n) for n in shape)
    if len(shape) == 1:
        shape = (shape[0], 1)
    nx, ny = shape
    steps = [(1, 0), (0, 1)] + ([(1, 1), (1, -1)] if diagonals else [])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    i, j = i.ravel(), j.ravel()
    pairs = []
    for di, dj in steps:
        qi, qj = i + di, j + dj
        ok = (qi >= 0) & (qi < nx) & (qj >= 0) & (qj < ny)
        pairs.append(np.stack([i[ok] * ny + j[ok], qi[ok] * ny + qj[ok]], axis=1))
    out = np.concatenate(pairs).astype(np.int64)
    if intact is not None:
        if offsets is None:
            raise PlotError("lattice_bonds: `intact` needs the lattice `offsets` (slot order)")
        tab = np.asarray(intact, dtype=bool)
        offs = np.asarray(offsets, dtype=np.int64).reshape(len(offsets), -1)
        if offs.shape[1] == 1:
            offs = np.concatenate([offs, np.zeros_like(offs)], axis=1)
        slot_of = {tuple(o): s for s, o in enumerate(offs.tolist())}
        k, q = out[:, 0], out[:, 1]
        d = np.stack([q // ny - k // ny, q % ny - k % ny], axis=1)
        slots = np.array([slot_of.get(tuple(o), -1) for o in d.tolist()], dtype=np.int64)
        if np.any(slots < 0):
            raise PlotError("lattice_bonds: a drawn bond is outside the interaction range")
        out = out[tab[k, slots]]
    return out


def grid_boundary_loop(shape: tuple[int, int]) -> np.ndarray:
    """C-order ranks of the boundary nodes of an ``(nx, ny)`` grid, counter-clockwise.

    Starts at ``(0, 0)`` and walks bottom, right, top, left; each node once.
    """
    nx, ny = shape
    if nx < 2 or ny < 2:
        return np.arange(nx * ny, dtype=np.int64)
    bottom = [(i, 0) for i in range(nx)]
    right = [(nx - 1, j) for j in range(1, ny)]
    top = [(i, ny - 1) for i in range(nx - 2, -1, -1)]
    left = [(0, j) for j in range(ny - 2, 0, -1)]
    return np.array([i * ny + j for i, j in bottom + right + top + left], dtype=np.int64)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points ``p (m, 2)`` to segments ``a-b (h, 2)``: ``(m, h)``."""
    ab = b - a
    ap = p[:, None, :] - a[None, :, :]
    den = np.maximum((ab**2).sum(-1), 1e-300)
    s = np.clip((ap * ab[None]).sum(-1) / den, 0.0, 1.0)
    return np.linalg.norm(ap - s[..., None] * ab[None], axis=-1)


def hull_defect(
    loop: np.ndarray, *, near: np.ndarray | None = None, radius: float | None = None
) -> tuple[float, int, np.ndarray]:
    """Largest distance of a polygon vertex from the polygon's convex hull.

    Parameters
    ----------
    loop : (m, 2) float64
        Polygon vertices in order.
    near : (2,) float64, optional
        With ``radius``: only vertices within ``radius`` of ``near`` count.

    Returns
    -------
    defect : float
        Distance (units of the coordinates), 0 for a convex polygon.
    index : int
        The vertex attaining it (-1 if none counts).
    foot : (2,) float64
        Its nearest point on the hull boundary.
    """
    from scipy.spatial import ConvexHull

    pts = np.asarray(loop, dtype=float)
    hull = ConvexHull(pts)
    hv = pts[hull.vertices]
    a, b = hv, np.roll(hv, -1, axis=0)
    dist = _segment_distance(pts, a, b)
    d = dist.min(axis=1)
    mask = np.ones(len(pts), dtype=bool)
    if near is not None and radius is not None:
        mask = np.linalg.norm(pts - np.asarray(near, dtype=float), axis=1) <= radius
    if not mask.any():
        return 0.0, -1, np.full(2, np.nan)
    cand = np.flatnonzero(mask)
    i = int(cand[np.argmax(d[cand])])
    e = int(np.argmin(dist[i]))
    ab = b[e] - a[e]
    s = np.clip(np.dot(pts[i] - a[e], ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
    return float(d[i]), i, a[e] + s * ab


def stretched_exponential(t: np.ndarray, a: float, b: float) -> np.ndarray:
    """``exp(a t^b)``, the paper's fit of ``E(t)/E(0)`` (Fig 11)."""
    t = np.asarray(t, dtype=float)
    return np.exp(a * np.power(np.maximum(t, 0.0), b))


# ------------------------------------------------------------------ drawing


def new_figure(size: tuple[float, float] = FIG_WIDE) -> Figure:
    """A pyplot-free figure with an Agg canvas (``savefig`` picks the format)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def _as_grid(positions: np.ndarray) -> np.ndarray:
    x = np.asarray(positions, dtype=float)
    if x.ndim == 2 and x.shape[1] == 1:  # 1D chain drawn on the x axis
        x = np.concatenate([x, np.zeros_like(x)], axis=1)[:, None, :]
    if x.ndim == 2 and x.shape[1] == 2:
        x = x[:, None, :] if len(x) else x
    if x.ndim != 3 or x.shape[-1] != 2:
        raise PlotError(f"positions must be (nx, ny, 2) (got {np.shape(positions)})")
    return x


def draw_lattice(
    ax: Axes,
    positions: np.ndarray,
    *,
    bonds: np.ndarray | None = None,
    broken: np.ndarray | None = None,
    leaders: np.ndarray | None = None,
    color: str = COLORS["discrete"],
    label: str | None = None,
    dot_size: float | None = None,
    bond_width: float = 0.6,
    alpha: float = 1.0,
    halo: bool = False,
) -> None:
    """Dots at the elements and segments along the bonds.

    Parameters
    ----------
    positions : (nx, ny, 2) float64
    bonds, broken : (m, 2) int, optional
        Rank pairs (C order) of intact bonds to draw (default: orthogonal grid)
        and of broken bonds (red).
    leaders : (k, 2) float64, optional
        Positions of leaders, drawn as red dots on top.
    halo : bool
        White rims around the dots, for drawing over a coloured field.
    """
    from matplotlib.collections import LineCollection

    x = _as_grid(positions)
    nx, ny = x.shape[:2]
    flat = x.reshape(-1, 2)
    if bonds is None:
        bonds = lattice_bonds((nx, ny))
    bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    n = nx * ny
    if dot_size is None:
        dot_size = float(np.clip(900.0 / max(n, 1), 1.5, 14.0))
    if len(bonds):
        ax.add_collection(
            LineCollection(
                flat[bonds],
                colors="white" if halo else color,
                linewidths=bond_width,
                alpha=(0.7 if halo else 0.55) * alpha,
            )
        )
    if broken is not None and len(broken):
        br = np.asarray(broken, dtype=np.int64).reshape(-1, 2)
        ax.add_collection(
            LineCollection(flat[br], colors=COLORS["broken"], linewidths=1.4, linestyles=":")
        )
    rim = {"edgecolors": "white", "linewidths": 0.4} if halo else {"linewidths": 0}
    ax.scatter(
        flat[:, 0], flat[:, 1], s=dot_size, c=color, alpha=alpha, label=label, zorder=3, **rim
    )
    if leaders is not None and len(leaders):
        lp = np.asarray(leaders, dtype=float).reshape(-1, 2)
        ax.scatter(lp[:, 0], lp[:, 1], s=dot_size * 2.5, c=COLORS["leader"], lw=0, zorder=4)


def draw_field(
    ax: Axes,
    fe: FEField,
    *,
    vmax: float | None = None,
    cmap: str = "viridis",
    edges: bool = True,
    scale: float = 1.0,
):
    """The FE field on its deformed triangulation, coloured by ``|u|``; returns the mappable."""
    from matplotlib.tri import Triangulation

    fe = fe.coarsened()
    xy = fe.nodes + scale * fe.u
    tri = Triangulation(xy[:, 0], xy[:, 1], fe.triangles)
    mag = fe.magnitude
    vmax = float(mag.max()) if vmax is None else float(vmax)
    m = ax.tripcolor(tri, mag, shading="gouraud", cmap=cmap, vmin=0.0, vmax=max(vmax, 1e-300))
    m.set_rasterized(True)  # a vector PDF of a smooth field is large and slow to display
    if edges and len(fe.triangles) <= 6000:
        ax.triplot(tri, color="white", lw=0.15, alpha=0.5)
    return m


def _finish_axes(ax: Axes, title: str) -> None:
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.04)
    ax.set_title(title)
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")


def _grid_layout(n: int, ncols: int | None) -> tuple[int, int]:
    ncols = ncols or min(n, 2 if n == 4 else 3)
    return int(np.ceil(n / ncols)), ncols


def panels_figure(
    panels: Sequence[Panel],
    *,
    ncols: int | None = None,
    size: tuple[float, float] | None = None,
    colorbar_label: str = "|u| / a",
    suptitle: str | None = None,
) -> Figure:
    """Deformed lattices and/or FE fields side by side (Fig 4, 6, 7, 8, 9).

    All FE fields share one colour scale and one colour bar. A panel with both a
    lattice and a field is an overlay (Fig 8): the field underneath, the lattice's
    dots and bonds on top.
    """
    if not panels:
        raise PlotError("panels_figure needs at least one panel")
    nrows, ncols = _grid_layout(len(panels), ncols)
    if size is None:  # square panels of equal-aspect data: height follows the width
        w = min(2.9, 7.2 / ncols)
        size = (w * ncols + 1.0, min((w + 0.35) * nrows + 0.5, 10.5))
    fig = new_figure(size)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=False, sharey=False)
    fields = [p.field for p in panels if p.field is not None]
    vmax = max((float(f.magnitude.max()) for f in fields), default=None)
    mappable = None
    for ax, p in zip(axes.ravel(), panels, strict=False):
        if p.reference is not None:
            draw_lattice(ax, p.reference, color=COLORS["reference"], alpha=0.35, bond_width=0.4)
        if p.field is not None:
            mappable = draw_field(ax, p.field, vmax=vmax, edges=p.positions is None)
        if p.positions is not None:
            draw_lattice(
                ax,
                p.positions,
                bonds=p.bonds,
                broken=p.broken,
                leaders=p.leaders,
                color=p.color,
                halo=p.field is not None,
            )
            if p.hull:
                _draw_hull(ax, _as_grid(p.positions))
        elif p.field is not None and p.hull:
            _draw_field_outline(ax, p.field)
        _finish_axes(ax, p.title)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    if mappable is not None:
        cb = fig.colorbar(mappable, ax=axes.ravel().tolist(), shrink=0.85, pad=0.02)
        cb.set_label(colorbar_label)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def _draw_hull(ax: Axes, grid: np.ndarray) -> None:
    from scipy.spatial import ConvexHull

    loop = grid.reshape(-1, 2)[grid_boundary_loop(grid.shape[:2])]
    if len(loop) < 3:
        return
    hv = loop[ConvexHull(loop).vertices]
    hv = np.vstack([hv, hv[:1]])
    ax.plot(hv[:, 0], hv[:, 1], "--", color=COLORS["hull"], lw=1.0, label="convex hull")


def _field_outline(fe: FEField) -> np.ndarray:
    """Deformed boundary of a field on a rectangle, ordered by angle about the centre."""
    lo, hi = fe.nodes.min(0), fe.nodes.max(0)
    tol = 1e-9 * max(1.0, float(np.abs(hi - lo).max()))
    on = (np.abs(fe.nodes - lo) < tol).any(1) | (np.abs(fe.nodes - hi) < tol).any(1)
    ref = fe.nodes[on]
    c = (lo + hi) / 2
    order = np.argsort(np.arctan2(ref[:, 1] - c[1], ref[:, 0] - c[0]))
    return (fe.nodes + fe.u)[on][order]


def _draw_field_outline(ax: Axes, fe: FEField) -> None:
    from scipy.spatial import ConvexHull

    loop = _field_outline(fe)
    closed = np.vstack([loop, loop[:1]])
    ax.plot(closed[:, 0], closed[:, 1], color="black", lw=0.8)
    hv = loop[ConvexHull(loop).vertices]
    hv = np.vstack([hv, hv[:1]])
    ax.plot(hv[:, 0], hv[:, 1], "--", color=COLORS["hull"], lw=1.0)


def overlay_figure(
    points: np.ndarray,
    u_discrete: np.ndarray,
    fields: Mapping[str, FEField | np.ndarray],
    *,
    title: str | None = None,
    bonds: np.ndarray | None = None,
) -> Figure:
    """The deformed lattice over each continuum model's deformed mesh (paper Fig 8).

    Parameters
    ----------
    points : (n, 2) float64
        Lattice nodes ``X_k`` in C order.
    u_discrete : (n, 2) float64
        Discrete displacement ``x_k - X_k``.
    fields : mapping model name -> FEField or (n, 2) array
        A bare array is the model's displacement at the lattice nodes, drawn on
        the nodes' structured triangulation (what a cached comparison holds).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    shape = grid_shape(pts)
    x = (pts + np.asarray(u_discrete, dtype=float).reshape(-1, 2)).reshape(*shape, 2)
    panels = []
    for name, fe in fields.items():
        if not isinstance(fe, FEField):
            fe = FEField.from_grid(pts, np.asarray(fe), label=name)
        panels.append(
            Panel(
                title=f"discrete on {MODEL_LABELS.get(name, name)}",
                positions=x,
                field=fe,
                bonds=bonds,
            )
        )
    if not panels:
        panels = [Panel(title="discrete", positions=x, bonds=bonds)]
    return panels_figure(panels, suptitle=title)


def vertex_zoom_figure(
    panels: Sequence[ZoomPanel],
    *,
    ncols: int | None = None,
    suptitle: str | None = None,
) -> Figure:
    """Zoom on a loaded vertex: boundary, convex hull, largest defect annotated (Fig 5)."""
    if not panels:
        raise PlotError("vertex_zoom_figure needs at least one panel")
    nrows, ncols = _grid_layout(len(panels), ncols or min(len(panels), 4))
    size = (min(2.2 * ncols + 0.6, 8.2), 2.5 * nrows + 0.5)
    fig = new_figure(size)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    from scipy.spatial import ConvexHull

    for ax, p in zip(axes.ravel(), panels, strict=False):
        loop = np.asarray(p.loop, dtype=float)
        v = np.asarray(p.vertex, dtype=float)
        ax.fill(loop[:, 0], loop[:, 1], color=p.color, alpha=0.08, lw=0)
        closed = np.vstack([loop, loop[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "-o", color=p.color, lw=1.0, ms=2.5, label="boundary")
        hv = loop[ConvexHull(loop).vertices]
        hv = np.vstack([hv, hv[:1]])
        ax.plot(hv[:, 0], hv[:, 1], "--", color=COLORS["hull"], lw=1.2, label="convex hull")
        d, i, foot = hull_defect(loop, near=v, radius=p.radius)
        ax.plot(*v, "o", color=COLORS["leader"], ms=5, zorder=5)
        if i >= 0 and d > 0:
            ax.plot([loop[i, 0], foot[0]], [loop[i, 1], foot[1]], color=COLORS["defect"], lw=1.6)
        shown = d if p.defect is None else float(p.defect)
        ax.text(
            0.03,
            0.04,
            f"defect {shown:.3g} a",
            transform=ax.transAxes,
            color=COLORS["defect"],
            fontsize=8.5,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5},
        )
        # frame the boundary near the vertex (not the empty space outside the body)
        near = loop[np.linalg.norm(loop - v, axis=1) <= 1.3 * p.radius]
        lo, hi = np.minimum(near.min(0), v), np.maximum(near.max(0), v)
        c, h = (lo + hi) / 2, 0.55 * float(np.max(hi - lo)) + 0.15 * p.radius
        ax.set_xlim(c[0] - h, c[0] + h)
        ax.set_ylim(c[1] - h, c[1] + h)
        ax.set_aspect("equal")
        ax.set_title(p.title)
        ax.set_xlabel("x / a")
        ax.set_ylabel("y / a")
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def energy_figure(
    series: Sequence[Series],
    *,
    log: bool = True,
    normalise: bool = True,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
    xlog: bool = False,
) -> Figure:
    """DEE histories, optionally with the stretched-exponential fit and break events.

    Parameters
    ----------
    series : sequence of Series
    log : bool
        Logarithmic energy axis (non-positive values are left out of the curve).
    normalise : bool
        Plot ``E(t) / E(0)`` (``E(0) = 0`` falls back to the maximum).
    xlog : bool
        Logarithmic time axis (``t = 0`` left out).
    """
    if not series:
        raise PlotError("energy_figure needs at least one series")
    fig = new_figure(size)
    ax = fig.subplots()
    palette = ["#000000", "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00"]
    twin = None
    for n, s in enumerate(series):
        t = np.asarray(s.t, dtype=float)
        e = np.asarray(s.energy, dtype=float)
        if t.shape != e.shape:
            raise PlotError(f"series {s.label!r}: t {t.shape} and energy {e.shape} differ")
        color = s.color or palette[n % len(palette)]
        ref = 1.0
        if normalise:
            ref = e[0] if e.size and e[0] > 0 else (e.max() if e.size and e.max() > 0 else 1.0)
        y = e / ref
        keep = np.ones_like(y, dtype=bool)
        if log:
            keep &= y > 0
        if xlog:
            keep &= t > 0
        ax.plot(t[keep], y[keep], color=color, label=s.label)
        if s.fit is not None:
            a, b = s.fit
            tt = t[t > 0] if xlog else t
            if s.fit_range is not None:
                tt = tt[(tt >= s.fit_range[0]) & (tt <= s.fit_range[1])]
            yf = stretched_exponential(tt, a, b) * (e[0] / ref if normalise else e[0])
            ax.plot(
                tt,
                yf,
                "--",
                color=color if len(series) > 1 else COLORS["fit"],
                lw=1.6,
                alpha=0.75,
                label=f"fit exp({a:.3g} t$^{{{b:.3g}}}$)",
            )
        if s.events is not None and len(s.events):
            ev = np.sort(np.asarray(s.events, dtype=float))
            ev = ev[ev > 0]
            if len(ev):
                yi = np.interp(ev, t, y)
                ax.plot(ev, yi, "|", color=COLORS["event"], ms=9, mew=1.2, label="bond breaks")
                if twin is None:
                    twin = ax.twinx()
                    twin.spines["right"].set_visible(True)
                    twin.set_ylabel("broken bonds (cumulative)")
                cum = np.arange(1, len(ev) + 1)
                twin.step(
                    np.concatenate([ev, [t.max()]]),
                    np.concatenate([cum, [cum[-1]]]),
                    where="post",
                    color=COLORS["event"],
                    lw=0.8,
                    alpha=0.6,
                )
        for name, step in s.markers.items():
            ax.axvline(step, color=COLORS["reference"], lw=0.8, ls=":")
            ax.annotate(
                name,
                (step, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -10),
                textcoords="offset points",
                fontsize=7.5,
                color="#555555",
            )
    if log:
        ax.set_yscale("log")
    if xlog:
        ax.set_xscale("log")
    ax.set_xlabel("time step t")
    ax.set_ylabel("E$^D$(t) / E$^D$(0)" if normalise else "DEE E$^D$")
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return fig


def snapshots_figure(
    trajectory: np.ndarray,
    steps: Sequence[int] | np.ndarray,
    *,
    broken: np.ndarray | None = None,
    broken_step: np.ndarray | None = None,
    leaders: Sequence[np.ndarray | None] | None = None,
    ncols: int | None = None,
    suptitle: str | None = None,
    reference: np.ndarray | None = None,
) -> Figure:
    """Deformed lattice at several times, broken bonds in red (Fig 9 a-d, 13-18).

    Parameters
    ----------
    trajectory : (n_rec, nx, ny, 2) float64
    steps : (n_rec,) int
        Time step of each record.
    broken : (m, 2) int or (m, 2, 2) int, optional
        Broken bonds as C-order rank pairs or as index pairs ``(i, j)``.
    broken_step : (m,) int, optional
        Step each bond broke; a snapshot shows only those broken by its time.
    leaders : per snapshot (k, 2) positions, optional
    """
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim == 3:  # 1D chains: (n_rec, n, 1)
        traj = np.concatenate([traj, np.zeros_like(traj)], axis=-1)[:, :, None, :]
    steps = np.asarray(steps)
    if len(steps) != len(traj):
        raise PlotError(f"{len(traj)} snapshots but {len(steps)} steps")
    nx, ny = traj.shape[1:3]
    br = None
    if broken is not None and len(broken):
        br = np.asarray(broken, dtype=np.int64)
        if br.ndim == 3:  # index pairs (m, 2, 2) -> ranks
            br = br[..., 0] * ny + br[..., 1]
    panels = []
    for n, (x, t) in enumerate(zip(traj, steps, strict=True)):
        shown = None
        if br is not None:
            mask = np.ones(len(br), bool) if broken_step is None else np.asarray(broken_step) <= t
            shown = br[mask]
        lead = None if leaders is None else leaders[n]
        panels.append(
            Panel(
                title=f"t = {int(t)}", positions=x, broken=shown, leaders=lead, reference=reference
            )
        )
    return panels_figure(panels, ncols=ncols, suptitle=suptitle)


def lattices_figure(
    shapes: Mapping[str, np.ndarray],
    *,
    reference: np.ndarray | None = None,
    colors: Mapping[str, str] | None = None,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
) -> Figure:
    """Several deformed lattices of the same body in one axes (Fig 7).

    Parameters
    ----------
    shapes : mapping label -> (nx, ny, 2) float64
    reference : (nx, ny, 2) float64, optional
        Drawn faintly behind.
    """
    if not shapes:
        raise PlotError("lattices_figure needs at least one shape")
    palette = ["#0072B2", "#D55E00", "#009E73", "#CC79A7"]
    fig = new_figure(size)
    ax = fig.subplots()
    if reference is not None:
        draw_lattice(ax, reference, color=COLORS["reference"], alpha=0.35, bond_width=0.4)
    for n, (label, x) in enumerate(shapes.items()):
        color = (colors or {}).get(label, palette[n % len(palette)])
        draw_lattice(ax, x, color=color, label=label, alpha=0.85)
    ax.legend(loc="best", markerscale=2.0)
    _finish_axes(ax, title or "")
    return fig


def model_panel_color(name: str) -> str:
    """Colour of a discrete lattice kind or continuum model in panels."""
    return model_color(name)
