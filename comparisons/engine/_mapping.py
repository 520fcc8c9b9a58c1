"""Lattice -> continuum: the same leaders as a continuum problem.

A discrete scene becomes a :class:`continuum.problem.Problem` as follows:

* **domain** -- ``"cells"``: the union of the elements' cells,
  ``[-a/2, (nx - 1/2) a] x [-a/2, (ny - 1/2) a]`` (the fictitious frame puts
  the free boundary halfway between the last true row and the fictitious
  one); ``"nodes"``: the node hull ``[0, (nx - 1) a] x [0, (ny - 1) a]``;
* **true leader** ``k`` -- a rigid patch ``X_k + [-p, p]^2`` (``p = patch a``,
  clipped to the domain by the solver) carrying the leader's displacement at the
  comparison time, ``x_L(T) - X_k``; with ``load = "point"`` a
  :class:`~continuum.problem.PointLoad` at ``X_k`` instead;
* **fictitious leaders** -- the domain side next to them. A side is
  prescribed when every fictitious element beyond it (all ``r`` layers,
  corners optional) is a leader with one common displacement; the result is a
  clamped :class:`~continuum.problem.EdgeLoad` (the whole frame moves rigidly,
  so the normal derivative is fixed too). Fictitious leaders that cover only
  part of a side have no continuum counterpart here and raise
  :class:`ComparisonError`.

Leaders released before the comparison time are no longer prescribed
(:func:`discrete.prescribed_at`) and are left out. The material comes from the
scene's ``[continuum]`` table, with the gradient length given in units of ``a``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.problem import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
)
from discrete import prescribed_at

from ..errors import UserError

if TYPE_CHECKING:  # pragma: no cover
    from discrete import Model

    from ..scenes import ContinuumSpec

__all__ = [
    "MIN_LOAD",
    "ComparisonError",
    "ContinuumSetup",
    "continuum_domain",
    "leader_displacement",
    "continuum_setup",
    "comparison_time",
]

#: Smallest load scale ``U`` a comparison accepts, in units of the spacing ``a``. The
#: discrete positions are stored absolute (up to ``n a``), so their rounding is about
#: ``1e-16 n a``; below this ``U`` the displacements ``x_k - X_k`` are within a few
#: thousand ulps of the positions and the shape errors / U measure rounding, while
#: the FE (which solves for displacements) would still report a clean solution.
MIN_LOAD = 1e-12

_SIDE_OF_AXIS = {(0, 0): "left", (0, 1): "right", (1, 0): "bottom", (1, 1): "top"}


class ComparisonError(UserError):
    """A scene cannot be compared with a continuum (or a comparison failed).

    Parameters
    ----------
    message : str
        What is wrong and what would be right.
    file : str, optional
        The scene file (or name) it is about.
    key : str, optional
        The scene setting to change, e.g. ``continuum.patch``.

    The message is one line: ``"<file>: <key>: <message>"`` with the parts given.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None) -> None:
        self.file = file
        self.key = key
        self.problem = " ".join(str(message).split())
        super().__init__(": ".join([*(p for p in (file, key) if p), self.problem]))

    @classmethod
    def from_continuum(
        cls, err: ContinuumError, what: str = "", *, file: str | None = None
    ) -> ComparisonError:
        """The comparison's error for an ill-posed continuum problem, keyed as ``err`` is.

        ``what`` (a model, ``"cauchy at mesh level 2"``) opens the message.
        """
        return cls(f"{what}: {err}" if what else str(err), file=file, key=err.key)


@dataclass(frozen=True)
class ContinuumSetup:
    """What the continuum solvers receive for one scene.

    Attributes
    ----------
    problem : continuum.problem.Problem
    material : continuum.problem.Material
    time : float
        Comparison time ``T`` (steps) at which the leader displacements were taken.
    scale : float
        ``U``: the largest prescribed displacement magnitude (length units).
    loaded : tuple of (i, j)
        True leaders (the loaded lattice nodes) that are prescribed at ``T``.
    """

    problem: Problem
    material: Material
    time: float
    scale: float
    loaded: tuple[tuple[int, int], ...]


