"""Rules of the model that callers ask instead of re-deriving.

* :func:`prescribed_at` -- whether a leader group's position at time ``t`` is
  still the prescribed one (the one place the release rule is written);
* :func:`direct_possible` -- whether the state a static comparison needs is the
  direct equilibrium (:func:`discrete.equilibrium`) rather than a stepped run;
* :func:`padded_with_leaders` -- the padded state of true positions with every
  fictitious leader at its prescribed place;
* :func:`equilibrium_residual` -- how far a state is from a fixed point of the
  time step, measured with the model's own (weighted) centroid rule;
* :func:`load_scale` -- the displacement scale of a run, what an equilibrium
  test is relative to.
"""

from __future__ import annotations

import math

import numpy as np

from .equilibrium import centroids
from .leaders import LeaderGroup
from .model import Model

__all__ = [
    "prescribed_at",
    "direct_possible",
    "padded_with_leaders",
    "equilibrium_residual",
    "load_scale",
]


def prescribed_at(group: LeaderGroup, time: float) -> bool:
    """Whether ``group``'s position at ``time`` is the one its motion prescribes.

    A group released at ``R`` is prescribed through ``C^R`` (its last prescribed
    position) and follows the centroid rule from the step ``R -> R + 1`` on; a
    group without a release is prescribed at every time.

    Parameters
    ----------
    group : LeaderGroup
    time : float
        Time step (``inf`` asks about the end of the run).
    """
    return group.release is None or group.release >= time


def direct_possible(model: Model) -> bool:
    """Whether the long-run state is the direct equilibrium of held leaders.

    True when nothing but the leaders shapes it: no active fracture, no
    pseudo-leader, at least one leader group, none released and every motion
    ending at a finite time.
    """
    if model.fracture_active or model.pseudo_leaders or not model.leaders:
        return False
    if any(g.release is not None for g in model.leaders):
        return False
    return all(math.isfinite(g.motion.end_time) for g in model.leaders)


def _prescribed_flat(model: Model, time: float) -> np.ndarray:
    """Flat padded indices of the elements of every group prescribed at ``time``."""
    lat = model.lattice
    idx = [lat.flat(k) for g in model.leaders if prescribed_at(g, time) for k in g.indices]
    return np.asarray(idx, dtype=np.int64)


def padded_with_leaders(model: Model, positions: np.ndarray, time: float) -> np.ndarray:
    """Padded state ``(n_padded, d)`` with the fictitious leaders where their motion puts them.

    Parameters
    ----------
    model : Model
    positions : (*shape, d) float64
        True positions (e.g. :func:`discrete.equilibrium`).
    time : float
        Time at which the prescribed displacements are taken.

    Returns
    -------
    (n_padded, d) float64
        Every fictitious element follows its owner (``x_o(f) + a_b (f - o(f))``)
        except the fictitious leaders prescribed at ``time``, which sit at
        ``x_f(0) + u(time)``.
    """
    lat = model.lattice
    state = lat.pad(positions)
    x0 = lat.pad(model.x0())
    for g in model.leaders:
        if not prescribed_at(g, time):
            continue
        u = np.asarray(g.motion.displacement(np.array(float(time))), dtype=float).reshape(-1)
        for k in g.indices:
            if not lat.is_true(k):
                f = lat.flat(k)
                state[f] = x0[f] + u
    return state


def equilibrium_residual(
    model: Model, state: np.ndarray, intact: np.ndarray | None = None, *, time: float = math.inf
) -> float:
    """Largest distance of a free true element from the weighted centroid of its neighbours.

    Parameters
    ----------
    model : Model
    state : (n_padded, d) float64
        Padded positions (fictitious elements included, as ``Result.state`` or
        :func:`padded_with_leaders`).
    intact : (n_true, n_slots) bool, optional
        Bond table; a broken bond's slot contributes ``x_k + rho_f (q - k)``.
    time : float
        The elements of leader groups prescribed at this time are not free.

    Returns
    -------
    float
        Length units; 0 at an exact fixed point of the time step (and when no
        true element is free).
    """
    lat = model.lattice
    x = np.asarray(state, dtype=float)
    k = lat.true_flat
    r = np.linalg.norm(centroids(model, x, intact) - x[k], axis=1)
    free = ~np.isin(k, _prescribed_flat(model, time))
    return float(r[free].max()) if free.any() else 0.0


def load_scale(model: Model) -> float:
    """The displacement scale of a run: what moves the lattice away from its reference.

    The largest prescribed leader displacement ``U = max |u_g(t)|`` over the
    times each group is prescribed (through its release), or the largest
    deviation of the start ``C^0`` from the reference grid if that is larger
    (a spontaneous evolution has no load but a disturbed start). ``inf`` when
    a prescribed motion never ends; 0 when nothing moves at all.

    Returns
    -------
    float
        Length units.
    """
    lat = model.lattice
    u = 0.0
    for grp in model.leaders:
        until = math.inf if grp.release is None else float(grp.release)
        u = max(u, grp.motion.largest(min(until, grp.motion.end_time)))
    x0 = model.x0()
    start = float(np.linalg.norm(x0 - lat.reference(), axis=-1).max()) if x0.size else 0.0
    return max(u, start)
