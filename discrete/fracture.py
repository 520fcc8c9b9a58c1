"""Bonds, the adjacency table and fracture bookkeeping (docs/model.md, "Fracture").

A bond is a pair of true elements whose offset is a slot of the neighbourhood
(for the default ball: within Chebyshev index distance ``r``). Each
bond is listed once (``slot >= n_slots // 2``, the positive lexicographic half
of :attr:`Lattice.offsets`); the symmetric per-element table ``J[k, slot]`` of
the paper is kept alongside for the centroid.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .lattice import Lattice, LatticeError
from .model import Model, ModelError

__all__ = ["Bonds", "bonds_of", "components", "defect_bonds", "intact_table"]


@dataclass(frozen=True)
class Bonds:
    """Every true-true bond of a lattice once, as flat arrays.

    Attributes
    ----------
    rank_k, rank_q : (m,) int64
        C-order ranks of the two ends (``q = k + offsets[slot]``).
    slot : (m,) int64
        Slot from ``k`` to ``q``.
    flat_k, flat_q : (m,) int64
        Flat padded indices of the ends.
    length : (m,) float64
        Index length ``|q - k|``.
    chebyshev : (m,) int64
        Chebyshev index length ``max |q - k|``.
    """

    lattice: Lattice
    rank_k: np.ndarray
    slot: np.ndarray
    rank_q: np.ndarray
    flat_k: np.ndarray
    flat_q: np.ndarray
    length: np.ndarray
    chebyshev: np.ndarray

    @property
    def m(self) -> int:
        return int(self.rank_k.size)

    @cached_property
    def id_table(self) -> np.ndarray:
        """``(n_true, n_slots)`` int64: bond id of slot ``s`` of element ``k``, -1 if none."""
        lat = self.lattice
        tab = np.full((lat.n_true, lat.n_slots), -1, dtype=np.int64)
        ids = np.arange(self.m)
        tab[self.rank_k, self.slot] = ids
        tab[self.rank_q, lat.n_slots - 1 - self.slot] = ids
        return tab

    def pairs(self, ids: np.ndarray) -> np.ndarray:
        """Index pairs ``(len(ids), 2, d)`` int64 of the given bonds."""
        ti = self.lattice.true_indices
        ids = np.asarray(ids, dtype=np.int64)
        return np.stack([ti[self.rank_k[ids]], ti[self.rank_q[ids]]], axis=1)

    def bond_id(self, k, q) -> int:
        """Id of the bond joining true elements ``k`` and ``q`` (either order)."""
        lat = self.lattice
        k = np.asarray(k, dtype=np.int64)
        q = np.asarray(q, dtype=np.int64)
        if not (lat.is_true(k) and lat.is_true(q)):
            raise LatticeError(f"{k.tolist()}-{q.tolist()} must join two true elements")
        off = q - k
        match = np.flatnonzero(np.all(lat.offsets == off, axis=1))
        if match.size == 0:
            raise LatticeError(
                f"{k.tolist()}-{q.tolist()} is not a bond of range {lat.r} (Chebyshev distance "
                f"must be {lat.bond_distances})"
            )
        rk = int(lat.true_rank[lat.flat(k)])
        return int(self.id_table[rk, int(match[0])])


def bonds_of(lattice: Lattice) -> Bonds:
    """The :class:`Bonds` of a lattice (cached on the lattice)."""
    cached = lattice._cache.get("bonds")
    if cached is not None:
        return cached
    rk, s = lattice.bond_slots
    fk = lattice.true_flat[rk]
    fq = fk + lattice.flat_offsets[s]
    rq = lattice.true_rank[fq]
    b = Bonds(
        lattice=lattice,
        rank_k=rk,
        slot=s,
        rank_q=rq,
        flat_k=fk,
        flat_q=fq,
        length=lattice.slot_length[s].copy(),
        chebyshev=lattice.slot_chebyshev[s].copy(),
    )
    lattice._cache["bonds"] = b
    return b


def defect_bonds(model: Model) -> np.ndarray:
    """Bond ids of the model's defects, ``(n_def,)`` int64, in the order given (unique)."""
    if model.fracture is None or not model.fracture.defects:
        return np.zeros(0, dtype=np.int64)
    bonds = bonds_of(model.lattice)
    ids: list[int] = []
    for n, (k, q) in enumerate(model.fracture.defects):
        try:
            b = bonds.bond_id(k, q)
        except LatticeError as e:
            raise ModelError(f"defects[{n}]: {e}", key=f"fracture.defects[{n}]") from None
        if b not in ids:
            ids.append(b)
    return np.asarray(ids, dtype=np.int64)


def intact_table(lattice: Lattice, bond_intact: np.ndarray) -> np.ndarray:
    """``(n_true, n_slots)`` bool: slot ``s`` of ``k`` is a true-true bond that is intact.

    Slots that reach a fictitious element carry no bond and are ``False``.
    """
    bonds = bonds_of(lattice)
    tab = np.zeros((lattice.n_true, lattice.n_slots), dtype=bool)
    ok = np.asarray(bond_intact, dtype=bool)
    tab[bonds.rank_k[ok], bonds.slot[ok]] = True
    tab[bonds.rank_q[ok], lattice.n_slots - 1 - bonds.slot[ok]] = True
    return tab


def components(lattice: Lattice, intact: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the intact-bond graph (the body is split if > 1).

    Parameters
    ----------
    lattice : Lattice
    intact : (n_true, n_slots) bool
        True where slot ``s`` of element ``k`` is an intact true-true bond
        (as :attr:`Result.intact`); slots to fictitious elements are ignored.

    Returns
    -------
    count : int
    labels : (n_true,) int32
        Component of each true element in C order.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    tab = np.asarray(intact, dtype=bool)
    if tab.shape != (lattice.n_true, lattice.n_slots):
        raise LatticeError(
            f"intact must have shape {(lattice.n_true, lattice.n_slots)} (got {tab.shape})"
        )
    bonds = bonds_of(lattice)
    ok = tab[bonds.rank_k, bonds.slot] & tab[bonds.rank_q, lattice.n_slots - 1 - bonds.slot]
    n = lattice.n_true
    g = coo_matrix(
        (np.ones(int(ok.sum())), (bonds.rank_k[ok], bonds.rank_q[ok])), shape=(n, n)
    ).tocsr()
    count, labels = connected_components(g, directed=False)
    return int(count), labels
