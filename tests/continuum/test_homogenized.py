"""Homogenized lattice limit: two decoupled harmonic components."""

from __future__ import annotations

import numpy as np
import pytest
from _mms import errors, laplace_force, slope, unit_square_problem

from continuum import (
    ContinuumError,
    EdgeLoad,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
    refinement_study,
    solve_homogenized,
    square_mesh,
)

U = 0.1
CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
LATTICE = np.stack(np.meshgrid(np.arange(12.0), np.arange(12.0), indexing="ij"), -1).reshape(-1, 2)


@pytest.mark.parametrize(
    "degree, levels, rates",
    [(1, (1, 2, 3, 4), (2.0, 1.0)), (2, (0, 1, 2, 3), (3.0, 2.0))],
)
def test_manufactured_convergence_rates(degree, levels, rates):
    problem = unit_square_problem()
    h, e0, e1 = [], [], []
    for level in levels:
        mesh = square_mesh(problem, level=level, h0=0.25, grading=False)
        sol = solve_homogenized(problem, degree=degree, mesh=mesh, body_force=laplace_force)
        l2, h1 = errors(sol)
        h.append(0.25 / 2**level)
        e0.append(l2)
        e1.append(h1)
    assert abs(slope(h, e0) - rates[0]) < 0.1, (slope(h, e0), e0)
    assert abs(slope(h, e1) - rates[1]) < 0.1, (slope(h, e1), e1)


def test_components_are_decoupled():
    """A pure-x load produces no y displacement anywhere (unlike Cauchy with nu = 0)."""
    problem = Problem(
        CELLS, (PatchLoad((0.0, 0.0), 0.5, (-U, 0.0)), PatchLoad((11.0, 11.0), 0.5, (U, 0.0)))
    )
    sol = solve_homogenized(problem, level=1)
    u = sol.evaluate(LATTICE)
    assert np.abs(u[:, 1]).max() < 1e-14
    assert np.abs(u[:, 0]).max() == pytest.approx(U, rel=1e-12)


@pytest.mark.parametrize("degree", [1, 2])
def test_uniaxial_linear_field_is_exact(degree):
    d = 0.05
    problem = Problem(Rectangle(0.0, 2.0, 0.0, 1.0), (EdgeLoad("left"), EdgeLoad("right", (d, -d))))
    sol = solve_homogenized(problem, degree=degree, level=1)
    pts = np.array([[0.5, 0.5], [1.9, 0.1], [1.0, 1.0]])
    want = np.column_stack((d * pts[:, 0] / 2, -d * pts[:, 0] / 2))
    assert np.allclose(sol.evaluate(pts), want, atol=1e-13)
    assert sol.energy == pytest.approx(0.5 * 2 * (d / 2) ** 2 * 2.0, rel=1e-10)


def test_point_load_refused():
    problem = Problem(CELLS, (PointLoad((0.0, 0.0), (U, U)), EdgeLoad("top")))
    with pytest.raises(ContinuumError, match="homogenized model has no mesh limit"):
        solve_homogenized(problem, level=0)


def test_opposed_corners_converge_and_are_symmetric():
    problem = Problem(
        CELLS, (PatchLoad((0.0, 0.0), 0.5, (-U, -U)), PatchLoad((11.0, 11.0), 0.5, (U, U)))
    )
    study = refinement_study(
        lambda level: solve_homogenized(
            problem, degree=1, mesh=square_mesh(problem, level=level, h0=3.0), condition=False
        ),
        LATTICE,
        levels=(0, 1, 2, 3),
        scale=U,
    )
    est = study["estimate"][:-1]
    ratios = [a / b for a, b in zip(est[:-1], est[1:], strict=True)]
    assert all(r > 1.8 for r in ratios), (est, ratios)
    assert study["rate"] > 0.8  # measured 1.97 (P1, h0 = 3, levels 0-3: 578 .. 33282 DOFs)
    sol = solve_homogenized(problem, level=1)
    u = sol.evaluate(LATTICE)
    assert np.abs(u + sol.evaluate(11.0 - LATTICE)).max() < 1e-12
    # harmonic and decoupled: u_x(x, y) = u_y(y, x)
    assert np.abs(u[:, 0] - sol.evaluate(LATTICE[:, ::-1])[:, 1]).max() < 1e-12
