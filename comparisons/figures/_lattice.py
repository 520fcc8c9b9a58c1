"""Deformed lattices in an axes: dots, bonds, broken bonds, leaders (Fig 4, 6, 7, 9).

:func:`draw_lattice` draws one lattice state; :func:`lattices_figure` draws
several states of one body in one axes (Fig 7). Leaders are drawn by
:func:`draw_leaders` in every lattice figure, with the artist id
:data:`LEADER_GID` so that a test (or a reader of the SVG) can find them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ._grid import PlotError, as_grid, finish_axes, lattice_bonds, new_figure
from ._style import COLORS, FIELD_CMAP, FIG_SQUARE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["LEADER_GID", "draw_lattice", "draw_leaders", "lattices_figure"]

#: Artist id (``get_gid()``) of the leader markers.
LEADER_GID = "leaders"


def _dot_size(n: int) -> float:
    return float(np.clip(900.0 / max(n, 1), 1.5, 14.0))


def draw_leaders(
    ax: Axes,
    leaders: np.ndarray | None = None,
    free: np.ndarray | None = None,
    *,
    size: float = 8.0,
    label: bool = False,
) -> None:
    """Leaders as red dots; leaders moving freely (released, pseudo-leaders) as red rings.

    Parameters
    ----------
    leaders, free : (k, 2) float64, optional
        Current positions.
    size : float
        Marker area (points^2) of the lattice's dots; leaders are drawn larger.
    label : bool
        Give the markers legend labels (``leader``, ``free leader``).
    """
    if leaders is not None and len(leaders):
        lp = np.asarray(leaders, dtype=float).reshape(-1, 2)
        ax.scatter(
            lp[:, 0],
            lp[:, 1],
            s=max(size * 2.5, 12.0),
            c=COLORS["leader"],
            lw=0,
            zorder=4,
            gid=LEADER_GID,
            label="leader" if label else None,
        )
    if free is not None and len(free):
        fp = np.asarray(free, dtype=float).reshape(-1, 2)
        ax.scatter(
            fp[:, 0],
            fp[:, 1],
            s=max(size * 5.0, 24.0),
            facecolors="none",
            edgecolors=COLORS["leader"],
            linewidths=1.2,
            zorder=4,
            gid=LEADER_GID,
            label="free leader" if label else None,
        )


def draw_lattice(
    ax: Axes,
    positions: np.ndarray,
    *,
    bonds: np.ndarray | None = None,
    broken: np.ndarray | None = None,
    leaders: np.ndarray | None = None,
    free_leaders: np.ndarray | None = None,
    color: str = COLORS["discrete"],
    label: str | None = None,
    dot_size: float | None = None,
    bond_width: float = 0.6,
    alpha: float = 1.0,
    halo: bool = False,
    values: np.ndarray | None = None,
    vmax: float | None = None,
    cmap: str = FIELD_CMAP,
) -> Any:
    """Dots at the elements and segments along the bonds.

    Parameters
    ----------
    positions : (nx, ny, 2) float64
    bonds, broken : (m, 2) int, optional
        Rank pairs (C order) of intact bonds to draw (default: orthogonal grid)
        and of broken bonds (red).
    leaders, free_leaders : (k, 2) float64, optional
        Positions of prescribed leaders (red dots) and of freely moving ones
        (red rings), drawn on top.
    halo : bool
        White rims around the dots, for drawing over a coloured field.
    values : (nx * ny,) float64, optional
        Colour the dots by these values (``|u|``) with ``cmap`` on ``[0, vmax]``,
        the colour scale of the FE fields; the bonds are then drawn grey.

    Returns
    -------
    The dots' mappable when ``values`` are given, else None.
    """
    from matplotlib.collections import LineCollection

    x = as_grid(positions)
    nx, ny = x.shape[:2]
    flat = x.reshape(-1, 2)
    if bonds is None:
        bonds = lattice_bonds((nx, ny))
    bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    if dot_size is None:
        dot_size = _dot_size(nx * ny)
    shaded = values is not None
    if len(bonds):
        bond_color = "white" if halo else (COLORS["reference"] if shaded else color)
        ax.add_collection(
            LineCollection(
                flat[bonds],
                colors=bond_color,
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
    mappable = None
    if shaded:
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape != (nx * ny,):
            raise PlotError(f"values must have one entry per element ({nx * ny}, got {v.shape})")
        top = float(v.max()) if vmax is None else float(vmax)
        mappable = ax.scatter(
            flat[:, 0],
            flat[:, 1],
            s=dot_size * 1.6,
            c=v,
            cmap=cmap,
            vmin=0.0,
            vmax=max(top, 1e-300),
            alpha=alpha,
            label=label,
            zorder=3,
            **rim,
        )
    else:
        ax.scatter(
            flat[:, 0], flat[:, 1], s=dot_size, c=color, alpha=alpha, label=label, zorder=3, **rim
        )
    draw_leaders(ax, leaders, free_leaders, size=dot_size)
    return mappable


def lattices_figure(
    shapes: Mapping[str, np.ndarray],
    *,
    reference: np.ndarray | None = None,
    colors: Mapping[str, str] | None = None,
    leaders: Mapping[str, np.ndarray] | None = None,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
) -> Figure:
    """Several deformed lattices of the same body in one axes (Fig 7).

    Parameters
    ----------
    shapes : mapping label -> (nx, ny, 2) float64
    reference : (nx, ny, 2) float64, optional
        Drawn faintly behind.
    leaders : mapping label -> (k, 2) float64, optional
        Leader positions of each shape (red dots).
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
        lead = (leaders or {}).get(label)
        draw_lattice(ax, x, color=color, label=label, alpha=0.85, leaders=lead)
    handles, labels = ax.get_legend_handles_labels()
    if leaders:
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], ls="", marker="o", color=COLORS["leader"], ms=4))
        labels.append("leader")
    ax.legend(handles, labels, loc="best", markerscale=2.0)
    finish_axes(ax, title or "")
    return fig
