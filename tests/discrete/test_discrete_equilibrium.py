"""Direct equilibrium == the long-run limit of the time stepping."""

from __future__ import annotations

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    ModelError,
    Path,
    Still,
    Velocity,
    equilibrium,
    simulate,
)


def _vertex(r, a_b):
    lat = Lattice((7, 6), order=r, spacing=1.0, boundary_distance=a_b)
    return Model(
        lat,
        initial=Initial("random", amplitude=0.1, seed=1),
        leaders=(
            LeaderGroup(((6, 5),), Velocity((0.1, 0.08), until=15)),
            LeaderGroup(tuple(map(tuple, lat.frame("left").tolist())), Still()),
        ),
    )


def _uniaxial_with_defect():
    lat = Lattice((6, 5))
    return Model(
        lat,
        leaders=(
            LeaderGroup(tuple(map(tuple, lat.frame("left").tolist())), Still()),
            LeaderGroup(tuple(map(tuple, lat.edge("right").tolist())), Path(((10.0, 0.6, 0.0),))),
        ),
        fracture=Fracture(threshold=np.inf, defects=(((2, 0), (3, 0)), ((2, 0), (3, 1)))),
    )


def _released_and_held():
    lat = Lattice((6, 6), order=2)
    return Model(
        lat,
        leaders=(
            LeaderGroup(((0, 0),), Velocity((-0.1, 0.0), until=5)),
            LeaderGroup(((5, 5),), Velocity((0.2, 0.1), until=10), release=12),
        ),
    )


SCENES = {
    "vertex-fni": lambda: _vertex(1, 1.0),
    "vertex-sni-ab": lambda: _vertex(2, 1.2),
    "uniaxial-defect": _uniaxial_with_defect,
    "released": _released_and_held,
}


@pytest.mark.parametrize("name", SCENES)
def test_direct_equals_long_run_limit(name):
    m = SCENES[name]()
    direct = equilibrium(m)
    run = simulate(m, until_equilibrium=True, tol=1e-13, max_steps=200_000)
    assert run.equilibrium_reached
    np.testing.assert_allclose(run.positions, direct, rtol=0, atol=1e-9)
    assert np.abs(direct - m.x0()).max() > 0.05  # a real deformation


def test_equilibrium_refuses_what_it_cannot_solve():
    lat = Lattice((4, 4))
    moving = LeaderGroup(((3, 3),), Velocity((0.1, 0.0)))  # never stops
    with pytest.raises(ModelError, match="never stops"):
        equilibrium(Model(lat, leaders=(moving,)))
    with pytest.raises(ModelError, match="held"):
        equilibrium(Model(lat, pseudo_leaders=((1, 1),)))
    held = LeaderGroup(((3, 3),), Velocity((0.1, 0.0), until=3))
    with pytest.raises(ModelError, match="fracture"):
        equilibrium(Model(lat, leaders=(held,), fracture=Fracture(threshold=1.5)))
