"""Discrete Energy Equivalent (paper eq. 2; docs/model.md, "DEE")."""

from __future__ import annotations

import itertools

import numpy as np

from .fracture import bonds_of
from .lattice import Lattice, LatticeError

__all__ = ["dee", "bond_energies"]


def _true_positions(lattice: Lattice, positions) -> np.ndarray:
    x = np.asarray(positions, dtype=float)
    if x.shape != (*lattice.shape, lattice.dim):
        raise LatticeError(
            f"positions must have shape {(*lattice.shape, lattice.dim)} (got {x.shape})"
        )
    return x.reshape(-1, lattice.dim)


def dee(lattice: Lattice, positions, intact=None, *, range: int = 1) -> float:  # noqa: A002
    """DEE ``sum (|x_k - x_q| - a_b |q-k|)^2 / |q-k|^2`` over intact true-true bonds.

    ``range = 1`` is the paper's eq. (2): orthogonal bonds ``(d - a_b)^2``,
    diagonal ones ``(d - sqrt2 a_b)^2 / 2``, over every first-neighbour pair
    whatever the neighbourhood (a first-neighbour pair that is no bond, as in a
    ring of order >= 2, is never broken and always counts). ``range = n`` sums the
    same unweighted term over every bond of the neighbourhood of Chebyshev length
    ``1 .. n`` (``range = order``: every bond), and over every pair of length
    ``order < m <= n`` beyond the neighbourhood.

    Parameters
    ----------
    lattice : Lattice
    positions : (*shape, d) float64
        True positions.
    intact : (n_true, n_slots) bool, optional
        Bond table (as :attr:`Result.intact`); ``None`` = every bond intact.
        Needs ``range <= lattice.order``.
    range : int

    Returns
    -------
    float
        Squared length units.
    """
    x = _true_positions(lattice, positions)
    if int(range) != range or range < 1:
        raise LatticeError(f"range must be an integer >= 1 (got {range!r})")
    if intact is not None:
        intact = np.asarray(intact, dtype=bool)
        if range > lattice.r:
            raise LatticeError(f"range {range} exceeds the bond table's order {lattice.r}")
        if intact.shape != (lattice.n_true, lattice.n_slots):
            raise LatticeError(
                f"intact must have shape {(lattice.n_true, lattice.n_slots)} (got {intact.shape})"
            )
    shape = np.array(lattice.shape)
    ti = lattice.true_indices
    slot_of = {tuple(o): s for s, o in enumerate(lattice.offsets.tolist())}
    total = 0.0
    rng = np.arange(-range, range + 1)
    for o in itertools.product(rng, repeat=lattice.dim):
        o = np.array(o)
        if not o.any() or tuple(o) <= tuple(np.zeros_like(o)):
            continue  # each bond once: the positive lexicographic half
        q = ti + o
        ok = np.all((q >= 0) & (q < shape), axis=1)
        kr = np.flatnonzero(ok)
        qr = np.ravel_multi_index(tuple(q[ok].T), lattice.shape)
        slot = slot_of.get(tuple(o.tolist()))
        cheb = int(np.abs(o).max())
        if slot is None and cheb <= lattice.r and range > 1:
            continue  # inside the interaction range but no bond (zero weight, or a ring)
        if intact is not None and slot is not None:
            keep = intact[kr, slot]
            kr, qr = kr[keep], qr[keep]
        length = float(np.sqrt((o * o).sum()))
        dist = np.sqrt(((x[qr] - x[kr]) ** 2).sum(axis=1))
        total += float((((dist - lattice.a_b * length) ** 2) / length**2).sum())
    return total


def bond_energies(lattice: Lattice, positions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """DEE term of every true-true bond of the interaction range.

    Returns
    -------
    k_rank : (m,) int64
        C-order rank of the first element (as :attr:`Lattice.bond_slots`).
    slot : (m,) int64
        Slot from ``k`` to ``q``.
    energy : (m,) float64
        ``(|x_k - x_q| - a_b |q-k|)^2 / |q-k|^2``.
    """
    x = _true_positions(lattice, positions)
    b = bonds_of(lattice)
    dist = np.sqrt(((x[b.rank_q] - x[b.rank_k]) ** 2).sum(axis=1))
    e = (dist - lattice.a_b * b.length) ** 2 / b.length**2
    return b.rank_k.copy(), b.slot.copy(), e