def continuum_domain(shape: tuple[int, int], spacing: float, domain: str = "cells") -> Rectangle:
    """The continuum domain of an ``(nx, ny)`` lattice of step ``a`` (see the module docstring)."""
    if len(shape) != 2:
        raise ComparisonError(f"continuum comparisons need a 2D lattice (got shape {list(shape)})")
    nx, ny = shape
    a = float(spacing)
    if domain == "cells":
        return Rectangle(-a / 2, (nx - 0.5) * a, -a / 2, (ny - 0.5) * a)
    if domain == "nodes":
        if nx < 2 or ny < 2:
            raise ComparisonError(f"domain 'nodes' needs at least 2 x 2 elements (got {nx} x {ny})")
        return Rectangle(0.0, (nx - 1) * a, 0.0, (ny - 1) * a)
    raise ComparisonError(f"continuum domain {domain!r} unknown; pick 'cells' or 'nodes'")


def comparison_time(model: Model, t_final: float | None = None) -> float:
    """Comparison time: the final time of a stepped run, else the end of every motion.

    Raises
    ------
    ComparisonError
        When no time is given and some leader never stops (no equilibrium).
    """
    if t_final is not None:
        return float(t_final)
    ends = [g.motion.end_time for g in model.leaders if g.release is None]
    if any(not np.isfinite(e) for e in ends):
        raise ComparisonError(
            "a leader moves forever (velocity without 'until'): there is no equilibrium to "
            "compare with; give the motion an 'until' or run a fixed number of steps"
        )
    return float(max(ends, default=0.0))


def leader_displacement(model: Model, time: float) -> dict[tuple[int, ...], np.ndarray]:
    """Displacement ``x_L(T) - X_k`` of every leader still prescribed at ``time``.

    ``x_L(T) = x_L(0) + u(T)`` with ``x_L(0)`` the element's position in ``C^0``
    (for a fictitious leader: its owner's plus ``a_b (f - o(f))``) and ``X_k = a k``.

    Returns
    -------
    dict
        Element index -> ``(d,)`` displacement (length units).
    """
    lat = model.lattice
    x0 = lat.pad(model.x0())
    ref = lat.spacing * lat.unflat(np.arange(lat.n_padded)).astype(float)
    out: dict[tuple[int, ...], np.ndarray] = {}
    for group in model.leaders:
        if not prescribed_at(group, time):
            continue
        u = np.asarray(group.motion.displacement(np.array(float(time))), dtype=float).reshape(-1)
        for k in group.indices:
            f = lat.flat(k)
            out[tuple(k)] = (x0[f] - ref[f]) + u  # exact u for a reference start
    return out


def continuum_setup(
    model: Model,
    spec: ContinuumSpec,
    *,
    time: float | None = None,
    source: str | Path | None = None,
) -> ContinuumSetup:
    """Translate a discrete model's leaders into a continuum problem.

    Parameters
    ----------
    model : discrete.Model
        A 2D model.
    spec : comparisons.scenes.ContinuumSpec
        Uses ``domain``, ``load``, ``patch``, ``young``, ``poisson``, ``plane``,
        ``length`` (units of ``a``) and ``mindlin``.
    time : float, optional
        Comparison time; default :func:`comparison_time`.
    source : str or Path, optional
        The scene file (or name), to name in errors about its keys.

    Returns
    -------
    ContinuumSetup

    Raises
    ------
    ComparisonError
        Among others: ``U`` below :data:`MIN_LOAD` ``a`` (names the leader
        group's motion key).
    """
    lat = model.lattice
    if lat.dim != 2:
        raise ComparisonError(
            f"continuum comparisons need a 2D lattice (got shape {list(lat.shape)})"
        )
    a = lat.spacing
    T = comparison_time(model, time)
    rect = continuum_domain(lat.shape, a, spec.domain)
    if spec.offset != 0.0:
        rect = rect.grown(spec.offset * a)
    load_kind = spec.load
    if load_kind not in ("patch", "point"):
        raise ComparisonError(f"continuum load {load_kind!r} unknown; pick 'patch' or 'point'")
    half = float(spec.patch) * a

    disp = leader_displacement(model, T)
    loads: list[PatchLoad | EdgeLoad | PointLoad] = []
    loaded: list[tuple[int, int]] = []
    fict: dict[tuple[int, ...], np.ndarray] = {}
    for k, u in disp.items():
        if lat.is_true(k):
            centre = (a * k[0], a * k[1])
            du = (float(u[0]), float(u[1]))
            if load_kind == "point":
                loads.append(PointLoad(point=centre, displacement=du))
            else:
                reach = _sides_of(k, lat.shape)
                patch = PatchLoad(centre=centre, half_width=half, displacement=du, reach=reach)
                loads.append(patch)
            loaded.append((int(k[0]), int(k[1])))
        else:
            fict[k] = u
    loads.extend(_edge_loads(lat, fict))
    if not loads:
        raise ComparisonError(
            f"no leader is prescribed at the comparison time t = {T:g}: nothing loads the continuum"
        )
    problem = Problem(domain=rect, loads=tuple(loads))
    material = Material(
        young=float(spec.young),
        poisson=float(spec.poisson),
        plane=str(spec.plane),
        length=float(spec.length) * a,
        mindlin=spec.mindlin,
    )
    scale = problem.scale
    if not scale > 0:
        raise ComparisonError(
            "every prescribed displacement is zero at the comparison time: U = 0, the "
            "normalised shape errors are undefined"
        )
    if scale < MIN_LOAD * a:
        g = _largest_group(model, disp)
        where = f"{source}: " if source is not None else ""
        raise ComparisonError(
            f"{where}leaders[{g}].motion: the largest prescribed displacement at t = {T:g} is "
            f"U = {scale:.3g} = {scale / a:.3g} a, below {MIN_LOAD:g} a: the lattice positions "
            "cannot resolve it (their rounding would be the shape error), so the comparison "
            "is refused; scale the load up"
        )
    return ContinuumSetup(problem, material, T, float(scale), tuple(sorted(loaded)))


