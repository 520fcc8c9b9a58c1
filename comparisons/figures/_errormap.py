"""Error maps: ``|u_D - u_C| / U`` at every lattice node, one panel per model (Fig 8);
and the profile of rms / U over the gradient length.

Each node is drawn at its reference position as a square coloured by the
length of the difference between the lattice's and the continuum's
displacement there; every panel of a figure shares one colour scale, so the
panels compare by colour, and the leaders are marked as in every lattice
figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._grid import PlotError, finish_axes, grid_layout, new_figure
from ._lattice import draw_leaders
from ._style import FIELD_CMAP

__all__ = ["ErrorMap", "errormap_figure", "ERRORMAP_GID", "length_profile_figure"]

#: ``gid`` of the coloured node markers (tests find the drawn errors by it).
ERRORMAP_GID = "errormap-nodes"


@dataclass(frozen=True)
class ErrorMap:
    """One panel: node errors over the reference lattice.

    Parameters
    ----------
    title : str
    points : (n, 2) float64
        Reference node positions, units of ``a``.
    error : (n,) float64
        ``|u_D - u_C| / U`` at each node.
    leaders : (k, 2) float64, optional
        Reference positions of the leaders (marked).
    """

    title: str
    points: np.ndarray
    error: np.ndarray
    leaders: np.ndarray | None = None

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 2)
        err = np.asarray(self.error, dtype=float).reshape(-1)
        if err.shape[0] != pts.shape[0]:
            raise PlotError(
                f"ErrorMap {self.title!r}: {err.shape[0]} errors for {pts.shape[0]} nodes"
            )
        if not np.all(np.isfinite(err)):
            raise PlotError(f"ErrorMap {self.title!r}: errors must be finite")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "error", err)
        if self.leaders is not None:
            object.__setattr__(
                self, "leaders", np.asarray(self.leaders, dtype=float).reshape(-1, 2)
            )

    @classmethod
    def from_fields(
        cls,
        title: str,
        points: np.ndarray,
        u_discrete: np.ndarray,
        u_continuum: np.ndarray,
        U: float,
        leaders: np.ndarray | None = None,
    ) -> ErrorMap:
        """The map of ``|u_discrete - u_continuum| / U`` (both ``(n, 2)`` at ``points``)."""
        d = np.asarray(u_discrete, dtype=float).reshape(-1, 2)
        c = np.asarray(u_continuum, dtype=float).reshape(-1, 2)
        if d.shape != c.shape:
            raise PlotError(f"ErrorMap {title!r}: fields of shapes {d.shape} and {c.shape}")
        return cls(title, points, np.linalg.norm(d - c, axis=1) / float(U), leaders)


def errormap_figure(
    maps: Sequence[ErrorMap],
    *,
    ncols: int = 3,
    vmax: float | None = None,
    label: str = "|u_D - u_C| / U",
):
    """The error maps side by side on one colour scale from 0 to ``vmax``.

    ``vmax`` defaults to the largest error of all panels. The node markers of
    each panel carry :data:`ERRORMAP_GID`; their colour array is the panel's
    ``error``.
    """
    if not maps:
        raise PlotError("errormap_figure needs at least one map")
    top = max(float(m.error.max()) for m in maps) if vmax is None else float(vmax)
    top = max(top, 1e-300)
    nrows, ncols = grid_layout(len(maps), min(ncols, len(maps)))
    fig = new_figure((2.9 * ncols + 0.8, 2.8 * nrows))
    mappable = None
    axes = []
    for k, m in enumerate(maps):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        axes.append(ax)
        mappable = ax.scatter(
            m.points[:, 0],
            m.points[:, 1],
            c=m.error,
            cmap=FIELD_CMAP,
            vmin=0.0,
            vmax=top,
            marker="s",
            s=_marker_area(ax, len(m.points)),
            linewidths=0,
            gid=ERRORMAP_GID,
        )
        if m.leaders is not None and len(m.leaders):
            draw_leaders(ax, m.leaders, size=30.0)
        finish_axes(ax, m.title, width=2.6)
    fig.colorbar(mappable, ax=axes, shrink=0.85, label=label)
    return fig


def _marker_area(ax, n: int) -> float:
    """A square marker area (points^2) that about fills a cell of an ``n``-node square lattice."""
    side = max(int(round(np.sqrt(n))), 1)
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72.0
    return float(max((0.8 * width_pt / side) ** 2, 4.0))


def length_profile_figure(profiles, *, title: str = "rms / U over the gradient length"):
    """rms / U against the gradient length ``l`` (log axis), one line per lattice.

    ``profiles`` maps a label to ``[(l, rms), ...]``; each line's smallest ``l``
    (the Cauchy limit) is drawn as an open circle, its best point filled.
    """
    if not profiles:
        raise PlotError("length_profile_figure needs at least one profile")
    fig = new_figure((4.6, 3.0))
    ax = fig.add_subplot(1, 1, 1)
    for k, (label, pts) in enumerate(profiles.items()):
        xs, ys = np.asarray(sorted(pts), dtype=float).reshape(-1, 2).T
        color = f"C{k % 10}"
        ax.plot(xs, ys, "-", color=color, lw=1.2, label=label)
        ax.plot(xs[:1], ys[:1], "o", mfc="none", color=color, ms=6)
        j = int(np.argmin(ys))
        ax.plot(xs[j], ys[j], "o", color=color, ms=4)
    ax.set_xscale("log")
    ax.set_xlabel("gradient length l / a")
    ax.set_ylabel("rms / U")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return fig
