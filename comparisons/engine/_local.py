"""Local convexity near a loaded vertex: turning angles and the local-hull defect.

The global-hull defect (:func:`comparisons.engine.convexity_defect`) mostly
measures how much a whole side sags. Near a pulled vertex the question is
local: does the boundary turn the wrong way at the nodes next to the vertex?

For a deformed boundary polygon in counter-clockwise order and a loaded
vertex (a lattice corner), :func:`local_convexity` gives

* the **signed turning angle** (degrees) at the boundary nodes 1, 2, 3 away
  from the vertex along each of its two edges: the angle from the incoming to
  the outgoing boundary segment, positive for a left (convex) turn, negative
  for a re-entrant one, 0 on a straight edge;
* the **local-hull defect**: the convexity defect of the polygon made of the
  vertex and its :data:`NODES` boundary nodes on each side, in units of ``a``;
  below :data:`ROUNDOFF` it is the round-off of a straight side and is 0.

The edges are named by the axis they run along from the vertex (``x`` or
``y``), so ``turn_x1`` is the turning angle at the first node along the edge
in the x direction. The very same boundary nodes are used for the lattice and
for every continuum (no finer sampling), so the numbers compare like for like.
"""

from __future__ import annotations

import numpy as np

from ._metrics import MetricError, convexity_defect

__all__ = ["NODES", "ROUNDOFF", "turning_angles", "local_convexity", "local_polygon"]

#: boundary nodes on each side of the vertex that the local measures look at
NODES = 3

#: a local-hull defect below this (units of a) is the round-off of a straight side: 0
ROUNDOFF = 1e-12


def turning_angles(polygon: np.ndarray) -> np.ndarray:
    """Signed turning angle (degrees) at every vertex of a closed CCW polygon."""
    p = np.asarray(polygon, dtype=float)
    d_in = p - np.roll(p, 1, axis=0)
    d_out = np.roll(p, -1, axis=0) - p
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dot = np.einsum("ij,ij->i", d_in, d_out)
    return np.degrees(np.arctan2(cross, dot))


def _ring(loop_len: int, v: int, steps: range) -> list[int]:
    return [(v + s) % loop_len for s in steps]


def _edge_axis(ref: np.ndarray, v: int, w: int) -> str:
    d = np.abs(ref[w] - ref[v])
    return "x" if d[0] > d[1] else "y"


def local_polygon(polygon: np.ndarray, v: int, nodes: int = NODES) -> np.ndarray:
    """The vertex ``v`` of the boundary polygon and ``nodes`` boundary nodes on each side."""
    m = len(polygon)
    return np.asarray(polygon, dtype=float)[_ring(m, v, range(-nodes, nodes + 1))]


def local_convexity(
    polygon: np.ndarray, reference: np.ndarray, v: int, *, a: float = 1.0, nodes: int = NODES
) -> dict[str, float]:
    """Turning angles next to vertex ``v`` and the local-hull defect (units of ``a``).

    Parameters
    ----------
    polygon : (m, 2)
        Deformed boundary polygon, counter-clockwise (the image of the reference loop).
    reference : (m, 2)
        The same loop in the reference configuration (names the edges ``x``/``y``).
    v : int
        Position of the vertex in the loop.
    """
    p = np.asarray(polygon, dtype=float)
    m = len(p)
    if m < 2 * nodes + 3:
        raise MetricError(
            f"local convexity needs at least {2 * nodes + 3} boundary nodes (got {m})"
        )
    turn = turning_angles(p)
    ref = np.asarray(reference, dtype=float)
    out: dict[str, float] = {}
    for sign in (-1, 1):
        axis = _edge_axis(ref, v, (v + sign) % m)
        for n in range(1, nodes + 1):
            out[f"turn_{axis}{n}"] = float(turn[(v + sign * n) % m])
    out["turn_min"] = min(out.values())
    hull = convexity_defect(local_polygon(p, v, nodes), unit=a)
    out["hull_defect"] = hull if hull >= ROUNDOFF else 0.0
    return out