def _largest_group(model: Model, disp: dict[tuple[int, ...], np.ndarray]) -> int:
    """Index of the leader group with the largest displacement in ``disp``."""
    best, g_best = -1.0, 0
    for g, group in enumerate(model.leaders):
        for k in group.indices:
            u = disp.get(tuple(k))
            size = -1.0 if u is None else math.hypot(*map(float, u))  # no underflow at 1e-300
            if size > best:
                best, g_best = size, g
    return g_best


def _sides_of(k: tuple[int, ...], shape: tuple[int, ...]) -> tuple[str, ...]:
    """The domain sides a boundary node faces: its patch runs to them (the scene key ``patch = 0``).

    The material between a boundary leader's node and the domain edge belongs to
    that leader's cell, so its patch always reaches the edge; ``patch`` only sets
    how far the patch extends inwards. At ``patch = 0.5`` on the cells domain this
    is the whole cell, exactly as without reach; at ``patch = 0`` it is what lies
    beyond the node (a quarter cell at a corner).
    """
    i, j = int(k[0]), int(k[1])
    nx, ny = shape
    sides = []
    if i == 0:
        sides.append("left")
    if i == nx - 1:
        sides.append("right")
    if j == 0:
        sides.append("bottom")
    if j == ny - 1:
        sides.append("top")
    return tuple(sides)


def _edge_loads(lat, fict: dict[tuple[int, ...], np.ndarray]) -> list[EdgeLoad]:
    """Clamped edge loads for the sides whose whole fictitious frame is prescribed."""
    if not fict:
        return []
    n = np.array(lat.shape)
    covered: set[tuple[int, ...]] = set()
    loads: list[EdgeLoad] = []
    for (axis, _end), side in _SIDE_OF_AXIS.items():
        frame = [tuple(int(c) for c in k) for k in lat.frame(side)]
        other = 1 - axis
        # the part of the frame straight beyond the side (corners may belong to either side)
        core = [k for k in frame if 0 <= k[other] <= n[other] - 1]
        have = [k for k in core if k in fict]
        if not have:
            continue
        if len(have) < len(core):
            missing = sorted(set(core) - set(have))[:3]
            raise ComparisonError(
                f"fictitious leaders cover only part of the {side} frame (e.g. {missing} are not "
                f"leaders): only a whole side ('frame = \"{side}\"') maps to a continuum edge load"
            )
        members = [k for k in frame if k in fict]
        u = np.array([fict[k] for k in members])
        if np.ptp(u, axis=0).max() > 1e-12 * max(1.0, np.abs(u).max()):
            raise ComparisonError(
                f"the {side} fictitious frame leaders do not share one displacement: a rigid "
                "edge load cannot represent them"
            )
        covered.update(members)
        du = u[0]
        loads.append(EdgeLoad(side=side, displacement=(float(du[0]), float(du[1])), clamped=True))
    stray = sorted(set(fict) - covered)
    if stray:
        raise ComparisonError(
            f"fictitious leaders {[list(k) for k in stray[:3]]} lie only at frame corners: a "
            "corner has no continuum edge to load"
        )
    return loads
