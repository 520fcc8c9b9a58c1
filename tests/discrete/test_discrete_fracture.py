"""Fracture inside the kernel: timing of breaks, irreversibility, defects, SNI."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    Path,
    Still,
    Velocity,
    components,
    simulate,
)
from discrete.oracle import oracle_run


def test_two_element_chain_breaks_exactly_when_the_criterion_says():
    # leader 1 moves +0.1 per step; d_t = x1 - x0 obeys d_t = (d_{t-1} + 1.1) / 2:
    # d = 1.05, 1.075, 1.0875, 1.09375 ... With s_f = 1.08 the bond breaks at step 3.
    lat = Lattice((2,))
    m = Model(
        lat, leaders=(LeaderGroup(((1,),), Velocity((0.1,))),), fracture=Fracture(threshold=1.08)
    )
    for steps in (1, 2):
        assert simulate(m, steps=steps).broken.shape[0] == 0
    res = simulate(m, steps=10)
    assert res.broken.tolist() == [[[0], [1]]]
    assert res.broken_step.tolist() == [3]
    assert res.broken_energy[0] == pytest.approx(0.0875**2, abs=1e-15)
    # after the break, element 0 sees (x_-1 + x0 + rho)/2 = x0: it stays where it was
    assert res.positions[0, 0] == pytest.approx(0.2125, abs=1e-15)
    assert res.split and components(lat, res.intact)[0] == 2


def test_irreversible_even_when_the_distance_comes_back():
    # the leader goes out (breaking at step 3) and then back to its start by step 20
    lat = Lattice((2,))
    motion = Path(((5.0, 0.5), (20.0, 0.0)))
    m = Model(lat, leaders=(LeaderGroup(((1,),), motion),), fracture=Fracture(threshold=1.08))
    res = simulate(m, steps=30)
    assert res.broken_step.tolist() == [3]
    assert abs(res.positions[1, 0] - res.positions[0, 0]) < 1.08  # back under the threshold
    assert not res.intact.any()


def test_two_by_two_stretched_breaks_orthogonal_bonds_at_step_three():
    # right column pulled +0.1 per step; left column x-coordinate u obeys
    # u_{t+1} = (3 (u_t - 1) + 2 u_t + R_t + 2 R_{t+1}) / 8 with R_t = 1 + 0.1 t:
    # u1 = 0.025, u2 = 0.078125, u3 = 0.148828125 -> horizontal lengths 1.075, 1.121875,
    # 1.151171875; diagonals sqrt(1.151171875^2 + 1)/sqrt2 = 1.078 at step 3.
    # s_f = 1.13: both horizontal bonds break at step 3, the diagonals do not.
    lat = Lattice((2, 2))
    lead = LeaderGroup(((1, 0), (1, 1)), Velocity((0.1, 0.0)))
    m = Model(lat, leaders=(lead,), fracture=Fracture(threshold=1.13))
    assert simulate(m, steps=2).broken.shape[0] == 0
    res = simulate(m, steps=3)
    got = sorted(map(tuple, res.broken.reshape(-1, 4).tolist()))
    assert got == [(0, 0, 1, 0), (0, 1, 1, 1)]
    assert res.broken_step.tolist() == [3, 3]
    np.testing.assert_allclose(res.broken_energy, [0.151171875**2] * 2, atol=1e-14)


def test_defects_are_broken_from_the_start():
    # chain of 3, defect 0-1: element 0 sees only its fictitious neighbour and the crack
    # element x0 + rho, so it never moves; without the defect it does
    lat = Lattice((3,))
    lead = (LeaderGroup(((2,),), Velocity((0.05,))),)
    cut = Fracture(threshold=np.inf, defects=(((0,), (1,)),))
    res = simulate(Model(lat, leaders=lead, fracture=cut), steps=20, record=("energy",))
    assert res.positions[0, 0] == 0.0
    assert res.broken.tolist() == [[[0], [1]]] and res.broken_step.tolist() == [0]
    assert res.split
    free = simulate(Model(lat, leaders=lead), steps=20)
    assert free.positions[0, 0] > 0.1
    # with a finite threshold the defect is still there and the kernel agrees with the oracle
    m = Model(lat, leaders=lead, fracture=replace(cut, threshold=1.2))
    np.testing.assert_allclose(
        simulate(m, steps=20).positions, oracle_run(m, 20)["positions"], atol=1e-13
    )


@pytest.mark.parametrize(
    "lam, s_f, expect",
    [
        # ratios |x_k - x_q| / |q - k| under x -> lam x: (1,0),(2,0): lam;
        # (2,1): sqrt(4 lam^2+1)/sqrt5; (1,2): sqrt(lam^2+4)/sqrt5;
        # (1,1),(2,2): sqrt((lam^2+1)/2); (0,1),(0,2): 1
        (1.2, 1.15, {(1, 0), (2, 0), (2, 1), (2, -1)}),  # 1.2, 1.1628 > 1.15 > 1.1045
        (1.2, 1.10, {(1, 0), (2, 0), (2, 1), (2, -1), (1, 1), (1, -1), (2, 2), (2, -2)}),
        (1.2, 1.17, {(1, 0), (2, 0)}),  # only the axial ones, 1.2 > 1.17 > 1.1628
        (1.2, 1.03, None),  # every bond but (0, k): even (1, +-2) at 1.0431 > 1.03
    ],
)
def test_sni_bonds_break_at_their_own_thresholds(lam, s_f, expect):
    lat = Lattice((5, 5), order=2)
    c0 = lat.reference() * np.array([lam, 1.0])
    everyone = tuple(map(tuple, lat.true_indices.tolist()))
    m = Model(
        lat,
        initial=Initial("file", positions=c0),
        leaders=(LeaderGroup(everyone, Still()),),
        fracture=Fracture(threshold=s_f),
    )
    res = simulate(m, steps=1)
    offs = {tuple(int(c) for c in q - k) for k, q in res.broken}
    offs = {o if o > (0, 0) else (-o[0], -o[1]) for o in offs}
    if expect is None:
        expect = {
            (1, 0),
            (2, 0),
            (2, 1),
            (2, -1),
            (1, 1),
            (1, -1),
            (2, 2),
            (2, -2),
            (1, 2),
            (1, -2),
        }
    assert offs == expect
    assert set(res.broken_step.tolist()) == {1}


def _fig14(shape=(10, 8), s_f=1.12, steps=60):
    lat = Lattice(shape)
    mid = shape[0] // 2
    left = LeaderGroup(((mid - 2, 0),), Velocity((-0.03, 0.03), until=40))
    right = LeaderGroup(((mid + 1, 0),), Velocity((0.03, 0.03), until=40))
    return Model(lat, leaders=(left, right), fracture=Fracture(threshold=s_f)), steps


def test_mirror_symmetric_scene_gives_mirror_symmetric_crack():
    m, steps = _fig14()
    res = simulate(m, steps=steps)
    n = m.lattice.shape[0] - 1
    assert res.broken.shape[0] >= 4
    events = {
        (_key(k, q), s) for (k, q), s in zip(res.broken.tolist(), res.broken_step, strict=True)
    }
    mirrored = {(_key((n - k[0], k[1]), (n - q[0], q[1])), s) for ((k, q), s) in events}
    assert events == mirrored
    x = res.positions
    np.testing.assert_allclose(x[::-1, :, 0], n - x[:, :, 0], atol=1e-10)


def _key(k, q):
    k, q = tuple(k), tuple(q)
    return (k, q) if k <= q else (q, k)


def test_reruns_are_bit_identical():
    m, steps = _fig14(s_f=1.1)
    a = simulate(m, steps=steps, record=("energy",))
    b = simulate(m, steps=steps, record=("energy",))
    assert a.broken.shape[0] > 0
    for f in ("positions", "energy", "broken", "broken_step", "broken_energy", "intact", "state"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_energy_history_drops_when_bonds_break():
    m, steps = _fig14(s_f=1.1)
    res = simulate(m, steps=steps, record=("energy",))
    from discrete import dee

    assert res.energy[-1] == pytest.approx(dee(m.lattice, res.positions, res.intact), abs=1e-12)
    assert res.energy[-1] < dee(m.lattice, res.positions)


def test_components_on_constructed_cases():
    lat = Lattice((4, 3))
    full = np.zeros((lat.n_true, lat.n_slots), dtype=bool)
    k, s = lat.bond_slots
    full[k, s] = True
    q = lat.true_rank[lat.true_flat[k] + lat.flat_offsets[s]]
    full[q, lat.n_slots - 1 - s] = True
    assert components(lat, full)[0] == 1
    cut = full.copy()  # sever every bond crossing the line between i = 1 and i = 2
    ti = lat.true_indices
    for kk, ss in zip(k, s, strict=True):
        qq = ti[kk] + lat.offsets[ss]
        if min(ti[kk][0], qq[0]) == 1 and max(ti[kk][0], qq[0]) == 2:
            cut[kk, ss] = False
            cut[lat.true_rank[lat.flat(qq)], lat.n_slots - 1 - ss] = False
    count, labels = components(lat, cut)
    assert count == 2
    assert len(set(labels[ti[:, 0] <= 1])) == 1 and labels[0] != labels[-1]
    assert components(lat, np.zeros_like(full))[0] == lat.n_true
