"""Grid helpers shared by the figures: the figure canvas, lattice grids and their bonds.

Lattice positions are ``(nx, ny, 2)`` arrays, or flat ``(nx * ny, 2)`` arrays in
C order (axis 0 = x index, rank ``i * ny + j``). Boundary polygons come from the
comparison engine (:func:`comparisons.engine.boundary_loop`), so a figure and a
metric always walk the same boundary.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import numpy as np

from ..engine import boundary_loop
from ._style import FIG_WIDE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "PlotError",
    "new_figure",
    "grid_shape",
    "grid_triangles",
    "lattice_bonds",
    "as_grid",
    "boundary_polygon",
    "finish_axes",
    "grid_layout",
]


class PlotError(ValueError):
    """The data handed to a figure function do not fit together."""


def new_figure(size: tuple[float, float] = FIG_WIDE) -> Figure:
    """A pyplot-free figure with an Agg canvas (``savefig`` picks the format).

    The layout is constrained whatever the matplotlib settings, so titles, labels
    and legends make room for each other also when a figure is drawn outside
    :func:`comparisons.figures.figure_style`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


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


def as_grid(positions: np.ndarray) -> np.ndarray:
    """Positions as an ``(nx, ny, 2)`` grid; a chain ``(n, 1)`` or ``(n, 2)`` -> ``(n, 1, 2)``."""
    x = np.asarray(positions, dtype=float)
    if x.ndim == 2 and x.shape[1] == 1:  # 1D chain drawn on the x axis
        x = np.concatenate([x, np.zeros_like(x)], axis=1)[:, None, :]
    if x.ndim == 2 and x.shape[1] == 2:
        x = x[:, None, :] if len(x) else x
    if x.ndim != 3 or x.shape[-1] != 2:
        raise PlotError(f"positions must be (nx, ny, 2) (got {np.shape(positions)})")
    return x


def boundary_polygon(positions: np.ndarray) -> np.ndarray:
    """The deformed boundary polygon ``(m, 2)`` of a 2D lattice state ``(nx, ny, 2)``.

    The images of the engine's boundary loop, the polygon every shape metric is
    computed on.
    """
    x = as_grid(positions)
    return x.reshape(-1, 2)[boundary_loop(x.shape[:2])]


#: Average advance of a title character, in points per point of font size.
_TITLE_ADVANCE = 0.62


def finish_axes(ax: Axes, title: str, *, width: float | None = None) -> None:
    """Equal aspect, a small margin, axis labels, the title wrapped to ``width`` inches."""
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.04)
    if width is not None and title:
        size = float(ax.title.get_fontsize())
        chars = max(int(width * 72 / (_TITLE_ADVANCE * size)), 8)
        title = "\n".join(textwrap.fill(line, chars) for line in title.split("\n"))
    ax.set_title(title)
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")


def grid_layout(n: int, ncols: int | None) -> tuple[int, int]:
    """``(rows, columns)`` of ``n`` panels: 2 x 2 for four, else rows of three."""
    ncols = ncols or min(n, 2 if n == 4 else 3)
    return int(np.ceil(n / ncols)), ncols
