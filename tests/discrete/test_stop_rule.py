"""When ``until_equilibrium`` may stop: relative to the loads, after the motions and releases."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from discrete import (
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    Path,
    Still,
    Velocity,
    equilibrium,
    load_scale,
    simulate,
)

sim = importlib.import_module("discrete.simulate")


def _vertex_pull(v, n=12, until=100):
    """Left and bottom frames held (one group), the far vertex moved by ``(v, v)`` per step."""
    lat = Lattice((n, n))
    frame = tuple(dict.fromkeys(map(tuple, np.vstack([lat.frame("left"), lat.frame("bottom")]))))
    return Model(
        lat,
        leaders=(
            LeaderGroup(frame, Still()),
            LeaderGroup(((n - 1, n - 1),), Velocity((v, v), until=until)),
        ),
    )


def test_load_scale_is_the_largest_prescribed_displacement():
    assert load_scale(_vertex_pull(0.01)) == pytest.approx(np.sqrt(2.0))
    lat = Lattice((4, 4))
    there_and_back = Path(((10.0, 3.0, 4.0), (20.0, 0.0, 0.0)))  # largest at t = 10, not at the end
    assert load_scale(Model(lat, leaders=(LeaderGroup(((3, 3),), there_and_back),))) == 5.0
    cut = LeaderGroup(((3, 3),), Velocity((0.3, 0.4), until=50), release=10)  # moves until 10 only
    assert load_scale(Model(lat, leaders=(cut,))) == pytest.approx(5.0 * 0.1 * 10)
    still = Model(lat, leaders=(LeaderGroup(((0, 0),), Still()),))
    assert load_scale(still) == 0.0
    shaken = Model(lat, initial=Initial("random", amplitude=0.01, seed=3), pseudo_leaders=((1, 1),))
    assert 0.0 < load_scale(shaken) <= 0.01 * np.sqrt(2)
    assert load_scale(Model(lat, leaders=(LeaderGroup(((3, 3),), Velocity((1e-3, 0.0))),))) == (
        np.inf
    )


@pytest.mark.parametrize("v, rel", [(1e-2, 1e-9), (1e-5, 1e-9), (1e-9, 2e-6)])
def test_tiny_loads_reach_the_direct_equilibrium_relative_to_u(v, rel):
    """Scaled loads stop as close to the direct solve, relative to U, as loads of a spacing.

    The old absolute test (a move <= tol) left the 1e-5 run 2e-8 U and the 1e-9
    run 2e-4 U away. At v = 1e-9 (U = 1.4e-7) the positions, stored absolute at
    up to 11 a, resolve the displacement to about 1e-7 U only: hence its bound.
    """
    m = _vertex_pull(v)
    u = load_scale(m)
    run = simulate(m, until_equilibrium=True, tol=1e-12, max_steps=100_000)
    assert run.equilibrium_reached
    err = np.abs(run.positions - equilibrium(m)).max() / u
    assert err <= rel, (err, run.t)


def test_loads_near_rounding_do_not_stop_while_the_lattice_still_moves():
    """With v = 1e-14 every step moves less than 1e-10: the old test stopped at t = 100."""
    m = _vertex_pull(1e-14)
    run = simulate(m, until_equilibrium=True, tol=1e-10, max_steps=100_000)
    assert run.equilibrium_reached and run.t > 110
    tiny = sim.stop_tolerance(m, 1e-10)
    assert tiny == 2 * np.spacing(11.0 + load_scale(m))  # the rounding floor, not 1e-10
    err = np.abs(run.positions - equilibrium(m)).max() / load_scale(m)
    assert err < 0.05  # rounding-limited: the displacement is ~100 ulps of the positions


def test_loads_of_a_spacing_or_more_keep_tol_as_given():
    lat = Lattice((5, 5), spacing=2.0)
    big = Model(lat, leaders=(LeaderGroup(((4, 4),), Velocity((0.1, 0.0), until=30)),))
    assert sim.stop_tolerance(big, 1e-10) == 1e-10  # U = 3 >= a = 2
    half = Model(lat, leaders=(LeaderGroup(((4, 4),), Velocity((0.1, 0.0), until=5)),))
    assert sim.stop_tolerance(half, 1e-10) == pytest.approx(1e-10 * 0.5 / 2.0)


def test_a_release_long_after_the_lattice_settled_takes_effect():
    """Vertex moved until 5, held, released at 3000: the run must not stop at t = 3000."""
    lat = Lattice((6, 6))
    left = tuple(map(tuple, lat.frame("left").tolist()))
    m = Model(
        lat,
        leaders=(
            LeaderGroup(left, Still()),
            LeaderGroup(((5, 5),), Velocity((0.05 / np.sqrt(2), 0.05 / np.sqrt(2)), until=5),
                        release=3000),
        ),
    )  # fmt: skip
    at_release = simulate(m, steps=3000)
    assert np.linalg.norm(at_release.positions[5, 5] - (5.0, 5.0)) == pytest.approx(0.25)
    run = simulate(m, until_equilibrium=True, tol=1e-12, max_steps=50_000)
    assert run.equilibrium_reached and run.t > 3001
    # released, the vertex is a pseudo-leader: the equilibrium is the reference shape
    np.testing.assert_allclose(run.positions, lat.reference(), rtol=0, atol=1e-9)
    np.testing.assert_allclose(equilibrium(m), lat.reference(), rtol=0, atol=1e-12)
