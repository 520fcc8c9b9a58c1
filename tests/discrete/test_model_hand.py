"""Model defaults and leader motions, checked by hand rather than against the oracle.

The oracle reads ``Model``, ``x0()`` and the motions through the same code as the
kernel, so a wrong default or an off-by-one at a motion's end would pass every
kernel-vs-oracle test. Every expected number here is worked out in the comments.
"""

from __future__ import annotations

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
    simulate,
)


def test_lattice_and_model_defaults():
    lat = Lattice((4, 3))
    assert (lat.r, lat.spacing, lat.a_b, lat.neighbourhood) == (1, 1.0, 1.0, "ball")
    assert Lattice((4,), spacing=2.5).a_b == 2.5  # a_b defaults to the spacing a
    m = Model(Lattice((4,), spacing=1.0, boundary_distance=0.8), leaders=(_still0(1),))
    assert m.initial == Initial() and m.initial.kind == "reference"
    assert m.fracture is None and not m.fracture_active
    g = LeaderGroup(((0,),), Velocity((0.1,)))
    assert g.release is None and g.motion.until is None and g.motion.end_time == np.inf


def test_default_rho_is_a_b_not_the_spacing():
    lat = Lattice((3,), spacing=1.0, boundary_distance=0.8)
    frac = Fracture(threshold=np.inf, defects=(((1,), (2,)),))
    assert frac.rho is None
    m = Model(lat, leaders=(_still0(1),), fracture=frac)
    assert m.rho == 0.8
    assert Model(lat, leaders=(_still0(1),), fracture=Fracture(1.5, rho=0.3)).rho == 0.3
    # one step from X = (0, 1, 2); element 0 held; the bond 1-2 is broken, so each of
    # 1 and 2 sees the crack fictitious element x_k + rho (q - k) in the other's place:
    #   x1 = (x0 + (x1 + rho)) / 2          = (0 + 1 + 0.8) / 2   = 0.9
    #   x2 = ((x2 - rho) + (x2 + a_b)) / 2  = (1.2 + 2.8) / 2     = 2.0
    # (rho = a = 1 would give 1.0 and 1.9)
    res = simulate(m, steps=1)
    np.testing.assert_allclose(res.positions[:, 0], [0.0, 0.9, 2.0], rtol=0, atol=1e-15)


def test_fictitious_elements_start_at_owner_plus_a_b():
    lat = Lattice((3,), spacing=1.0, boundary_distance=0.8)
    m = Model(lat, leaders=(_still0(1),))
    res = simulate(m, steps=0)
    # padded order -1, 0, 1, 2, 3: the frame sits a_b = 0.8 beyond the ends
    np.testing.assert_allclose(res.state[:, 0], [-0.8, 0.0, 1.0, 2.0, 2.8], rtol=0, atol=0)
    lat2 = Lattice((2, 2), spacing=2.0, boundary_distance=1.5)
    x = lat2.pad(lat2.reference())
    corner = lat2.flat((-1, -1))
    np.testing.assert_allclose(x[corner], [-1.5, -1.5], rtol=0, atol=0)
    np.testing.assert_allclose(x[lat2.flat((2, 0))], [2.0 + 1.5, 0.0], rtol=0, atol=0)


@pytest.mark.parametrize(
    "motion, want",
    [
        # u(t) = v min(t, until), v = (0.5, -0.25), until = 4
        (Velocity((0.5, -0.25), until=4), {3: (1.5, -0.75), 4: (2.0, -1.0), 5: (2.0, -1.0)}),
        # a fractional until: u(4) = 0.5 * 3.5 = 1.75 is reached at t = 4 already
        (
            Velocity((0.5, -0.25), until=3.5),
            {3: (1.5, -0.75), 4: (1.75, -0.875), 5: (1.75, -0.875)},
        ),
        # from u(0) = 0 to (1, 0) at t = 2, then to (1, 2) at t = 6, then held
        (
            Path(((2.0, 1.0, 0.0), (6.0, 1.0, 2.0))),
            {1: (0.5, 0.0), 2: (1.0, 0.0), 5: (1.0, 1.5), 6: (1.0, 2.0), 7: (1.0, 2.0)},
        ),
        (Still(), {0: (0.0, 0.0), 9: (0.0, 0.0)}),
    ],
    ids=["velocity", "velocity-fractional", "path", "still"],
)
def test_leader_positions_around_the_end_of_the_motion(motion, want):
    times = np.array(sorted(want))
    np.testing.assert_allclose(
        motion.displacement(times), [want[t] for t in times], rtol=0, atol=1e-15
    )
    # the same numbers as positions of the leader in a run (reference start, X = (2, 2))
    lat = Lattice((3, 3))
    m = Model(lat, leaders=(LeaderGroup(((2, 2),), motion),))
    res = simulate(m, steps=int(times.max()) + 1, record=("trajectory",))
    for t in times:
        got = res.trajectory[res.trajectory_steps.tolist().index(t), 2, 2]
        np.testing.assert_allclose(got, np.add((2.0, 2.0), want[t]), rtol=0, atol=1e-15)


def test_end_times():
    assert Velocity((0.5, 0.0), until=4).end_time == 4.0
    assert Velocity((0.0, 0.0)).end_time == 0.0  # no speed: never moves
    assert Path(((2.0, 1.0, 0.0), (6.0, 1.0, 2.0))).end_time == 6.0
    assert Still().end_time == 0.0


def test_a_release_acts_from_the_next_step():
    """Chain of 3, element 0 held, element 2 moved +0.1 per step and released at 2.

    With a_b = 0.8 (fictitious 3 at x2 + 0.8):
      t=1: x2 = 2.1 (prescribed), x1 = (0 + 2.1) / 2 = 1.05
      t=2: x2 = 2.2 (prescribed through C^2), x1 = 1.1
      t=3: x2 is a pseudo-leader, moved first from C^2: (1.1 + (2.2 + 0.8)) / 2 = 2.05,
           then x1 = (0 + 2.05) / 2 = 1.025
    """
    lat = Lattice((3,), spacing=1.0, boundary_distance=0.8)
    m = Model(lat, leaders=(_still0(1), LeaderGroup(((2,),), Velocity((0.1,)), release=2)))
    res = simulate(m, steps=3, record=("trajectory",))
    want = [[0.0, 1.0, 2.0], [0.0, 1.05, 2.1], [0.0, 1.1, 2.2], [0.0, 1.025, 2.05]]
    np.testing.assert_allclose(res.trajectory[..., 0], want, rtol=0, atol=1e-15)


def _still0(d):
    return LeaderGroup(((0,) * d,), Still(dim=d))
