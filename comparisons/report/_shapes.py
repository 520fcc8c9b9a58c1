"""Measurements shared by the deformation sections (Fig 4-9): leaders, boundaries, errors.

Small functions of a scene, a lattice state or a :class:`comparisons.engine.Comparison`;
the shape metrics themselves are the comparison engine's, so the report's
numbers are those of ``compare``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..engine import Comparison, boundary_loop, convexity_defect, hausdorff, max_error, rms_error
from ..figures import MODEL_LABELS, FEField, Panel, grid_shape
from ._context import NEAR_RADIUS

__all__ = [
    "fe_panel",
    "leader_ranks",
    "leader_positions",
    "final_displacement",
    "scale",
    "loop",
    "defects",
    "fe_field",
    "fe_error",
    "shape_error_rows",
    "grid",
    "lattice_kind",
]


def leader_ranks(scene: Any) -> list[tuple[int, ...]]:
    """True element indices of the scene's leader groups (fictitious ones left out)."""
    lat = scene.model.lattice
    out = []
    for g in scene.model.leaders:
        for k in g.indices:
            if lat.is_true(k):
                out.append(tuple(k))
    return out


def leader_positions(scene: Any, x: np.ndarray) -> np.ndarray:
    """Current positions of the true leaders, ``(k, 2)``."""
    idx = leader_ranks(scene)
    return np.array([x[k] for k in idx]).reshape(-1, 2)


def final_displacement(scene: Any) -> float:
    """``U``: the largest final leader displacement magnitude (units of a)."""
    best = 0.0
    for g in scene.model.leaders:
        m = g.motion
        t_end = m.end_time if np.isfinite(m.end_time) else float(scene.run.steps or 0)
        best = max(best, float(np.linalg.norm(m.displacement(np.array([t_end]))[0])))
    return best


def scale(cmp: Comparison, scene: Any) -> float:
    """``U`` as the comparison engine used it (``metrics["U"]``), else from the leaders."""
    U = cmp.metrics.get("U")
    return float(U) if U else final_displacement(scene)


def loop(x: np.ndarray) -> np.ndarray:
    """Deformed boundary polygon of a 2D lattice state ``(nx, ny, 2)`` -> ``(m, 2)``."""
    return x.reshape(-1, 2)[boundary_loop(x.shape[:2])]


def defects(x: np.ndarray, vertex: np.ndarray, a: float) -> tuple[float, float]:
    """Convexity defect (units of a) within NEAR_RADIUS of ``vertex`` and globally."""
    poly = loop(x)
    near = convexity_defect(poly, centre=vertex, radius=NEAR_RADIUS * a, unit=a)
    return near, convexity_defect(poly, unit=a)


def fe_field(cmp: Comparison, name: str) -> FEField:
    """Display field of a model: its FE mesh and vertex values (``Comparison.fe``).

    Falls back to the lattice nodes' triangulation if the comparison kept no mesh.
    """
    fe = cmp.fe.get(name)
    if fe is not None and fe.mesh_points is not None:
        return FEField(fe.mesh_points, fe.mesh_triangles, fe.mesh_u, label=name)
    return FEField.from_grid(cmp.points, cmp.u_models[name], label=name)


def fe_panel(title: str, scene: Any, cmp: Comparison, name: str) -> Panel:
    """A panel of the discrete equilibrium over model ``name``'s FE field, leaders marked."""
    xd = grid(cmp, cmp.u_discrete)
    lead = leader_positions(scene, xd)
    return Panel(title, positions=xd, field=fe_field(cmp, name), leaders=lead)


def fe_error(
    cmp: Comparison | None, name: str, metric: str, vertex: tuple[int, ...] | None = None
) -> float | None:
    """The FE discretisation error estimate of a metric (``Comparison.metrics``), if any.

    ``metric`` is a key of ``metrics["models"][name]["error"]`` (``rms``, ``max``,
    ``hausdorff``, ``convexity_defect``, ``convexity_defect_near`` with ``vertex``).
    """
    if cmp is None:
        return None
    err = cmp.metrics.get("models", {}).get(name, {}).get("error")
    if not isinstance(err, dict) or metric not in err:
        return None
    v = err[metric]
    if isinstance(v, dict):
        key = ",".join(str(int(c)) for c in vertex) if vertex is not None else None
        v = v.get(key) if key is not None else None
    return None if v is None else float(v)


def shape_error_rows(
    cf: Comparison, cs: Comparison, U: float, pair: str
) -> tuple[list[list[Any]], dict]:
    """Shape errors of the FNI (``cf``) and SNI (``cs``) lattices against every continuum.

    Each lattice is compared with every model either comparison solved (the two
    scenes share nodes and load). Returns the table rows (rms, max, boundary
    Hausdorff, all / U, and the FE error estimate of the rms) and
    ``{(lattice, model): rms}``.
    """
    pts = np.asarray(cf.points)
    if not np.array_equal(pts, np.asarray(cs.points)):
        raise ValueError(f"{pair} must share the lattice nodes")
    ring = boundary_loop(grid_shape(pts))
    owners = {name: cmp for cmp in (cf, cs) for name in cmp.u_models}
    rows, rms = [], {}
    for kind, dcmp in (("FNI", cf), ("SNI", cs)):
        ud = np.asarray(dcmp.u_discrete)
        for name, owner in owners.items():
            u = np.asarray(owner.u_models[name])
            rms[(kind, name)] = rms_error(ud, u, U)
            rows.append(
                [
                    f"{kind} vs {MODEL_LABELS.get(name, name)}",
                    rms[(kind, name)],
                    max_error(ud, u, U),
                    hausdorff(pts[ring] + ud[ring], pts[ring] + u[ring]) / U,
                    fe_error(owner, name, "rms"),
                ]
            )
    return rows, rms


def grid(cmp: Comparison, u: np.ndarray) -> np.ndarray:
    """Deformed positions ``(nx, ny, 2)`` of the comparison's nodes under displacement ``u``."""
    pts = np.asarray(cmp.points, dtype=float)
    shape = grid_shape(pts)
    return (pts + np.asarray(u, dtype=float)).reshape(*shape, 2)


def lattice_kind(r: int) -> str:
    """``FNI`` / ``SNI`` / ``r = 3`` for an interaction range."""
    return "FNI" if r == 1 else "SNI" if r == 2 else f"r = {r}"
