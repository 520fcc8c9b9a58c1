"""The discrete side of a comparison: the state a static continuum is compared with.

With no fracture, no pseudo-leader and every leader held at the end of its
motion (:func:`discrete.direct_possible`), that state is the equilibrium,
obtained directly (:func:`discrete.equilibrium`, one sparse solve). Otherwise
the scene is stepped as its ``[run]`` table says, and an
:class:`EquilibriumWarning` is issued when the final state is not at
equilibrium (largest centroid residual, :func:`discrete.equilibrium_residual`,
above ``1e-6 U``), and a :class:`SplitBodyWarning` when broken bonds (defects or
fracture) cut the lattice into pieces: the continuum models have no crack.
:func:`discrete_metrics` holds the deterministic numbers of
a run (also for scenes without a continuum, and for the regression check).
"""

from __future__ import annotations

import logging
import time as _time
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

import discrete
from discrete.fracture import bonds_of, defect_bonds, intact_table

from . import _metrics as M
from ._mapping import comparison_time

if TYPE_CHECKING:  # pragma: no cover
    from ..scenes import Scene

__all__ = [
    "EQUILIBRIUM_RTOL",
    "EquilibriumWarning",
    "SplitBodyWarning",
    "DiscreteState",
    "run_discrete",
    "discrete_metrics",
]

log = logging.getLogger(__name__)

#: A stepped state is "at equilibrium" when its largest centroid residual is below this times U.
EQUILIBRIUM_RTOL = 1e-6


class EquilibriumWarning(UserWarning):
    """The discrete state compared with a static continuum is not at equilibrium."""


class SplitBodyWarning(UserWarning):
    """The discrete body compared with a continuum is split into pieces by broken bonds."""


@dataclass
class DiscreteState:
    """The discrete configuration a comparison uses.

    Attributes
    ----------
    positions : (*shape, d) float64
        True element positions (length units).
    time : float
        Comparison time ``T`` (steps): the run's final step, or the end of every
        leader motion for a direct equilibrium solve.
    method : str
        ``"direct"`` (sparse equilibrium solve) or ``"step"`` (time stepping).
    residual : float
        Largest ``|centroid(k) - x_k|`` over true non-leader elements (length units).
    result : discrete.Result or None
        The stepping result (``None`` for a direct solve).
    seconds : float
    pieces : int
        Connected pieces of the intact-bond graph (1: one body; more: broken
        bonds, static defects included, cut it apart).
    """

    positions: np.ndarray
    time: float
    method: str
    residual: float
    result: Any = None
    seconds: float = 0.0
    pieces: int = 1

    @property
    def intact(self) -> np.ndarray | None:
        return None if self.result is None else self.result.intact


def run_discrete(scene: Scene, *, prefer_direct: bool = True, record=None) -> DiscreteState:
    """The discrete state of a scene for comparisons.

    Parameters
    ----------
    scene : Scene
    prefer_direct : bool
        Solve the equilibrium directly when the model allows it (no fracture,
        no pseudo-leader, every leader eventually held). ``False`` follows the
        scene's ``[run]`` table (its ``method = "direct"`` still solves directly).
    record : tuple of str, optional
        Passed to :func:`discrete.simulate`; default the scene's record list.
    """
    model, run = scene.model, scene.run
    t0 = _time.perf_counter()
    direct = discrete.direct_possible(model) and (prefer_direct or run.method == "direct")
    if direct:
        x = discrete.equilibrium(model)
        T = comparison_time(model)
        state = discrete.padded_with_leaders(model, x, T)
        res = discrete.equilibrium_residual(model, state, time=T)
        seconds = _time.perf_counter() - t0
        return DiscreteState(x, T, "direct", res, None, seconds, _pieces(model, None))
    rec = tuple(run.record) if record is None else tuple(record)
    result = discrete.simulate(model, **run.simulate_options(record=rec))
    res = discrete.equilibrium_residual(model, result.state, result.intact, time=result.t)
    seconds = _time.perf_counter() - t0
    return DiscreteState(
        result.positions, float(result.t), "step", res, result, seconds,
        _pieces(model, result.intact),
    )  # fmt: skip


