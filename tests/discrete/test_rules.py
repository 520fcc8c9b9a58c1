"""The model rules callers ask for (release, direct solve, padded leaders, residual).

Expectations are computed by hand from the definitions, not with the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import discrete
from discrete import Fracture, Lattice, LeaderGroup, Model, Still, Velocity
from discrete.rules import (
    direct_possible,
    equilibrium_residual,
    padded_with_leaders,
    prescribed_at,
)


def test_a_released_group_is_prescribed_through_its_release_time():
    g = LeaderGroup(((0, 0),), Velocity((0.1, 0.0)), release=10)
    assert prescribed_at(g, 0) and prescribed_at(g, 9) and prescribed_at(g, 10)
    assert not prescribed_at(g, 10.5) and not prescribed_at(g, 11)
    assert not prescribed_at(g, math.inf)
    held = LeaderGroup(((0, 0),), Velocity((0.1, 0.0)))
    assert prescribed_at(held, 0) and prescribed_at(held, 1e12) and prescribed_at(held, math.inf)


def _chain(release=None, until=None) -> Model:
    """Five elements, a = 1; element 4 pulled at 0.1 per step."""
    lead = LeaderGroup(((4,),), Velocity((0.1,), until=until), release=release)
    return Model(Lattice((5,)), leaders=(LeaderGroup(((0,),), Still(dim=1)), lead))


def test_simulate_holds_a_leader_exactly_while_prescribed_at_says_so():
    # release at 4: C^4 still has x_4 = 4 + 0.4; C^5 is no longer 4 + 0.5
    model = _chain(release=4)
    at4 = discrete.simulate(model, steps=4).positions[4, 0]
    at5 = discrete.simulate(model, steps=5).positions[4, 0]
    assert at4 == pytest.approx(4.4, abs=1e-15)
    assert abs(at5 - (4.0 + 0.1 * 5)) > 1e-3
    # an 'until' before the release: held at 4 + 0.1 * 2 from t = 2 through the release
    model = _chain(release=4, until=2)
    for t in (2, 3, 4):
        assert discrete.simulate(model, steps=t).positions[4, 0] == pytest.approx(4.2, abs=1e-15)
    assert discrete.simulate(model, steps=1).positions[4, 0] == pytest.approx(4.1, abs=1e-15)


def test_direct_solve_only_for_held_leaders_without_fracture_or_pseudo_leaders():
    lat = Lattice((4, 4))
    held = LeaderGroup(((3, 3),), Velocity((0.1, 0.1), until=5))
    assert direct_possible(Model(lat, leaders=(held,)))
    forever = LeaderGroup(((3, 3),), Velocity((0.1, 0.1)))
    assert not direct_possible(Model(lat, leaders=(forever,)))
    released = LeaderGroup(((0, 3),), Velocity((0.1, 0.1), until=5), release=8)
    assert not direct_possible(Model(lat, leaders=(held, released)))
    assert not direct_possible(Model(lat, leaders=(held,), pseudo_leaders=((1, 1),)))
    assert not direct_possible(Model(lat, pseudo_leaders=((1, 1),)))  # no leader holds it
    assert not direct_possible(Model(lat, leaders=(held,), fracture=Fracture(threshold=1.5)))
    # static defects alone keep the equilibrium linear
    defect = Fracture(threshold=math.inf, defects=(((0, 0), (1, 0)),))
    assert direct_possible(Model(lat, leaders=(held,), fracture=defect))


def test_padded_state_puts_fictitious_leaders_at_their_prescribed_place():
    # 1D chain of 3, a = 1, r = 1: fictitious elements -1 and 3; the one at 3 is a leader
    # moving 0.25 per step until 4, so at t = 10 it sits at 3 + 0.25 * 4 = 4.0
    lat = Lattice((3,))
    lead = LeaderGroup(((3,),), Velocity((0.25,), until=4))
    model = Model(lat, leaders=(LeaderGroup(((0,),), Still(dim=1)), lead))
    x = np.array([[0.0], [1.5], [3.0]])
    state = padded_with_leaders(model, x, 10)
    f_left, f_right = lat.flat((-1,)), lat.flat((3,))
    assert state[f_right, 0] == 4.0
    assert state[f_left, 0] == -1.0  # follows its owner: x_0 - a_b
    np.testing.assert_array_equal(state[lat.true_flat], x)
    # released at 6: at t = 10 it follows its owner, x_2 + a_b = 2.5 + 1
    gone = Model(lat, leaders=(model.leaders[0], LeaderGroup(lead.indices, lead.motion, 6)))
    assert padded_with_leaders(gone, np.array([[0.0], [1.0], [2.5]]), 10)[f_right, 0] == 3.5


def test_residual_is_the_distance_to_the_weighted_centroid():
    # 1D, r = 2, weights (1, 0.5): slots -2, -1, +1, +2 weigh 0.5, 1, 1, 0.5 (sum 3);
    # the fictitious elements follow their owners: x_-2 = -2, x_-1 = -1, x_5 = 5, x_6 = 6
    lat = Lattice((5,), order=2, weights=(1.0, 0.5))
    model = Model(lat, leaders=(LeaderGroup(((0,),), Still(dim=1)),))
    x = np.array([[0.0], [1.0], [2.3], [3.0], [4.0]])
    state = lat.pad(x)
    # element 1: (0.5 * -1 + 0 + 2.3 + 0.5 * 3) / 3 = 1.1      (plain mean: 1.075)
    # element 2: (0.5 * 0 + 1 + 3 + 0.5 * 4) / 3 = 2.0, 0.3 away (plain mean: 2.0)
    # element 3: (0.5 * 1 + 2.3 + 4 + 0.5 * 5) / 3 = 3.1      (plain mean: 3.075)
    # element 4: (0.5 * 2.3 + 3 + 5 + 0.5 * 6) / 3 = 4.05     (plain mean: 4.075)
    c = discrete.centroids(model, state)
    np.testing.assert_allclose(c[1:, 0], [1.1, 2.0, 3.1, 4.05], rtol=0, atol=1e-15)
    assert equilibrium_residual(model, state) == pytest.approx(0.3, abs=1e-15)


def test_residual_skips_elements_prescribed_at_the_time_asked():
    # chain of 3, r = 1: x = (0, 1, 3), x_3 = x_2 + 1 = 4; element 0 is still, element 2 a
    # leader released at 5. Centroids: element 1 (0 + 3) / 2 = 1.5, element 2 (1 + 4) / 2 = 2.5
    lat = Lattice((3,))
    lead = LeaderGroup(((2,),), Velocity((1.0,), until=1), release=5)
    model = Model(lat, leaders=(LeaderGroup(((0,),), Still(dim=1)), lead))
    state = lat.pad(np.array([[0.0], [1.0], [3.0]]))
    assert equilibrium_residual(model, state, time=5) == pytest.approx(0.5, abs=1e-15)
    assert equilibrium_residual(model, state, time=6) == pytest.approx(0.5, abs=1e-15)
    # element 1 at its centroid: nothing free is off at t = 5; after the release element 2
    # is free and 3 - (1.5 + 4) / 2 = 0.25 away
    state[lat.flat((1,))] = 1.5
    assert equilibrium_residual(model, state, time=5) == 0.0
    assert equilibrium_residual(model, state, time=6) == pytest.approx(0.25, abs=1e-15)
    every = Model(lat, leaders=(LeaderGroup(((0,), (1,), (2,)), Still(dim=1)),))
    assert equilibrium_residual(every, state) == 0.0


def test_weighted_direct_equilibrium_has_zero_residual():
    """The direct solve uses the weighted rule; an unweighted residual would not vanish."""
    lat = Lattice((7, 6), order=2, weights=(1.0, 0.3))
    lead = LeaderGroup(((6, 5),), Velocity((0.05, 0.02), until=10))
    model = Model(lat, leaders=(LeaderGroup(((0, 0),), Still()), lead))
    x = discrete.equilibrium(model)
    state = padded_with_leaders(model, x, 10)
    assert equilibrium_residual(model, state, time=10) < 1e-12
    k = lat.true_flat
    plain = np.linalg.norm(state[k[:, None] + lat.flat_offsets].mean(axis=1) - state[k], axis=1)
    assert plain.max() > 1e-4
