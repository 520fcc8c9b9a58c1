"""DEE (paper eq. 2), its range-r variant and the per-bond terms."""

from __future__ import annotations

import numpy as np
import pytest

from discrete import Lattice, bond_energies, dee
from discrete.oracle import oracle_dee


def test_eq2_by_hand_on_a_stretched_square():
    # 2x2, x stretched by 1.1: two orthogonal bonds (1.1 - 1)^2, two of length 1: 0,
    # two diagonals (sqrt(1.21 + 1) - sqrt2)^2 / 2
    lat = Lattice((2, 2))
    x = lat.reference() * np.array([1.1, 1.0])
    want = 2 * 0.1**2 + 2 * (np.sqrt(2.21) - np.sqrt(2)) ** 2 / 2
    assert dee(lat, x) == pytest.approx(want, abs=1e-15)


def test_range_variant_and_bond_terms():
    lat = Lattice((5, 4), order=2, boundary_distance=1.1)
    x = lat.reference() + np.random.default_rng(0).uniform(-0.2, 0.2, (5, 4, 2))
    k, s, e = bond_energies(lat, x)
    assert k.shape == s.shape == e.shape == (lat.bond_slots[0].size,)
    cheb1 = lat.slot_chebyshev[s] == 1
    assert dee(lat, x) == pytest.approx(e[cheb1].sum(), rel=1e-13)
    assert dee(lat, x, range=2) == pytest.approx(e.sum(), rel=1e-13)
    assert dee(lat, x) == pytest.approx(oracle_dee(x, 1.1), rel=1e-13)
    # a bond table with one first-neighbour bond cut removes exactly its term
    intact = np.zeros((lat.n_true, lat.n_slots), dtype=bool)
    q = lat.true_rank[lat.true_flat[k] + lat.flat_offsets[s]]
    intact[k, s] = intact[q, lat.n_slots - 1 - s] = True
    b = int(np.flatnonzero(cheb1)[3])
    intact[k[b], s[b]] = intact[q[b], lat.n_slots - 1 - s[b]] = False
    assert dee(lat, x, intact) == pytest.approx(dee(lat, x) - e[b], rel=1e-13)
    assert dee(lat, lat.reference() * 1.1) == pytest.approx(0.0, abs=1e-25)  # step a_b: rest
