"""Local convexity near a pulled vertex for every neighbourhood the paper allows.

The paper's claim (Fig 4/5) is that FNI loses convexity near a pulled vertex and
SNI does not. Which SNI? The paper leaves open whether the centroid runs over
the ball ``N_1 U N_2`` (24 slots), the ring ``N_2`` alone (16) or weighted rings.
:func:`convexity_variants` measures, for FNI and each SNI reading, the local
convexity measures at the pulled vertex (signed turning angles at boundary
nodes 1-3 along both edges, local-hull defect; see
:func:`comparisons.engine.local_convexity`):

* **static**: the Fig 5 (b) scene (the two far sides held, the vertex pulled and
  held) at its direct equilibrium;
* **dynamic**: the Fig 4 (a) scene (only the vertex moves) pulled along the
  diagonal at speed ``v`` per step and per axis until it has moved
  :data:`PULL` lattice steps per axis, for each ``v`` of ``speeds``;
* **matched**: the same pull at speeds proportional to each stencil's
  propagation diffusivity ``D`` (the FNI speed times ``D / D_FNI``), so that
  every lattice sees the load arrive at the same rate relative to how fast it
  relaxes.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["VARIANTS", "PULL", "Variant", "convexity_variants", "local_at_vertex"]

#: total pull per axis, in lattice steps (the Fig 4 scenes pull 2 a per axis)
PULL = 2.0


@dataclass(frozen=True)
class Variant:
    """A neighbourhood: its label, the Fig 4 (a) and Fig 5 (b) scenes that use it."""

    label: str
    dynamic: str
    static: str


VARIANTS: tuple[Variant, ...] = (
    Variant("FNI", "fig4-pull-fni", "fig5-static-fni"),
    Variant("SNI ball", "fig4-pull-sni", "fig5-static-sni"),
    Variant("SNI ring", "fig4-pull-sni-ring", "fig5-static-sni-ring"),
    Variant("SNI w2 < 0", "fig4-pull-sni-neg", "fig5-static-sni-neg"),
)


def local_at_vertex(positions: np.ndarray, vertex: tuple[int, int], a: float) -> dict:
    """Local convexity measures of a deformed lattice at a corner ``vertex``."""
    from ..engine import boundary_loop, local_convexity

    shape = positions.shape[:2]
    loop = boundary_loop(shape)
    pts = np.asarray(positions, dtype=float).reshape(-1, 2)
    ref = np.stack(np.meshgrid(*(np.arange(n) * a for n in shape), indexing="ij"), -1)
    ref = ref.reshape(-1, 2)
    v = int(np.flatnonzero(loop == vertex[0] * shape[1] + vertex[1])[0])
    return local_convexity(pts[loop], ref[loop], v, a=a)


def _pulled(name: str, speed: float):
    """The Fig 4 (a) scene of ``name`` pulled at ``speed`` per axis for PULL / speed steps."""
    from ..scenes import load_scene, parse_scene

    base = load_scene(name)
    doc = copy.deepcopy(base.raw)
    steps = int(round(PULL / speed))
    doc["leaders"][0]["motion"] = {"velocity": [speed, speed]}
    doc["run"] = {"steps": steps, "record": ["final"]}
    return parse_scene(doc, source=base.source)


def _direct(scene: Any) -> np.ndarray:
    """Final positions of a scene: the direct equilibrium or the scene's run."""
    import discrete

    if scene.run.method == "direct":
        return np.asarray(discrete.equilibrium(scene.model))
    return np.asarray(discrete.simulate(scene.model, **scene.run.simulate_options()).positions)


def convexity_variants(
    speeds: tuple[float, ...] = (0.01, 0.001),
    matched: float | None = 0.01,
    *,
    run: Callable[[Any], np.ndarray] | None = None,
) -> list[dict]:
    """One row per neighbourhood: diffusivity, static and dynamic local measures.

    ``run`` maps a scene to its final positions (default: the direct
    equilibrium of a static scene, else its run as the scene says); the report
    passes a cached runner, so a second build recomputes nothing.

    Returns a list of ``{"label", "diffusivity", "static": {...}, "dynamic": {v: {...}},
    "matched": {"speed": v, **measures}}``.
    """
    from ..scenes import load_scene

    final = _direct if run is None else run
    rows = []
    d_fni = None
    for var in VARIANTS:
        static = load_scene(var.static)
        lat = static.model.lattice
        vertex = tuple(int(i) for i in static.model.leaders[-1].indices[0])
        row = {
            "label": var.label,
            "diffusivity": float(lat.stencil.diffusivity),
            "static": local_at_vertex(final(static), vertex, lat.spacing),
            "dynamic": {},
        }
        if d_fni is None:
            d_fni = row["diffusivity"]
        dyn_vertex = tuple(int(i) for i in load_scene(var.dynamic).model.leaders[0].indices[0])
        for v in speeds:
            x = final(_pulled(var.dynamic, v))
            row["dynamic"][v] = local_at_vertex(x, dyn_vertex, lat.spacing)
        if matched is not None:
            v = matched * row["diffusivity"] / d_fni
            x = final(_pulled(var.dynamic, v))
            row["matched"] = {"speed": v, **local_at_vertex(x, dyn_vertex, lat.spacing)}
        rows.append(row)
    return rows
