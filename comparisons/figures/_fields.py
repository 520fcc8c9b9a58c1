"""FE fields in an axes: the deformed triangulation coloured by ``|u|`` (Fig 4, 5, 8)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._data import FEField
from ._style import FIELD_CMAP

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = ["draw_field"]

#: Above this many triangles the mesh edges are not drawn (they would hide the colours).
EDGE_LIMIT = 6000


def draw_field(
    ax: Axes,
    fe: FEField,
    *,
    vmax: float | None = None,
    cmap: str = FIELD_CMAP,
    edges: bool = True,
    scale: float = 1.0,
) -> Any:
    """The FE field on its deformed triangulation, coloured by ``|u|``; returns the mappable.

    Parameters
    ----------
    vmax : float, optional
        Top of the colour scale (default: this field's largest ``|u|``); the
        bottom is 0, so fields and shaded lattices of one figure compare.
    edges : bool
        Draw the deformed mesh's edges (white, thin) when the mesh is small enough.
    scale : float
        Displacement magnification.
    """
    from matplotlib.tri import Triangulation

    fe = fe.coarsened()
    xy = fe.nodes + scale * fe.u
    tri = Triangulation(xy[:, 0], xy[:, 1], fe.triangles)
    mag = fe.magnitude
    vmax = float(mag.max()) if vmax is None else float(vmax)
    m = ax.tripcolor(tri, mag, shading="gouraud", cmap=cmap, vmin=0.0, vmax=max(vmax, 1e-300))
    m.set_rasterized(True)  # a vector PDF of a smooth field is large and slow to display
    if edges and len(fe.triangles) <= EDGE_LIMIT:
        ax.triplot(tri, color="white", lw=0.15, alpha=0.5)
    return m
