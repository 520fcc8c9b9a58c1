"""The default neighbourhood (ball, unit weights) gives the very floats it gave before
neighbourhood variants existed.

``tests/data/discrete_defaults.npz`` holds the results of :func:`reference_runs` made
by the code before the variants were added (see ``tests/data/README.md``); the
scenes use only what that code understood. Regenerate, after a change that is
meant to move the numbers, with ``python tests/discrete/test_defaults_unchanged.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    Still,
    Velocity,
    dee,
    equilibrium,
    simulate,
)
from discrete import Path as PathMotion

DATA = Path(__file__).resolve().parents[1] / "data" / "discrete_defaults.npz"


def _scene(seed: int) -> Model:
    """1D/2D, r = 1..3, fracture, a release, a pseudo-leader, a fictitious leader."""
    rng = np.random.default_rng(500 + seed)
    d = 1 if seed % 4 == 3 else 2
    r = 1 + seed % 3
    shape = (9,) if d == 1 else (6, 5)
    lat = Lattice(shape, order=r, boundary_distance=float(rng.choice([1.0, 1.1])))
    corner = tuple(n - 1 for n in shape)
    groups = (
        LeaderGroup((corner,), Velocity(tuple(rng.uniform(-0.15, 0.15, d)), until=6), release=8),
        LeaderGroup(
            (tuple([-1] + [1] * (d - 1)),),
            PathMotion(((3.0, *rng.uniform(-0.1, 0.1, d)),)),
        ),
    )
    pseudo = ((1,) * d,) if seed % 2 else ()
    frac = Fracture(threshold=float(rng.uniform(1.01, 1.04)), rho=0.9) if seed % 3 else None
    init = Initial("random", amplitude=0.05, seed=seed)
    return Model(lat, initial=init, leaders=groups, pseudo_leaders=pseudo, fracture=frac)


def _held(r: int) -> Model:
    lat = Lattice((7, 6), order=r, boundary_distance=1.1)
    left = tuple(map(tuple, lat.frame("left").tolist()))
    return Model(
        lat,
        initial=Initial("random", amplitude=0.1, seed=r),
        leaders=(LeaderGroup(left, Still()), LeaderGroup(((6, 5),), Velocity((0.3, 0.2), 4))),
        fracture=Fracture(threshold=np.inf, defects=(((2, 2), (3, 2)),)),
    )


def reference_runs() -> dict[str, np.ndarray]:
    out = {}
    for seed in range(8):
        m = _scene(seed)
        res = simulate(m, steps=14, record=("final", "energy"))
        out[f"state{seed}"] = res.state
        out[f"energy{seed}"] = res.energy
        out[f"broken{seed}"] = res.broken
        out[f"broken_step{seed}"] = res.broken_step
        out[f"dee{seed}"] = np.array(
            [dee(m.lattice, res.positions, res.intact, range=n) for n in range(1, m.lattice.r + 1)]
        )
    for r in (1, 2, 3):
        out[f"equilibrium{r}"] = equilibrium(_held(r))
    return out


@pytest.fixture(scope="module")
def stored():
    with np.load(DATA) as f:
        return {k: f[k] for k in f.files}


def test_default_results_match_the_stored_ones(stored):
    """Integer results (broken bonds, steps) exactly; positions and energies to 1e-12
    relative: another CPU or a faster summation order may round differently, but no
    more than that (the kernel agrees with the oracle to about 2e-14)."""
    now = reference_runs()
    assert sorted(now) == sorted(stored)
    for key, want in stored.items():
        assert now[key].shape == want.shape, key
        if np.issubdtype(want.dtype, np.floating):
            scale = max(float(np.max(np.abs(want), initial=0.0)), 1e-300)
            np.testing.assert_allclose(now[key], want, rtol=0, atol=1e-12 * scale, err_msg=key)
        else:
            assert np.array_equal(now[key], want), key


def test_the_stored_runs_break_bonds_and_release():
    with np.load(DATA) as f:
        assert sum(f[f"broken{s}"].shape[0] > 0 for s in range(8)) >= 3


if __name__ == "__main__":  # regenerate the reference file
    np.savez_compressed(sys.argv[1] if len(sys.argv) > 1 else DATA, **reference_runs())
