"""Local convexity at a loaded vertex, as the Fig 4/5 sections tabulate and draw it.

The local measures are the comparison engine's
(:func:`comparisons.engine.local_convexity`, through
:func:`comparisons.studies.local_at_vertex`): signed turning angles of the
deformed boundary at the boundary nodes 1-3 from the vertex along both edges
(degrees, negative = re-entrant) and the local-hull defect (units of a). The
zoom panels made here carry the vertex's place in the loop, so the figures
draw the very same numbers from the very same polygon.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..engine import boundary_loop
from ..figures import ZoomPanel
from ..studies import VARIANTS, local_at_vertex

__all__ = [
    "LOCAL_COLUMNS",
    "READINGS",
    "local_measures",
    "local_cells",
    "local_error",
    "local_zoom",
    "reading_label",
]

#: Table columns of :func:`local_cells`.
LOCAL_COLUMNS = ["turn 1 / deg", "turn 2 / deg", "turn 3 / deg", "min turn / deg", "local hull / a"]

#: SNI readings beyond the ball: label -> (Fig 4 (a) scene, Fig 5 (b) scene).
READINGS = {v.label: (v.dynamic, v.static) for v in VARIANTS if v.label != "FNI"}


def reading_label(scene: Any) -> str:
    """``FNI``, ``SNI ball``, ``SNI ring`` or ``SNI w2 < 0``: the scene's neighbourhood."""
    for v in VARIANTS:
        if scene.name in (v.dynamic, v.static):
            return v.label
    push = {"fig4-push-fni": "FNI", "fig4-push-sni": "SNI ball"}
    return push.get(scene.name, scene.name)


def local_measures(x: np.ndarray, vertex: tuple[int, ...], a: float) -> dict[str, float]:
    """Local measures of the deformed lattice (or FE image of its nodes) ``x (nx, ny, 2)``."""
    return local_at_vertex(np.asarray(x, dtype=float), tuple(int(i) for i in vertex), a)


def local_cells(m: dict[str, float]) -> list[float]:
    """Turn at nodes 1, 2, 3 (the smaller of the two edges), smallest turn, local-hull defect."""
    turns = [min(m[f"turn_x{n}"], m[f"turn_y{n}"]) for n in (1, 2, 3)]
    return [*turns, m["turn_min"], m["hull_defect"]]


def local_error(cmp: Any, name: str, vertex: tuple[int, ...]) -> float | None:
    """FE error estimate of a model's local-hull defect at ``vertex`` (None if not estimated)."""
    if cmp is None:
        return None
    err = cmp.metrics.get("models", {}).get(name, {}).get("error")
    key = ",".join(str(int(c)) for c in vertex)
    try:
        return float(err["local"][key]["hull_defect"])
    except (KeyError, TypeError):
        return None


def local_zoom(
    title: str, x: np.ndarray, vertex: tuple[int, ...], a: float, color: str, radius: float
) -> ZoomPanel:
    """A zoom panel of the deformed boundary of ``x``, drawing the local measures at ``vertex``."""
    x = np.asarray(x, dtype=float)
    shape = x.shape[:2]
    loop = boundary_loop(shape)
    ref = np.stack(np.meshgrid(*(np.arange(n) * a for n in shape), indexing="ij"), -1)
    k = int(vertex[0]) * shape[1] + int(vertex[1])
    v = int(np.flatnonzero(loop == k)[0])
    poly = x.reshape(-1, 2)[loop]
    return ZoomPanel(
        title,
        poly,
        poly[v],
        radius=radius,
        color=color,
        unit=a,
        index=v,
        reference=ref.reshape(-1, 2)[loop],
    )
