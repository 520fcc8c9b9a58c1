"""Every ModelError about one scene key carries that key (a reader need not parse messages)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    ModelError,
    Still,
    Velocity,
    equilibrium,
    simulate,
)

LAT = Lattice((4, 4))
BIG = Lattice((12, 12))  # |X - c| up to 5.5 a: a factor of 1e308 overflows
HELD = (LeaderGroup(((0, 0),), Still()),)


def _key(make) -> str | None:
    with pytest.raises(ModelError) as e:
        make()
    return e.value.key


@pytest.mark.parametrize(
    "make, key",
    [
        (lambda: Initial("wavy"), "initial.kind"),
        (lambda: Initial("scaled", factor=math.inf), "initial.factor"),
        (lambda: Initial("random", amplitude=-1.0), "initial.amplitude"),
        (lambda: Initial("file"), "initial.path"),
        (lambda: Model(BIG, Initial("scaled", factor=1e308), HELD).x0(), "initial.factor"),
        (lambda: Model(LAT, Initial("random", amplitude=1e308), HELD).x0(), "initial.amplitude"),
        (
            lambda: Model(LAT, Initial("file", positions=np.zeros((3, 3, 2))), HELD).x0(),
            "initial.path",
        ),
        (lambda: Fracture(threshold=-1.0), "fracture.threshold"),
        (lambda: Fracture(threshold=1.1, rho=-1.0), "fracture.rho"),
        (lambda: Model(LAT, leaders=(LeaderGroup(((9, 9),), Still()),)), "leaders[0]"),
        (lambda: Model(LAT, leaders=(*HELD, LeaderGroup(((0, 0),), Still()))), "leaders[1]"),
        (lambda: Model(LAT, leaders=(LeaderGroup(((0, 0),), Still(1)),)), "leaders[0]"),
        (lambda: Model(LAT, leaders=HELD, pseudo_leaders=((7, 7),)), "run.pseudo_leader"),
        (lambda: Model(LAT, leaders=HELD, pseudo_leaders=((0, 0),)), "run.pseudo_leader"),
        (
            lambda: Model(LAT, leaders=HELD, fracture=Fracture(2.0, defects=(((0, 0), (0, 3)),))),
            "fracture.defects[0]",
        ),
        (lambda: simulate(Model(LAT, leaders=HELD), steps=-1), "run.steps"),
        (lambda: simulate(Model(LAT, leaders=HELD)), "run.steps"),
        (lambda: simulate(Model(LAT, leaders=HELD), steps=1, record=("x",)), "run.record"),
        (lambda: simulate(Model(LAT, leaders=HELD), steps=1, every=0), "run.every"),
        (
            lambda: simulate(Model(LAT, leaders=HELD), until_equilibrium=True, tol=-1.0),
            "run.tol",
        ),
        (
            lambda: simulate(Model(LAT, leaders=HELD), until_equilibrium=True, max_steps=-1),
            "run.max_steps",
        ),
        (
            lambda: equilibrium(Model(LAT, leaders=HELD, fracture=Fracture(1.1))),
            "fracture.threshold",
        ),
        (
            lambda: equilibrium(Model(LAT, leaders=(LeaderGroup(((0, 0),), Velocity((1, 0))),))),
            "leaders[0]",
        ),
        (lambda: Lattice((4, 4), order=2, weights=(1.0, -1.0)), "lattice.weights"),
        (lambda: Lattice((4,), order=3, neighbourhood="ring"), "lattice.neighbourhood"),
    ],
)
def test_model_errors_carry_their_scene_key(make, key):
    assert _key(make) == key


def test_a_model_error_without_a_key_and_across_processes():
    assert _key(lambda: Model(LAT)) is None  # no start at all: not one key's fault
    e = pickle.loads(pickle.dumps(ModelError("bad", key="lattice.weights")))
    assert isinstance(e, ModelError) and e.key == "lattice.weights" and str(e) == "bad"
