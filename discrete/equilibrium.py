"""Direct equilibrium of held leaders: one sparse LU, one solve per coordinate.

Unknowns are the true elements that are not held leaders. Each sits at the
weighted centroid ``sum w_q y_q / sum w_q`` of its neighbour slots (a weighted
graph Laplacian, ``sum_q w_q (y_q - x_k) = 0``), where a fictitious
non-leader is replaced by ``x_o(f) + a_b (f - o(f))`` and a broken bond (a
static defect) by ``x_k + rho_f (q - k)``; held leaders are fixed at the
position their motion ends at. Leaders that are released at some time are
ordinary unknowns (they become pseudo-leaders and end at the centroid too).
"""

from __future__ import annotations

import math

import numpy as np

from .fracture import bonds_of, defect_bonds
from .model import Model, ModelError

__all__ = ["equilibrium", "centroids"]


def centroids(model: Model, state: np.ndarray, intact: np.ndarray | None = None) -> np.ndarray:
    """Weighted centroid ``sum w_q y_q / sum w_q`` of every true element in a padded state.

    Parameters
    ----------
    model : Model
    state : (n_padded, d) float64
        Padded positions, fictitious elements included (as ``Result.state``).
    intact : (n_true, n_slots) bool, optional
        Bond table (as ``Result.intact``); the slot of a broken bond contributes
        the crack fictitious element ``x_k + rho_f (q - k)``. ``None``: all intact.

    Returns
    -------
    (n_true, d) float64
        In C order of the true elements; at a fixed point of the time step every
        element that is not prescribed sits exactly there.
    """
    lat = model.lattice
    x = np.asarray(state, dtype=float)
    k = lat.true_flat
    nb = x[k[:, None] + lat.flat_offsets[None, :]]  # (n_true, n_slots, d)
    if intact is not None:
        q_true = lat.padded_is_true[k[:, None] + lat.flat_offsets[None, :]]
        broken = q_true & ~np.asarray(intact, dtype=bool)
        crack = x[k][:, None, :] + model.rho * lat.offsets[None, :, :]
        nb = np.where(broken[..., None], crack, nb)
    w = lat.slot_weights
    return np.einsum("s,ksc->kc", w, nb) / w.sum()


def equilibrium(model: Model) -> np.ndarray:
    """Fixed point of the time stepping with every (never released) leader held.

    Parameters
    ----------
    model : Model
        No active fracture (a finite threshold); static defects are allowed.

    Returns
    -------
    (*shape, d) float64
        True positions.

    Raises
    ------
    ModelError
        Fracture active, no held leader, a motion that never ends, or a
        singular system (a piece of the body cut off from every leader).
    """
    from scipy.sparse import coo_matrix, identity
    from scipy.sparse.linalg import splu

    if model.fracture_active:
        raise ModelError(
            "equilibrium: fracture is active (finite threshold), the limit is not a linear "
            "fixed point; run simulate(..., until_equilibrium=True) instead",
            key="fracture.threshold",
        )
    lat = model.lattice
    d, ns = lat.dim, lat.n_slots
    state0 = lat.pad(model.x0())
    is_lead = np.zeros(lat.n_padded, dtype=bool)
    lead_val = np.zeros((lat.n_padded, d))
    held = 0
    for g, grp in enumerate(model.leaders):
        if grp.release is not None:
            continue
        end = grp.motion.end_time
        if not math.isfinite(end):
            raise ModelError(
                f"equilibrium: leaders[{g}] never stops (motion without an end); give it "
                "'until' or a path that ends",
                key=f"leaders[{g}]",
            )
        flat = np.atleast_1d(lat.flat(grp.index_array))
        is_lead[flat] = True
        lead_val[flat] = state0[flat] + grp.motion.displacement(np.array([end]))[0]
        held += 1
    if not held:
        raise ModelError(
            "equilibrium: needs at least one held (never released) leader group", key="leaders"
        )

    # a fictitious non-leader stands for its owner plus a fixed shift
    eff = np.arange(lat.n_padded)
    shift = np.zeros((lat.n_padded, d))
    follow = ~is_lead[lat.fictitious_flat]
    ff = lat.fictitious_flat[follow]
    eff[ff] = lat.fictitious_owner[follow]
    shift[ff] = lat.fictitious_shift[follow]

    unknown = lat.true_flat[~is_lead[lat.true_flat]]
    n_u = unknown.size
    if n_u == 0:
        return lat.unpad(np.where(is_lead[:, None], lead_val, state0)).copy()
    uidx = np.full(lat.n_padded, -1, dtype=np.int64)
    uidx[unknown] = np.arange(n_u)

    broken = np.zeros((lat.n_true, ns), dtype=bool)
    ids = defect_bonds(model)
    if ids.size:
        b = bonds_of(lat)
        broken[b.rank_k[ids], b.slot[ids]] = True
        broken[b.rank_q[ids], ns - 1 - b.slot[ids]] = True
    urank = lat.true_rank[unknown]

    rows, cols, vals = [], [], []
    rhs = np.zeros((n_u, d))
    ar = np.arange(n_u)
    uniform = lat.uniform_ball  # all weights 1: the plain mean, exactly as unweighted
    for s in range(ns):
        w = 1.0 if uniform else float(lat.slot_weights[s])
        q = unknown + lat.flat_offsets[s]
        br = broken[urank, s]
        tgt = eff[q]
        lead_t = is_lead[tgt] & ~br
        free_t = ~is_lead[tgt] & ~br
        rhs[lead_t] += w * (lead_val[tgt[lead_t]] + shift[q[lead_t]])
        rhs[free_t] += w * shift[q[free_t]]
        rows.append(ar[free_t])
        cols.append(uidx[tgt[free_t]])
        rows.append(ar[br])  # crack fictitious element: x_k + rho (q - k)
        cols.append(ar[br])
        vals.append(np.full(int(free_t.sum()) + int(br.sum()), w))
        rhs[br] += w * model.rho * lat.offsets[s].astype(float)
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    total = float(ns) if uniform else lat.weight_sum
    c = coo_matrix((np.concatenate(vals), (rows, cols)), shape=(n_u, n_u))
    a = (total * identity(n_u, format="csc") - c.tocsc()).tocsc()
    try:
        lu = splu(a)
    except RuntimeError as e:
        raise ModelError(
            f"equilibrium: singular system ({e}); some part of the body is not tied to a leader"
        ) from None
    x = lu.solve(rhs)
    if not np.all(np.isfinite(x)):
        raise ModelError("equilibrium: the solve returned non-finite values (singular system)")
    state = state0.copy()
    state[unknown] = x
    state[is_lead] = lead_val[is_lead]
    return lat.unpad(state).copy()
