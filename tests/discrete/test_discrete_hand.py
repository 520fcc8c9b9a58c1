"""Hand-computed steps of the centroid model (one time step), worked out in the comments."""

from __future__ import annotations

import numpy as np
import pytest

from discrete import Lattice, LeaderGroup, Model, Velocity, simulate
from discrete.oracle import oracle_run


def _both(model, steps):
    return simulate(model, steps=steps).positions, oracle_run(model, steps)["positions"]


def test_chain_of_four_two_steps():
    # x = [0, 1, 2, 3], fictitious x_-1 = -1, x_4 = 4; leader 3 moves +0.1 per step.
    # Frames from the leader: 2 -> 1, 1 -> 2, 0 -> 3.
    # step 1: x3 = 3.1; x2 = (1 + 3.1)/2 = 2.05; x1 = (0 + 2.05)/2 = 1.025;
    #         x0 = (-1 + 1.025)/2 = 0.0125; then x_-1 = x0 - 1 = -0.9875.
    # step 2: x3 = 3.2; x2 = (1.025 + 3.2)/2 = 2.1125; x1 = (0.0125 + 2.1125)/2 = 1.0625;
    #         x0 = (-0.9875 + 1.0625)/2 = 0.0375.
    m = Model(Lattice((4,)), leaders=(LeaderGroup(((3,),), Velocity((0.1,))),))
    for steps, want in ((1, [0.0125, 1.025, 2.05, 3.1]), (2, [0.0375, 1.0625, 2.1125, 3.2])):
        k, o = _both(m, steps)
        np.testing.assert_allclose(k[:, 0], want, rtol=0, atol=1e-14)
        np.testing.assert_allclose(o[:, 0], want, rtol=0, atol=1e-14)


def test_two_by_two_two_steps():
    # Leader (1,1) moves (0.1, 0) per step; (0,0), (0,1), (1,0) are all frame 1, so they
    # move simultaneously from V_0. x-coordinates only (y stays on the reference grid).
    # step 1 (fictitious still at C^0: x_f = f_i):
    #   (0,0): [-1,-1,-1, 0, 0, 1, 1, 1.1]/8      = 0.1/8 = 0.0125
    #   (0,1): [-1,-1,-1, 0, 0(f), 1, 1.1, 1(f)]/8 = 0.0125
    #   (1,0): [0,0,0, 1(f), 1.1, 2,2,2]/8         = 8.1/8 = 1.0125
    # step 2 (fictitious follow their owners of C^1; leader x = 1.2):
    #   (0,0): [3 x -0.9875, 0.0125, 0.0125, 1.0125, 1.0125, 1.2]/8 = 0.2875/8 = 0.0359375
    #   (0,1): [3 x -0.9875, 0.0125, 0.0125, 1.0125, 1.2, 1.1]/8     = 0.375/8  = 0.046875
    #   (1,0): [3 x 0.0125, 1.0125, 1.2, 2.0125, 2.0125, 2.1]/8      = 8.375/8  = 1.046875
    m = Model(Lattice((2, 2)), leaders=(LeaderGroup(((1, 1),), Velocity((0.1, 0.0))),))
    cases = {
        1: [[0.0125, 0.0125], [1.0125, 1.1]],
        2: [[0.0359375, 0.046875], [1.046875, 1.2]],
    }
    for steps, want in cases.items():
        for x in _both(m, steps):
            np.testing.assert_allclose(x[..., 0], want, rtol=0, atol=1e-14)
            np.testing.assert_allclose(x[..., 1], [[0, 1], [0, 1]], rtol=0, atol=1e-14)


def test_three_by_three_one_step_two_frames():
    # Leader (0,0) moves (0.3, 0). Frame 1 = (1,0), (0,1), (1,1); frame 2 = the rest.
    # frame 1 from V_0 (x-coordinates, fictitious at C^0):
    #   (1,0): [0, 0.3, 0, 1, 1, 2, 2, 2]/8   = 8.3/8 = 1.0375
    #   (0,1): [-1,-1,-1, 0.3, 0, 1, 1, 1]/8  = 0.3/8 = 0.0375
    #   (1,1): [0.3, 0, 0, 1, 1, 2, 2, 2]/8   = 8.3/8 = 1.0375
    # frame 2 from V_1:
    #   (2,0): [1(f), 1.0375, 1.0375, 2, 2, 3, 3, 3]/8 = 16.075/8 = 2.009375
    #   (2,1): [1.0375, 1.0375, 1, 2, 2, 3, 3, 3]/8   = 2.009375
    #   (2,2): [1.0375, 1, 1(f), 2, 2(f), 3, 3, 3]/8  = 16.0375/8 = 2.0046875
    #   (0,2): [-1,-1,-1, 0.0375, 0(f), 1.0375, 1, 1(f)]/8 = 0.075/8 = 0.009375
    #   (1,2): [0.0375, 0, 0(f), 1.0375, 1(f), 2, 2, 2(f)]/8 = 8.075/8 = 1.009375
    m = Model(Lattice((3, 3)), leaders=(LeaderGroup(((0, 0),), Velocity((0.3, 0.0))),))
    want = [
        [0.3, 0.0375, 0.009375],
        [1.0375, 1.0375, 1.009375],
        [2.009375, 2.009375, 2.0046875],
    ]
    for x in _both(m, 1):
        np.testing.assert_allclose(x[..., 0], want, rtol=0, atol=1e-14)


def test_pseudo_leader_moves_from_current_configuration():
    # Chain of 3, no leader, pseudo-leader 1, C^0 x = [0, 1.5, 2] (file start).
    # V_0: x1 = (0 + 2)/2 = 1.0 from C^t; frame 1: x0 = (-1 + 1)/2 = 0, x2 = (1 + 3)/2 = 2.
    from discrete import Initial

    c0 = np.array([[0.0], [1.5], [2.0]])
    m = Model(Lattice((3,)), initial=Initial("file", positions=c0), pseudo_leaders=((1,),))
    for x in _both(m, 1):
        np.testing.assert_allclose(x[:, 0], [0.0, 1.0, 2.0], atol=1e-15)


@pytest.mark.parametrize("bad", [{"steps": -1}, {"steps": None}, {"steps": 3, "every": 0}])
def test_bad_arguments(bad):
    from discrete import ModelError

    m = Model(Lattice((3,)), leaders=(LeaderGroup(((0,),), Velocity((0.1,))),))
    with pytest.raises(ModelError):
        simulate(m, **bad)
