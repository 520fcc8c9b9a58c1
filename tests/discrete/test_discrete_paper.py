"""The paper's claims about the bare model: appendix (1D), Fig 6 (release), Fig 7 (rate)."""

from __future__ import annotations

import numpy as np
import pytest

from discrete import Initial, Lattice, LeaderGroup, Model, Velocity, dee, equilibrium, simulate
from discrete.oracle import oracle_dee, oracle_run


def _chain(pseudo, r=1, n=10, amp=0.3, seed=4):
    lat = Lattice((n,), order=r)
    return Model(
        lat, initial=Initial("random", amplitude=amp, seed=seed), pseudo_leaders=((pseudo,),)
    )


@pytest.mark.parametrize("pseudo", [0, 4, 9])
def test_1d_dee_never_increases_over_any_virtual_step(pseudo):
    m = _chain(pseudo)
    r, n = m.lattice.r, m.lattice.shape[0]
    seen = []

    def hook(padded):
        seen.append(oracle_dee(padded[r : r + n], m.lattice.a_b))

    oracle_run(m, 25, hook=hook)
    e = np.array([oracle_dee(m.x0(), 1.0), *seen])
    assert len(e) > 25 * 3
    assert np.all(np.diff(e) <= 1e-13), np.diff(e).max()
    assert e[-1] < 0.2 * e[0]


def test_limit_is_independent_of_the_pseudo_leader_up_to_translation():
    shapes = []
    for p in (0, 3, 7, 9):
        res = simulate(_chain(p), until_equilibrium=True, tol=1e-14, max_steps=200_000)
        assert res.equilibrium_reached
        x = res.positions[:, 0]
        shapes.append(x - x.mean())
    for s in shapes[1:]:
        np.testing.assert_allclose(s, shapes[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(np.diff(shapes[0]), 1.0, atol=1e-10)  # DEE = 0: step a_b


def test_2d_pseudo_leader_independence_measured():
    """2D has no proof (paper Sect. 2); we measure the spread of the limit shapes."""
    lat = Lattice((8, 8))
    finals = []
    for p in ((4, 4), (0, 0), (7, 2)):
        m = Model(lat, initial=Initial("random", amplitude=0.2, seed=2), pseudo_leaders=(p,))
        res = simulate(m, until_equilibrium=True, tol=1e-13, max_steps=200_000, record=("energy",))
        assert res.equilibrium_reached and res.energy[-1] < 1e-18
        x = res.positions.reshape(-1, 2)
        finals.append(x - x.mean(axis=0))
    spread = max(np.abs(f - finals[0]).max() for f in finals[1:])
    print(f"\n2D pseudo-leader independence: max |shape difference| = {spread:.3e}")
    # measured 1.5e-12 at tol 1e-13 (8x8, amplitude 0.2): the 2D limit does not depend on it
    assert spread < 1e-8


def test_released_vertex_returns_to_the_undeformed_shape_not_instantly():
    lat = Lattice((8, 8))
    lead = LeaderGroup(((7, 7),), Velocity((0.02, 0.02)), release=50)  # Fig 6
    m = Model(lat, leaders=(lead,))
    res = simulate(m, steps=4000, record=("energy", "trajectory"))
    e = res.energy
    ref = lat.reference() - lat.reference().reshape(-1, 2).mean(axis=0)

    def shape_error(x):  # distance from the undeformed shape, translation removed
        return np.abs(x - x.reshape(-1, 2).mean(axis=0) - ref).max()

    dev = [shape_error(res.trajectory[t]) for t in (50, 51, 55, 4000)]
    assert dev[0] > 0.5 and e[50] > 1e-3
    assert dev[1] > 0.5 * dev[0] and dev[2] > 0.2 * dev[0]  # not instantly (Fig 6)
    assert dev[3] < 1e-8 and e[-1] < 1e-12 * e[50]  # but all the way back, DEE -> 0
    assert dee(lat, res.positions) == pytest.approx(e[-1], abs=1e-15)


def test_fig7_rate_dependence():
    """Fig 7: one vertex displacement (10 a per axis) imposed in 10 or in 10,000 steps.

    Nothing else is held, so the quasi-static limit is the lattice carried along
    rigidly (the reference shifted by the vertex displacement, DEE 0). The slow
    run stays near it; the fast one leaves the far side of the lattice behind.
    """
    lat = Lattice((12, 12))
    fast = Model(lat, leaders=(LeaderGroup(((11, 11),), Velocity((1.0, 1.0), until=10)),))
    slow = Model(lat, leaders=(LeaderGroup(((11, 11),), Velocity((1e-3, 1e-3), until=10_000)),))
    a = simulate(fast, steps=10).positions
    b = simulate(slow, steps=10_000).positions
    rigid = lat.reference() + 10.0
    np.testing.assert_allclose(equilibrium(slow), rigid, rtol=0, atol=1e-9)
    slow_lag, fast_lag = np.abs(b - rigid).max(), np.abs(a - rigid).max()
    print(f"\nFig 7: max lag behind the rigid shift: slow {slow_lag:.3f}, fast {fast_lag:.3f}")
    # measured 0.437 and 9.9999 (of 10): the far corner barely moves in the fast run
    assert slow_lag < 0.1 * 10.0 < 0.5 * 10.0 < fast_lag
    assert np.abs(a - b).max() > 1.0
    assert dee(lat, b) < 1e-2 * dee(lat, a)  # measured 0.227 against 231.5
