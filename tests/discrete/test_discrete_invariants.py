"""Invariants of the centroid step (STYLE: tests that prove something), r = 1, 2, a_b != a."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from discrete import Initial, Lattice, LeaderGroup, Model, Path, Still, Velocity, simulate

CASES = [(1, 1.0), (2, 1.0), (1, 1.25), (2, 0.8)]  # (r, a_b) with a = 1


def _scene(r, a_b, c0=None, v=(0.03, -0.02), shape=(6, 5), fict=True):
    lat = Lattice(shape, order=r, spacing=1.0, boundary_distance=a_b)
    init = Initial("random", amplitude=0.1, seed=3) if c0 is None else Initial("file", positions=c0)
    groups = [LeaderGroup(((shape[0] - 1, 2),), Velocity(v, until=7))]
    if fict:
        groups.append(LeaderGroup(((-1, 1), (-1, 2)), Path(((4.0, 0.05, 0.02),))))
    return Model(lat, initial=init, leaders=tuple(groups))


@pytest.mark.parametrize("r, a_b", CASES)
def test_uniform_grid_of_step_ab_is_fixed(r, a_b):
    lat = Lattice((5, 4), order=r, spacing=1.0, boundary_distance=a_b)
    grid = a_b * lat.true_indices.reshape(5, 4, 2).astype(float) + np.array([0.3, -0.7])
    m = Model(
        lat,
        initial=Initial("file", positions=grid),
        leaders=(LeaderGroup(((4, 3),), Still()),),
        pseudo_leaders=((1, 1),),
    )
    res = simulate(m, steps=25)
    np.testing.assert_allclose(res.positions, grid, rtol=0, atol=1e-12)
    if a_b != 1.0:  # the reference grid X = a k is not at rest when a != a_b
        ref = replace(m, initial=Initial())
        assert np.abs(simulate(ref, steps=3).positions - lat.reference()).max() > 1e-3


@pytest.mark.parametrize("r, a_b", CASES)
def test_translation_equivariance(r, a_b):
    m = _scene(r, a_b)
    c0 = m.x0()
    shift = np.array([2.5, -1.25])
    a = simulate(m, steps=15).positions
    b = simulate(replace(m, initial=Initial("file", positions=c0 + shift)), steps=15).positions
    np.testing.assert_allclose(b, a + shift, rtol=0, atol=1e-12)


@pytest.mark.parametrize("r, a_b", CASES)
def test_superposition_in_leader_displacements(r, a_b):
    c0 = _scene(r, a_b).x0()
    v1, v2 = np.array([0.04, 0.01]), np.array([-0.01, 0.05])

    def run(v):
        return simulate(_scene(r, a_b, c0=c0, v=tuple(v)), steps=15).positions

    base = run(np.zeros(2))
    d1, d2, d12 = run(v1) - base, run(v2) - base, run(v1 + v2) - base
    np.testing.assert_allclose(d12, d1 + d2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run(3 * v1) - base, 3 * d1, rtol=0, atol=1e-12)
    assert np.abs(d1).max() > 1e-3  # the leader does move the body


@pytest.mark.parametrize("r, a_b", CASES)
def test_mirror_symmetry(r, a_b):
    # 7 x 5 lattice, leader on the mirror line i = 3 pulled along y: x_{6-i,j} = 6 - x_{i,j}
    lat = Lattice((7, 5), order=r, spacing=1.0, boundary_distance=a_b)
    m = Model(lat, leaders=(LeaderGroup(((3, 4),), Velocity((0.0, 0.06), until=10)),))
    x = simulate(m, steps=20).positions
    np.testing.assert_allclose(x[::-1, :, 0], 6.0 - x[:, :, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x[::-1, :, 1], x[:, :, 1], rtol=0, atol=1e-12)


@pytest.mark.parametrize("r, a_b", CASES)
def test_x_and_y_evolve_independently(r, a_b):
    m = _scene(r, a_b)
    c0 = m.x0()
    other = c0.copy()
    other[..., 1] = np.random.default_rng(9).uniform(-3, 3, other.shape[:-1])
    a = simulate(m, steps=12).positions
    b = simulate(_scene(r, a_b, c0=other, v=(0.03, 0.4)), steps=12).positions
    np.testing.assert_allclose(b[..., 0], a[..., 0], rtol=0, atol=1e-12)
    assert np.abs(b[..., 1] - a[..., 1]).max() > 0.1


def test_an_overflowing_start_is_refused_before_stepping():
    from discrete import Initial, ModelError
    from discrete.model import initial_positions

    lat = Lattice((12, 12))  # |X - c| up to 5.5 a: a factor of 1e308 overflows
    with pytest.raises(ModelError, match="not finite"):
        initial_positions(lat, Initial(kind="scaled", factor=1e308))
    assert np.all(np.isfinite(initial_positions(lat, Initial(kind="scaled", factor=1e300))))