def _pieces(model, intact: np.ndarray | None) -> int:
    """Connected pieces of the body: of ``intact`` (a run's table), else of the static defects."""
    lat = model.lattice
    if intact is None:
        ids = defect_bonds(model)
        if ids.size == 0:
            return 1
        ok = np.ones(bonds_of(lat).m, dtype=bool)
        ok[ids] = False
        intact = intact_table(lat, ok)
    return int(discrete.components(lat, intact)[0])


def check_equilibrium(state: DiscreteState, scale: float, scene_name: str) -> None:
    """Warn when the state is no fit for a static continuum comparison (one line each).

    :class:`SplitBodyWarning` when broken bonds cut the body into pieces (the
    continuum is one uncracked body); :class:`EquilibriumWarning` when a stepped
    state is not at equilibrium.
    """
    if state.pieces > 1:
        warnings.warn(
            f"{scene_name}: broken bonds split the discrete body into {state.pieces} pieces at "
            f"t = {state.time:g}; the continuum models have no crack, so the shape errors "
            "compare different bodies",
            SplitBodyWarning,
            stacklevel=3,
        )
    if state.method == "direct":
        return
    reached = state.result.equilibrium_reached
    if state.residual > EQUILIBRIUM_RTOL * scale or reached is False:
        warnings.warn(
            f"{scene_name}: the discrete state at t = {state.time:g} is not at equilibrium "
            f"(largest centroid residual {state.residual:.3g} = {state.residual / scale:.3g} U); "
            "the comparison with a static continuum is not meaningful -- run longer "
            "(until = 'equilibrium')",
            EquilibriumWarning,
            stacklevel=3,
        )


def discrete_metrics(scene: Scene, state: DiscreteState | None = None) -> dict:
    """Deterministic numbers of a discrete run (for scenes without continuum, and the check).

    Returns
    -------
    dict
        ``t``, ``dee`` (final), ``method``, ``residual``; with fracture ``broken``
        and ``split``; when the energy is recorded ``dee_max`` and the
        stretched-exponential fit ``fit_a``, ``fit_b``, ``fit_residual`` (on the
        window ``E/E0 > DEE_FIT_FLOOR``, the same as the report's); in 2D
        the boundary polygon's ``area`` and ``convexity_defect`` (units of
        ``a``); in 1D the chain ``length``.
    """
    model = scene.model
    lat = model.lattice
    if state is None:
        state = run_discrete(scene, prefer_direct=False)
    x = np.asarray(state.positions, dtype=float)
    out: dict[str, Any] = {
        "method": state.method,
        "t": float(state.time),
        "residual": float(state.residual),
        "dee": float(discrete.dee(lat, x, state.intact)),
    }
    r = state.result
    if r is not None and model.fracture_active:
        out["broken"] = int(len(r.broken))
        out["split"] = bool(r.split)
    if r is not None and r.energy is not None and len(r.energy) >= 3:
        e = np.asarray(r.energy, dtype=float)
        out["dee_max"] = float(e.max())
        if e[0] > 0:
            try:
                fit = M.fit_stretched_exponential(np.arange(e.size), e)
                out.update(fit_a=fit.a, fit_b=fit.b, fit_residual=fit.residual)
            except M.MetricError as err:
                log.info("no stretched-exponential fit for %s: %s", scene.name, err)
    if lat.dim == 2 and min(lat.shape) >= 2:
        poly = x.reshape(-1, 2)[M.boundary_loop(lat.shape)]
        out["area"] = M.polygon_area(poly)
        out["convexity_defect"] = M.convexity_defect(poly, unit=lat.spacing)
    elif lat.dim == 1:
        out["length"] = float(x[-1, 0] - x[0, 0])
    return out
