"""Convexity drawings: a boundary, its convex hull and its largest defect (Fig 4, 5).

The defect is never measured here: :func:`draw_convexity` asks the comparison
engine (:func:`comparisons.engine.convexity_witness`) for the defect, the point
attaining it and the hull, so the segment drawn has the length of the number
printed, which is the number the report's tables hold.

* :func:`vertex_zoom_figure` -- one zoom per boundary on a loaded vertex, all
  panels with the same span (Fig 5);
* :func:`vertex_overlay_figure` -- every boundary in one zoom (the four-way
  comparison FNI, SNI, Cauchy, second gradient).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..engine import ConvexityDefect, convexity_witness
from ._data import ZoomPanel
from ._grid import PlotError, grid_layout, new_figure
from ._lattice import draw_leaders
from ._style import COLORS, FIG_SQUARE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DEFECT_GID",
    "draw_convexity",
    "defect_label",
    "vertex_zoom_figure",
    "vertex_overlay_figure",
]

#: Artist id (``get_gid()``) of the drawn defect segment.
DEFECT_GID = "defect"


def defect_label(defect: float) -> str:
    """How a defect (units of a) is printed on a figure."""
    return f"defect {defect:.3g} a"


def draw_convexity(
    ax: Axes,
    polygon: np.ndarray,
    *,
    centre: np.ndarray | None = None,
    radius: float | None = None,
    unit: float = 1.0,
    color: str = COLORS["discrete"],
    boundary: str | None = "-o",
    hull_color: str = COLORS["hull"],
    defect_color: str = COLORS["defect"],
    label: str | None = "boundary",
    hull_label: str | None = "convex hull",
    fill: bool = False,
) -> ConvexityDefect:
    """Draw a boundary polygon, its convex hull and the segment of its largest defect.

    Parameters
    ----------
    polygon : (m, 2) float64
        Boundary vertices in order (closed implicitly).
    centre, radius : optional
        Only boundary points within ``radius`` of ``centre`` count, as in
        :func:`comparisons.engine.convexity_defect`.
    unit : float
        Lattice step; the returned defect is in units of it.
    boundary : str or None
        Matplotlib format of the boundary line (None: not drawn).

    Returns
    -------
    ConvexityDefect
        What was drawn: the defect, its point and foot, the hull.
    """
    loop = np.asarray(polygon, dtype=float)
    w = convexity_witness(loop, centre=centre, radius=radius, unit=unit)
    if fill:
        ax.fill(loop[:, 0], loop[:, 1], color=color, alpha=0.08, lw=0)
    if boundary is not None:
        closed = np.vstack([loop, loop[:1]])
        ax.plot(closed[:, 0], closed[:, 1], boundary, color=color, lw=1.0, ms=2.5, label=label)
    hv = np.vstack([w.hull, w.hull[:1]])
    ax.plot(hv[:, 0], hv[:, 1], "--", color=hull_color, lw=1.1, label=hull_label)
    if w.point is not None and w.defect > 0:
        seg = np.stack([w.point, w.foot])
        ax.plot(seg[:, 0], seg[:, 1], color=defect_color, lw=1.8, gid=DEFECT_GID, zorder=6)
    return w


def _window(p: ZoomPanel) -> tuple[np.ndarray, float]:
    """Centre and half-width of the square framing the boundary near the vertex."""
    loop = np.asarray(p.loop, dtype=float)
    v = np.asarray(p.vertex, dtype=float)
    near = loop[np.linalg.norm(loop - v, axis=1) <= 1.3 * p.radius]
    if not len(near):
        near = v[None]
    lo, hi = np.minimum(near.min(0), v), np.maximum(near.max(0), v)
    return (lo + hi) / 2, 0.55 * float(np.max(hi - lo)) + 0.15 * p.radius


def _windows(panels: Sequence[ZoomPanel], same: bool) -> list[tuple[np.ndarray, float]]:
    """One window per panel, all of the same span; with ``same`` the very same window."""
    wins = [_window(p) for p in panels]
    h = max(w[1] for w in wins)
    if not same:
        return [(c, h) for c, _ in wins]
    lo = np.min([c - h for c, _ in wins], axis=0)
    hi = np.max([c + h for c, _ in wins], axis=0)
    return [((lo + hi) / 2, 0.5 * float(np.max(hi - lo)))] * len(panels)


def _frame(ax: Axes, centre: np.ndarray, half: float, title: str) -> None:
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")


def vertex_zoom_figure(
    panels: Sequence[ZoomPanel],
    *,
    ncols: int | None = None,
    suptitle: str | None = None,
    same_window: bool = False,
) -> Figure:
    """Zoom on a loaded vertex: boundary, convex hull, largest defect drawn and printed (Fig 5).

    Every panel spans the same length, so the panels compare at a glance;
    ``same_window`` gives them the very same limits (boundaries of one vertex).
    """
    if not panels:
        raise PlotError("vertex_zoom_figure needs at least one panel")
    nrows, ncols = grid_layout(len(panels), ncols or min(len(panels), 4))
    fig = new_figure((min(2.2 * ncols + 0.6, 8.2), 2.5 * nrows + 0.5))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax, p, (c, h) in zip(axes.ravel(), panels, _windows(panels, same_window), strict=False):
        v = np.asarray(p.vertex, dtype=float)
        w = draw_convexity(
            ax, p.loop, centre=v, radius=p.radius, unit=p.unit, color=p.color, fill=True
        )
        draw_leaders(ax, v[None], size=10.0)
        ax.text(
            0.03,
            0.04,
            defect_label(w.defect),
            transform=ax.transAxes,
            color=COLORS["defect"],
            fontsize=8.5,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5},
        )
        _frame(ax, c, h, p.title)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    handles, labels = _legend_entries()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels))
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def _legend_entries() -> tuple[list, list[str]]:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=COLORS["discrete"], marker="o", ms=2.5, lw=1.0),
        Line2D([], [], color=COLORS["hull"], ls="--", lw=1.1),
        Line2D([], [], color=COLORS["defect"], lw=1.8),
        Line2D([], [], color=COLORS["leader"], marker="o", ls="", ms=4),
    ]
    return handles, ["boundary", "convex hull", "largest defect", "loaded vertex"]


def vertex_overlay_figure(
    panels: Sequence[ZoomPanel],
    *,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
) -> Figure:
    """Every boundary in one zoom on the vertex, each with its hull and largest defect.

    Boundaries are told apart by colour and marker; the legend prints each one's
    defect (units of a), the length of its segment.
    """
    if not panels:
        raise PlotError("vertex_overlay_figure needs at least one panel")
    fig = new_figure(size)
    ax = fig.subplots()
    markers, styles = ["o", "s", "^", "D", "v", "P"], ["-", "-", ":", ":", "-.", "-."]
    for n, p in enumerate(panels):
        v = np.asarray(p.vertex, dtype=float)
        first = len(ax.lines)
        w = draw_convexity(
            ax,
            p.loop,
            centre=v,
            radius=p.radius,
            unit=p.unit,
            color=p.color,
            boundary=styles[n % len(styles)] + markers[n % len(markers)],
            hull_color=p.color,
            defect_color=p.color,
            hull_label=None,
        )
        ax.lines[first].set_label(f"{p.title}: {defect_label(w.defect)}")  # the boundary line
        draw_leaders(ax, v[None], size=10.0)
    c, h = _windows(panels, True)[0]
    _frame(ax, c, h, title or "")
    for line in ax.lines:
        if line.get_linestyle() == "--":
            line.set_alpha(0.55)
            line.set_linewidth(0.8)
    fig.legend(loc="outside lower center", ncols=2, title="boundary (hull dashed, defect thick)")
    return fig
