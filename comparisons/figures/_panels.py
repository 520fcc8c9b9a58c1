"""Panels side by side: lattices and FE fields on one colour scale (Fig 4-9, ``compare``).

* :func:`panels_figure` -- the general grid of :class:`Panel` s: FE fields and
  shaded lattices share one colour map, one colour scale and one colour bar;
  compared panels can share their axes limits;
* :func:`snapshots_figure` -- one lattice at several times, on common axes;
* :func:`overlay_figure` -- the deformed lattice over each continuum model's
  deformed mesh (paper Fig 8, the ``compare`` verb's ``overlay.pdf``).
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._data import FEField, Panel
from ._fields import draw_field
from ._grid import (
    PlotError,
    as_grid,
    boundary_polygon,
    finish_axes,
    grid_layout,
    grid_shape,
    new_figure,
)
from ._lattice import draw_lattice, draw_leaders
from ._style import COLORS, MODEL_LABELS
from ._zoom import defect_label, draw_convexity

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "share_limits",
    "panels_figure",
    "snapshots_figure",
    "overlay_figure",
]


def share_limits(axes: Sequence[Axes], margin: float = 0.04) -> None:
    """Give every axes the same x and y limits: the union of their data, plus ``margin``."""
    boxes = [ax.dataLim for ax in axes]
    lo = np.min([[b.x0, b.y0] for b in boxes], axis=0)
    hi = np.max([[b.x1, b.y1] for b in boxes], axis=0)
    pad = margin * np.maximum(hi - lo, 1e-12)
    for ax in axes:
        ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
        ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])


def _lattice_field(p: Panel) -> FEField:
    """A shaded lattice as a field: its displacement on the reference grid's triangles."""
    ref = as_grid(p.reference).reshape(-1, 2)
    u = as_grid(p.positions).reshape(-1, 2) - ref
    return FEField.from_grid(ref, u, label="lattice")


def _draw_hull(ax: Axes, p: Panel) -> None:
    """Boundary (for an outline), convex hull and global defect; the defect in the title."""
    if p.outline is not None:
        w = draw_convexity(ax, p.outline, unit=p.unit, color="black", boundary="-", label=None)
    else:
        w = draw_convexity(ax, boundary_polygon(p.positions), unit=p.unit, boundary=None)
    ax.set_title(f"{ax.get_title()}\n{defect_label(w.defect)} (whole boundary)")


