"""The fields an export shows: bond cells, which bonds are intact when, and DEE per element.

Element ``k`` is point ``k`` (C-order rank of its index); bond ``b`` is line cell
``b`` in the order of :func:`discrete.fracture.bonds_of` (every pair of true
elements whose offset is a slot of the neighbourhood, listed once).

DEE per element
    Each first-neighbour pair (Chebyshev index distance 1) that the DEE counts
    (every such pair except a broken bond) gives half of its DEE term
    ``(|x_k - x_q| - a_b |q - k|)^2 / |q - k|^2`` to each of its two elements,
    so the element values sum to the DEE of the frame.
"""

from __future__ import annotations

import itertools

import numpy as np

from discrete import Lattice
from discrete.fracture import bonds_of

__all__ = [
    "NEVER",
    "bond_cells",
    "bond_break_steps",
    "intact_at",
    "pad3",
    "reference_points",
    "element_dee",
]

#: Break step of a bond that never broke.
NEVER = np.iinfo(np.int64).max


def bond_cells(lattice: Lattice) -> np.ndarray:
    """Every initial bond as a line cell: ``(m, 2)`` int64 point (element rank) pairs."""
    b = bonds_of(lattice)
    return np.stack([b.rank_k, b.rank_q], axis=1).astype(np.int64)


def _pair_keys(lattice: Lattice, ra: np.ndarray, rb: np.ndarray) -> np.ndarray:
    n = lattice.n_true
    return np.minimum(ra, rb) * n + np.maximum(ra, rb)


def bond_break_steps(lattice: Lattice, broken: np.ndarray, broken_step: np.ndarray) -> np.ndarray:
    """Step at which each bond of :func:`bond_cells` broke (0: a defect; :data:`NEVER`: intact).

    A bond that broke at step ``s`` is broken in the configuration of step ``s``
    (breaks are checked after each step's update).
    """
    b = bonds_of(lattice)
    out = np.full(b.m, NEVER, dtype=np.int64)
    broken = np.asarray(broken, dtype=np.int64).reshape(-1, 2, lattice.dim)
    if not len(broken):
        return out
    ra = np.ravel_multi_index(tuple(broken[:, 0].T), lattice.shape)
    rb = np.ravel_multi_index(tuple(broken[:, 1].T), lattice.shape)
    key = _pair_keys(lattice, ra, rb)
    cells = _pair_keys(lattice, b.rank_k, b.rank_q)
    order = np.argsort(cells)
    where = np.searchsorted(cells, key, sorter=order)
    where = np.clip(where, 0, b.m - 1)
    ids = order[where]
    if not np.array_equal(cells[ids], key):
        raise ValueError("a broken pair is not a bond of the lattice")
    np.minimum.at(out, ids, np.asarray(broken_step, dtype=np.int64).reshape(-1))
    return out


def intact_at(break_steps: np.ndarray, step: int) -> np.ndarray:
    """``(m,)`` uint8: 1 where the bond is intact in the configuration of ``step``."""
    return (np.asarray(break_steps) > int(step)).astype(np.uint8)


def pad3(v: np.ndarray) -> np.ndarray:
    """``(n, d)`` vectors as ``(n, 3)``, zero-padded (ParaView works in 3D)."""
    v = np.asarray(v, dtype=float)
    v = v.reshape(-1, v.shape[-1])
    out = np.zeros((v.shape[0], 3))
    out[:, : v.shape[1]] = v
    return out


def reference_points(lattice: Lattice) -> np.ndarray:
    """Reference positions ``X_k = a k`` of the true elements, ``(n, 3)`` in C order."""
    return pad3(lattice.spacing * lattice.true_indices.astype(float))


def _first_neighbour_pairs(lattice: Lattice) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every first-neighbour pair once: ranks ``(k, q)`` and the bond id (-1: no bond)."""
    cached = lattice._cache.get("export_first_pairs")
    if cached is not None:
        return cached
    shape = np.array(lattice.shape)
    ti = lattice.true_indices
    slot_of = {tuple(o): s for s, o in enumerate(lattice.offsets.tolist())}
    ids = bonds_of(lattice).id_table
    ks, qs, bs, lens = [], [], [], []
    for o in itertools.product((-1, 0, 1), repeat=lattice.dim):
        if tuple(o) <= (0,) * lattice.dim:
            continue  # each pair once: the positive lexicographic half
        q = ti + np.array(o)
        ok = np.all((q >= 0) & (q < shape), axis=1)
        kr = np.flatnonzero(ok)
        qr = np.ravel_multi_index(tuple(q[ok].T), lattice.shape)
        s = slot_of.get(tuple(o))
        ks.append(kr)
        qs.append(qr)
        bs.append(ids[kr, s] if s is not None else np.full(kr.size, -1, dtype=np.int64))
        lens.append(np.full(kr.size, np.sqrt(float(np.dot(o, o)))))
    out = (np.concatenate(ks), np.concatenate(qs), np.concatenate(bs), np.concatenate(lens))
    lattice._cache["export_first_pairs"] = out
    return out


def element_dee(lattice: Lattice, positions: np.ndarray, bond_intact: np.ndarray) -> np.ndarray:
    """Half the DEE terms of each element's first-neighbour pairs, ``(n,)`` float64.

    Parameters
    ----------
    positions : (*shape, d) float64
    bond_intact : (m,) bool or 0/1
        Per bond of :func:`bond_cells`; a broken bond's pair does not count.
    """
    x = np.asarray(positions, dtype=float).reshape(-1, lattice.dim)
    k, q, bond, length = _first_neighbour_pairs(lattice)
    live = np.asarray(bond_intact, dtype=bool)
    counts = (bond < 0) | live[np.maximum(bond, 0)]
    dist = np.sqrt(((x[q] - x[k]) ** 2).sum(axis=1))
    term = np.where(counts, (dist - lattice.a_b * length) ** 2 / length**2, 0.0)
    out = np.zeros(lattice.n_true)
    np.add.at(out, k, 0.5 * term)
    np.add.at(out, q, 0.5 * term)
    return out
