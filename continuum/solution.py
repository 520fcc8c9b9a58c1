"""The result object every continuum solver returns.

A :class:`Solution` holds the finite-element displacement and what is needed
to use it: point evaluation (``basis.probes``), the strain energy, timings,
solver diagnostics and the discretisation-error estimate, plus export to a
file ParaView opens.

A solver may compute on a mapped copy of the domain (the Argyris solver
centres and scales the domain to unit size to limit round-off): ``origin``,
``length_scale`` and ``displacement_scale`` describe that map,
``X_computed = (X - origin) / length_scale`` and
``u_physical = displacement_scale * u_computed``; :meth:`Solution.evaluate`
and :meth:`Solution.export` take and give physical quantities.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .problem import ContinuumError

__all__ = ["Solution"]

log = logging.getLogger(__name__)


#: points per call of ``basis.probes`` in :meth:`Solution.evaluate`
PROBE_CHUNK = 2000


@dataclass
class Solution:
    """A finite-element displacement field and its diagnostics.

    Attributes
    ----------
    model : str
        ``"cauchy"``, ``"homogenized"``, ``"second_gradient"``, ...
    mesh : skfem.MeshTri
        Mesh in computed coordinates.
    basis : skfem.CellBasis
        Vector basis of ``u``.
    u : (ndofs,) float64
        DOF vector (computed units).
    ndofs : int
        Number of DOFs, constrained ones included.
    energy : float
        Stored energy ``1/2 u.K u`` in physical units (energy per unit thickness).
    timings : dict
        Seconds for ``"mesh"``, ``"basis"``, ``"assembly"``, ``"solve"``.
    level : int
        Refinement level of the mesh (-1 when the mesh was given).
    error_estimate : float or None
        Discretisation error estimate (``max |u_L - u_{L+1}|`` at the probe
        points divided by the problem's ``U``), set by
        :func:`continuum.refine.solve_to_tolerance`.
    info : dict
        ``"residual"`` (relative residual of the reduced system),
        ``"condition"`` (estimate or None), ``"solver"`` (name), and
        anything else the solver reports.
    origin : (2,) float64
        Physical point mapped to the computed origin.
    length_scale, displacement_scale : float
        See the module docstring.
    """

    model: str
    mesh: Any
    basis: Any
    u: np.ndarray
    ndofs: int
    energy: float
    timings: dict = field(default_factory=dict)
    level: int = -1
    error_estimate: float | None = None
    info: dict = field(default_factory=dict)
    origin: tuple[float, float] = (0.0, 0.0)
    length_scale: float = 1.0
    displacement_scale: float = 1.0

    def __repr__(self) -> str:
        """One line: model, mesh level, DOFs, energy, error estimate (no arrays)."""
        parts = [f"model={self.model!r}", f"level={self.level}", f"ndofs={self.ndofs}"]
        parts.append(f"energy={self.energy:.6g}")
        if self.error_estimate is not None:
            parts.append(f"error_estimate={self.error_estimate:.3g}")
        solver = self.info.get("solver") if isinstance(self.info, dict) else None
        if solver:
            parts.append(f"solver={solver!r}")
        return f"Solution({', '.join(parts)})"

    def _to_computed(self, points: np.ndarray) -> np.ndarray:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ContinuumError(f"points must have shape (n, 2) (got {pts.shape})")
        if not np.all(np.isfinite(pts)):
            raise ContinuumError("points contain NaN or inf")
        return (pts - np.asarray(self.origin, dtype=float)) / self.length_scale

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """Displacement at physical points.

        Parameters
        ----------
        points : (n, 2) float64
            Physical coordinates inside the (closed) domain.

        Returns
        -------
        (n, 2) float64
            Displacement (physical units) by exact point evaluation of the
            finite-element field (``basis.probes``).
        """
        xi = self._to_computed(points)
        if len(xi) == 0:
            return np.zeros((0, 2))
        out = np.empty((xi.shape[0], 2))
        # skfem's element finder allocates (points x candidate elements): chunk the points
        for lo in range(0, xi.shape[0], PROBE_CHUNK):
            part = xi[lo : lo + PROBE_CHUNK]
            try:
                probes = self.basis.probes(part.T)
            except ValueError as err:  # element_finder: a point outside the mesh
                raise ContinuumError(f"cannot evaluate outside the mesh: {err}") from err
            out[lo : lo + part.shape[0]] = (probes @ self.u).reshape(2, -1).T
        return out * self.displacement_scale

    def _quadratic_lagrange(self) -> bool:
        from skfem import ElementTriP2, ElementVector

        elem = self.basis.elem
        return isinstance(elem, ElementVector) and isinstance(elem.elem, ElementTriP2)

    def export(self, path: str | Path) -> None:
        """Write the displacement to a file meshio writes and ParaView opens.

        The format follows the suffix (``.vtu``; ``.xdmf`` when h5py is
        installed; any other meshio format).  A P2 field
        is written exactly as quadratic triangles (``triangle6``: vertices and
        edge midpoints); any other element is written as its P1 nodal
        interpolant on the triangles (point evaluation at the vertices).
        Point data: ``displacement`` (n, 3) and ``magnitude`` (n,); field data
        ``energy``.
        """
        import meshio

        path = Path(path)
        mesh = self.mesh
        if self._quadratic_lagrange():
            mid = 0.5 * (mesh.p[:, mesh.facets[0]] + mesh.p[:, mesh.facets[1]])
            pts = np.hstack((mesh.p, mid))
            vals = np.zeros((pts.shape[1], 2))
            for c in range(2):
                vals[: mesh.p.shape[1], c] = self.u[self.basis.nodal_dofs[c]]
                vals[mesh.p.shape[1] :, c] = self.u[self.basis.facet_dofs[c]]
            vals *= self.displacement_scale
            conn = self._triangle6(mesh)
            cells = [("triangle6", conn)]
        else:
            pts = mesh.p
            phys = np.asarray(self.origin)[:, None] + self.length_scale * pts
            vals = self.evaluate(phys.T)
            cells = [("triangle", mesh.t.T.copy())]
        xy = np.asarray(self.origin)[None, :] + self.length_scale * pts.T
        points3 = np.column_stack((xy, np.zeros(len(xy))))
        disp3 = np.column_stack((vals, np.zeros(len(vals))))
        out = meshio.Mesh(
            points3,
            cells,
            point_data={"displacement": disp3, "magnitude": np.hypot(vals[:, 0], vals[:, 1])},
        )
        out.field_data = {"energy": np.array([self.energy])}
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix.lower() in (".xdmf", ".xmf"):
            try:
                import h5py  # noqa: F401  (meshio's XDMF writer imports it unconditionally)
            except ImportError as err:
                raise ContinuumError(
                    f"writing {path.name}: XDMF needs h5py, which is not installed; "
                    "use a .vtu path or `pip install h5py`"
                ) from err
        meshio.write(path, out)
        log.info("wrote %s (%d points)", path, len(points3))

    @staticmethod
    def _triangle6(mesh: Any) -> np.ndarray:
        """VTK quadratic-triangle connectivity: vertices, then midpoints of 01, 12, 20."""
        nv = mesh.p.shape[1]
        t = mesh.t
        # map each vertex pair to its facet index, independent of skfem's t2f order
        f = mesh.facets
        key = np.minimum(f[0], f[1]).astype(np.int64) * nv + np.maximum(f[0], f[1])
        order = np.argsort(key)
        sorted_key = key[order]

        def edge(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            k = np.minimum(a, b).astype(np.int64) * nv + np.maximum(a, b)
            return order[np.searchsorted(sorted_key, k)]

        return np.vstack(
            (t[0], t[1], t[2], nv + edge(t[0], t[1]), nv + edge(t[1], t[2]), nv + edge(t[2], t[0]))
        ).T.copy()