def panels_figure(
    panels: Sequence[Panel],
    *,
    ncols: int | None = None,
    size: tuple[float, float] | None = None,
    colorbar_label: str = "|u| / a",
    suptitle: str | None = None,
    share: bool = False,
) -> Figure:
    """Deformed lattices and/or FE fields side by side (Fig 4, 6, 7, 8, 9).

    All FE fields and shaded lattices share one colour map (``FIELD_CMAP``),
    one colour scale ``[0, max |u|]`` and one colour bar; a shaded lattice's
    cells are filled with its own ``|u|`` (interpolated between its nodes) as
    an FE field's triangles are, its dots coloured on top. A panel with both a
    lattice and a field is an overlay (Fig 8): the field underneath, the
    lattice's dots and bonds on top. ``share`` gives every panel the same axes
    limits, so shapes compare by position.
    """
    if not panels:
        raise PlotError("panels_figure needs at least one panel")
    nrows, ncols = grid_layout(len(panels), ncols)
    w = min(2.9, 7.2 / ncols)
    if size is None:  # square panels of equal-aspect data: height follows the width
        size = (w * ncols + 1.0, min((w + 0.35) * nrows + 0.5, 10.5))
    fig = new_figure(size)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    mags = [p.field.magnitude for p in panels if p.field is not None]
    mags += [p.displacement for p in panels if p.shade]
    vmax = max((float(m.max()) for m in mags), default=None)
    mappable = None
    used = axes.ravel()[: len(panels)]
    for ax, p in zip(used, panels, strict=False):
        if p.reference is not None and not p.shade:
            draw_lattice(ax, p.reference, color=COLORS["reference"], alpha=0.35, bond_width=0.4)
        if p.field is not None:
            mappable = draw_field(ax, p.field, vmax=vmax, edges=p.positions is None)
        elif p.shade:  # the lattice's own cells coloured like an FE field, dots on top
            mappable = draw_field(ax, _lattice_field(p), vmax=vmax, edges=False)
        if p.positions is not None:
            m = draw_lattice(
                ax,
                p.positions,
                bonds=p.bonds,
                broken=p.broken,
                leaders=p.leaders,
                free_leaders=p.free_leaders,
                color=p.color,
                halo=p.field is not None or p.shade,
                values=p.displacement,
                vmax=vmax,
            )
            mappable = mappable or m
        elif p.leaders is not None or p.free_leaders is not None:
            draw_leaders(ax, p.leaders, p.free_leaders)
        finish_axes(ax, p.title, width=size[0] / ncols)
        if p.hull:
            _draw_hull(ax, p)
    if share:
        share_limits(used)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    if mappable is not None:
        cb = fig.colorbar(mappable, ax=axes.ravel().tolist(), shrink=0.85, pad=0.02)
        cb.set_label(colorbar_label)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def snapshots_figure(
    trajectory: np.ndarray,
    steps: Sequence[int] | np.ndarray,
    *,
    broken: np.ndarray | None = None,
    broken_step: np.ndarray | None = None,
    leaders: Sequence[np.ndarray | None] | None = None,
    free_leaders: Sequence[np.ndarray | None] | None = None,
    ncols: int | None = None,
    suptitle: str | None = None,
    reference: np.ndarray | None = None,
) -> Figure:
    """Deformed lattice at several times on common axes, broken bonds in red (Fig 6, 9, 13-18).

    Parameters
    ----------
    trajectory : (n_rec, nx, ny, 2) float64
    steps : (n_rec,) int
        Time step of each record.
    broken : (m, 2) int or (m, 2, 2) int, optional
        Broken bonds as C-order rank pairs or as index pairs ``(i, j)``.
    broken_step : (m,) int, optional
        Step each bond broke; a snapshot shows only those broken by its time.
    leaders, free_leaders : per snapshot (k, 2) positions, optional
        Prescribed leaders (red dots) and freely moving ones (red rings).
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
        panels.append(
            Panel(
                title=f"t = {int(t)}",
                positions=x,
                broken=shown,
                leaders=None if leaders is None else leaders[n],
                free_leaders=None if free_leaders is None else free_leaders[n],
                reference=reference,
            )
        )
    return panels_figure(panels, ncols=ncols, suptitle=suptitle, share=True)


def overlay_figure(
    points: np.ndarray,
    u_discrete: np.ndarray,
    fields: Mapping[str, FEField | np.ndarray],
    *,
    title: str | None = None,
    bonds: np.ndarray | None = None,
    leaders: np.ndarray | None = None,
) -> Figure:
    """The deformed lattice over each continuum model's deformed mesh (paper Fig 8).

    One panel per model, titled by the model, all on the same axes limits and
    colour scale; the figure's title says that the dots are the lattice.

    Parameters
    ----------
    points : (n, 2) float64
        Lattice nodes ``X_k`` in C order.
    u_discrete : (n, 2) float64
        Discrete displacement ``x_k - X_k``.
    fields : mapping model name -> FEField or (n, 2) array
        A bare array is the model's displacement at the lattice nodes, drawn on
        the nodes' structured triangulation (what a cached comparison holds).
    leaders : (k, 2) float64, optional
        Leader positions of the discrete state.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    shape = grid_shape(pts)
    x = as_grid((pts + np.asarray(u_discrete, dtype=float).reshape(-1, 2)).reshape(*shape, 2))
    panels = []
    for name, fe in fields.items():
        if not isinstance(fe, FEField):
            fe = FEField.from_grid(pts, np.asarray(fe), label=name)
        label = MODEL_LABELS.get(name, name)
        panels.append(Panel(title=label, positions=x, field=fe, bonds=bonds, leaders=leaders))
    if not panels:
        panels = [Panel(title="discrete", positions=x, bonds=bonds, leaders=leaders)]
    head = "discrete lattice (dots) over each model's deformed mesh, coloured by |u|"
    suptitle = head if title is None else f"{title}: {head}"
    n = len(panels)
    ncols = min(n, 3)
    w = min(2.9, 7.2 / ncols)
    size = (w * ncols + 1.0, (w + 0.35) * int(np.ceil(n / ncols)) + 0.8)
    fig = panels_figure(panels, ncols=ncols, size=size, share=True)
    fig.suptitle("\n".join(textwrap.wrap(suptitle, int(size[0] * 72 / (0.6 * 10)))))
    return fig
