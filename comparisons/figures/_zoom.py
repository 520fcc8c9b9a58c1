"""Convexity drawings: a boundary, its convex hull and its largest defect (Fig 4, 5).

The defect is never measured here: :func:`draw_convexity` asks the comparison
engine (:func:`comparisons.engine.convexity_witness`) for the defect, the point
attaining it and the hull, so the segment drawn has the length of the number
printed, which is the number the report's tables hold.

* :func:`vertex_zoom_figure` -- one zoom per boundary on a loaded vertex, all
  panels with the same span (Fig 5);
* :func:`vertex_overlay_figure` -- every boundary in one zoom (the four-way
  comparison FNI, SNI, Cauchy, second gradient).

A zoom panel that knows where its vertex sits in the loop (``ZoomPanel.index``)
draws the local convexity measures instead (:func:`draw_local`): the boundary
nodes 1-3 on each side of the vertex whose turning angles are measured, the
node with the smallest one, the local hull and the local-hull defect, all from
:func:`comparisons.engine.local_convexity`, and prints exactly those numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..engine import (
    NODES,
    ROUNDOFF,
    ConvexityDefect,
    convexity_witness,
    local_convexity,
    local_polygon,
)
from ._data import ZoomPanel
from ._grid import PlotError, grid_layout, new_figure
from ._lattice import draw_leaders
from ._style import COLORS, FIG_SQUARE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DEFECT_GID",
    "LOCAL_HULL_GID",
    "TURN_GID",
    "TURN_MIN_GID",
    "draw_convexity",
    "draw_local",
    "defect_label",
    "local_label",
    "vertex_zoom_figure",
    "vertex_overlay_figure",
]

#: Artist id (``get_gid()``) of the drawn defect segment.
DEFECT_GID = "defect"
#: Artist id of the local hull (vertex and boundary nodes 1-3 on each side).
LOCAL_HULL_GID = "local-hull"
#: Artist id of the boundary nodes whose turning angles are measured.
TURN_GID = "turn-nodes"
#: Artist id of the node with the smallest (most re-entrant) turning angle.
TURN_MIN_GID = "turn-min"


def defect_label(defect: float) -> str:
    """How a defect (units of a) is printed on a figure."""
    return f"defect {defect:.3g} a"


def local_label(measures: dict[str, float]) -> str:
    """How the local measures are printed on a figure: smallest turn, local-hull defect."""
    hull = measures["hull_defect"]
    return f"min turn {measures['turn_min']:.3g}\u00b0, local hull {hull:.3g} a"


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


def draw_local(
    ax: Axes, p: ZoomPanel, *, boundary: str | None = None, hull_alpha: float = 1.0
) -> dict[str, float]:
    """Draw the local convexity measures of a zoom panel (``p.index`` must be set).

    Marks the boundary nodes 1-3 on each side of the vertex (:data:`TURN_GID`),
    the one with the smallest turning angle (:data:`TURN_MIN_GID`), the convex
    hull of the vertex and those nodes (:data:`LOCAL_HULL_GID`) and the segment
    of its largest defect (:data:`DEFECT_GID`, length = the local-hull defect
    times ``p.unit``). ``boundary`` is the matplotlib format of the boundary
    line (None: not drawn here). Returns the measures of
    :func:`comparisons.engine.local_convexity`, the numbers to print.
    """
    if p.index is None:
        raise PlotError(f"zoom {p.title!r}: local measures need the vertex index in the loop")
    loop = np.asarray(p.loop, dtype=float)
    ref = loop if p.reference is None else np.asarray(p.reference, dtype=float)
    m = local_convexity(loop, ref, p.index, a=p.unit)
    if boundary is not None:
        closed = np.vstack([loop, loop[:1]])
        ax.plot(closed[:, 0], closed[:, 1], boundary, color=p.color, lw=1.0, ms=2.5)
    local = local_polygon(loop, p.index)
    w = convexity_witness(local, unit=p.unit)
    hv = np.vstack([w.hull, w.hull[:1]])
    ax.plot(hv[:, 0], hv[:, 1], "--", color=p.color, lw=1.0, alpha=hull_alpha, gid=LOCAL_HULL_GID)
    if w.point is not None and w.defect >= ROUNDOFF:
        seg = np.stack([w.point, w.foot])
        ax.plot(seg[:, 0], seg[:, 1], color=COLORS["defect"], lw=1.8, gid=DEFECT_GID, zorder=6)
    nodes = np.delete(local, NODES, axis=0)  # nodes 3, 2, 1 before and 1, 2, 3 after the vertex
    ax.scatter(
        nodes[:, 0],
        nodes[:, 1],
        s=22,
        marker="s",
        facecolors="none",
        edgecolors=p.color,
        linewidths=0.9,
        zorder=5,
        gid=TURN_GID,
    )
    steps = []  # loop offsets of the node(s) whose turn is the smallest
    for key in (k for k in m if k.startswith("turn_") and k != "turn_min"):
        if m[key] == m["turn_min"]:
            axis, n = key[5], int(key[6:])
            steps += [s * n for s in (-1, 1) if _edge_axis(ref, p.index, s) == axis]
    at = loop[[(p.index + s) % len(loop) for s in steps]]
    ax.scatter(
        at[:, 0], at[:, 1], s=40, marker="x", c=COLORS["defect"], lw=1.2, zorder=7, gid=TURN_MIN_GID
    )
    return m


def _edge_axis(ref: np.ndarray, v: int, sign: int) -> str:
    """``x`` or ``y``: the axis the reference edge from vertex ``v`` towards ``sign`` runs along."""
    d = np.abs(ref[(v + sign) % len(ref)] - ref[v])
    return "x" if d[0] > d[1] else "y"


def _window(p: ZoomPanel) -> tuple[np.ndarray, float]:
    """Centre and half-width of the square framing the boundary near the vertex."""
    loop = np.asarray(p.loop, dtype=float)
    v = np.asarray(p.vertex, dtype=float)
    near = loop[np.linalg.norm(loop - v, axis=1) <= 1.3 * p.radius]
    if p.index is not None:  # the nodes whose turning angles are drawn are always in view
        near = np.vstack([near, local_polygon(loop, p.index)])
    if not len(near):
        near = v[None]
    lo, hi = np.minimum(near.min(0), v), np.maximum(near.max(0), v)
    return (lo + hi) / 2, 0.55 * float(np.max(hi - lo)) + 0.15 * p.radius


def _windows(
    panels: Sequence[ZoomPanel], same: bool, groups: Sequence[int] | None = None
) -> list[tuple[np.ndarray, float]]:
    """One window per panel, all of the same span.

    With ``same`` every panel gets the very same window; with ``groups`` the
    panels of one group number do (e.g. the pulled and the pushed vertex).
    """
    wins = [_window(p) for p in panels]
    h = max(w[1] for w in wins)
    if groups is None:
        groups = [0] * len(panels) if same else list(range(len(panels)))
    if len(groups) != len(panels):
        raise PlotError(f"{len(panels)} zoom panels but {len(groups)} window groups")
    out: list[tuple[np.ndarray, float]] = [(c, h) for c, _ in wins]
    for g in set(groups):
        members = [n for n, k in enumerate(groups) if k == g]
        lo = np.min([wins[n][0] - h for n in members], axis=0)
        hi = np.max([wins[n][0] + h for n in members], axis=0)
        for n in members:
            out[n] = ((lo + hi) / 2, 0.5 * float(np.max(hi - lo)))
    span = max(w[1] for w in out)  # one span for every panel, also across groups
    return [(c, span) for c, _ in out]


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
    groups: Sequence[int] | None = None,
) -> Figure:
    """Zoom on a loaded vertex: boundary, convex hull, largest defect drawn and printed (Fig 5).

    Every panel spans the same length, so the panels compare at a glance;
    ``same_window`` gives them the very same limits (boundaries of one vertex),
    ``groups`` (one number per panel) the panels of each group. Panels with a
    vertex ``index`` draw and print the local measures (:func:`draw_local`).
    """
    if not panels:
        raise PlotError("vertex_zoom_figure needs at least one panel")
    nrows, ncols = grid_layout(len(panels), ncols or min(len(panels), 4))
    fig = new_figure((min(2.2 * ncols + 0.6, 8.2), 2.5 * nrows + 0.5))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    wins = _windows(panels, same_window, groups)
    local = False
    for ax, p, (c, h) in zip(axes.ravel(), panels, wins, strict=False):
        v = np.asarray(p.vertex, dtype=float)
        if p.index is not None:
            local = True
            loop = np.asarray(p.loop, dtype=float)
            ax.fill(loop[:, 0], loop[:, 1], color=p.color, alpha=0.08, lw=0)
            text = local_label(draw_local(ax, p, boundary="-o"))
        else:
            w = draw_convexity(
                ax, p.loop, centre=v, radius=p.radius, unit=p.unit, color=p.color, fill=True
            )
            text = defect_label(w.defect)
        draw_leaders(ax, v[None], size=10.0)
        ax.text(
            0.03,
            0.04,
            text.replace(", ", "\n"),
            transform=ax.transAxes,
            color=COLORS["defect"],
            fontsize=8.0,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5},
        )
        _frame(ax, c, h, p.title)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    handles, labels = _legend_entries(local)
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3))
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def _legend_entries(local: bool = False) -> tuple[list, list[str]]:
    from matplotlib.lines import Line2D

    hull = "local hull (vertex and nodes 1-3)" if local else "convex hull"
    defect = "local-hull defect" if local else "largest defect"
    handles = [
        Line2D([], [], color=COLORS["discrete"], marker="o", ms=2.5, lw=1.0),
        Line2D([], [], color=COLORS["discrete" if local else "hull"], ls="--", lw=1.1),
        Line2D([], [], color=COLORS["defect"], lw=1.8),
        Line2D([], [], color=COLORS["leader"], marker="o", ls="", ms=4),
    ]
    labels = ["boundary", hull, defect, "loaded vertex"]
    if local:
        handles += [
            Line2D([], [], color=COLORS["discrete"], marker="s", mfc="none", ls="", ms=4),
            Line2D([], [], color=COLORS["defect"], marker="x", ls="", ms=5),
        ]
        labels += ["nodes 1-3 (turning angles)", "smallest turn"]
    return handles, labels


def vertex_overlay_figure(
    panels: Sequence[ZoomPanel],
    *,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
) -> Figure:
    """Every boundary in one zoom on the vertex, each with its hull and largest defect.

    Boundaries are told apart by colour and marker; the legend prints each one's
    defect (units of a), the length of its segment. Panels with a vertex
    ``index`` draw their local measures instead (:func:`draw_local`) and the
    legend prints those (smallest turn, local-hull defect).
    """
    if not panels:
        raise PlotError("vertex_overlay_figure needs at least one panel")
    fig = new_figure(size)
    ax = fig.subplots()
    markers, styles = ["o", "s", "^", "D", "v", "P"], ["-", "-", ":", ":", "-.", "-."]
    local = False
    for n, p in enumerate(panels):
        v = np.asarray(p.vertex, dtype=float)
        first = len(ax.lines)
        fmt = styles[n % len(styles)] + markers[n % len(markers)]
        if p.index is not None:
            local = True
            text = local_label(draw_local(ax, p, boundary=fmt, hull_alpha=0.55))
        else:
            w = draw_convexity(
                ax,
                p.loop,
                centre=v,
                radius=p.radius,
                unit=p.unit,
                color=p.color,
                boundary=fmt,
                hull_color=p.color,
                defect_color=p.color,
                hull_label=None,
            )
            text = defect_label(w.defect)
        ax.lines[first].set_label(f"{p.title}: {text}")  # the boundary line
        draw_leaders(ax, v[None], size=10.0)
    c, h = _windows(panels, True)[0]
    _frame(ax, c, h, title or "")
    for line in ax.lines:
        if line.get_linestyle() == "--":
            line.set_alpha(0.55)
            line.set_linewidth(0.8)
    head = (
        "boundary (local hull dashed, its defect red, nodes 1-3 squares, smallest turn x)"
        if local
        else "boundary (hull dashed, defect thick)"
    )
    fig.legend(loc="outside lower center", ncols=1 if local else 2, title=head)
    return fig
