"""Refinement to a tolerance and the refinement study (continuum/refine.py)."""

from __future__ import annotations

import numpy as np
import pytest

from continuum import (
    ContinuumError,
    Material,
    PatchLoad,
    Problem,
    Rectangle,
    refinement_study,
    solve_cauchy,
    solve_homogenized,
    solve_to_tolerance,
    square_mesh,
)

U = 0.1
CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
LATTICE = np.stack(np.meshgrid(np.arange(12.0), np.arange(12.0), indexing="ij"), -1).reshape(-1, 2)
PROBLEM = Problem(
    CELLS, (PatchLoad((0.0, 0.0), 0.5, (-U, -U)), PatchLoad((11.0, 11.0), 0.5, (U, U)))
)


def _solve(level: int):
    """P1 homogenized on a coarse graded base (h0 = 6): 200, 722, 2738, 10658, 42050 DOFs."""
    return solve_homogenized(PROBLEM, degree=1, mesh=square_mesh(PROBLEM, level=level, h0=6.0))


@pytest.mark.parametrize("tolerance", [2e-2, 6e-3])
def test_refines_until_tolerance_and_estimate_is_honest(tolerance):
    sol = solve_to_tolerance(_solve, LATTICE, tolerance=tolerance, scale=U, max_level=4)
    hist = sol.info["refinement"]
    assert sol.error_estimate <= tolerance
    assert all(est > tolerance for _, _, est in hist[:-1])  # it stopped at the first success
    assert sol.level == hist[-1][0]
    finer = _solve(sol.level + 1)
    true = np.abs(sol.evaluate(LATTICE) - finer.evaluate(LATTICE)).max() / U
    assert 0.05 * sol.error_estimate < true < sol.error_estimate


def test_tighter_tolerance_needs_finer_mesh():
    a = solve_to_tolerance(_solve, LATTICE, tolerance=2e-2, scale=U, max_level=4)
    b = solve_to_tolerance(_solve, LATTICE, tolerance=6e-3, scale=U, max_level=4)
    assert b.level > a.level and b.ndofs > a.ndofs


def test_unreached_tolerance_warns_and_returns_finest():
    with pytest.warns(UserWarning, match="not reached"):
        sol = solve_to_tolerance(_solve, LATTICE, tolerance=1e-9, scale=U, max_level=2)
    assert sol.level == 2 and sol.error_estimate > 1e-9


def test_bad_arguments():
    with pytest.raises(ContinuumError):
        solve_to_tolerance(_solve, LATTICE, tolerance=0.0, scale=U)
    with pytest.raises(ContinuumError):
        refinement_study(_solve, LATTICE, levels=(2, 1), scale=U)


def test_refinement_study_reports_rates_and_timings():
    material = Material()

    def solve(level: int):
        mesh = square_mesh(PROBLEM, level=level, h0=6.0)
        return solve_cauchy(PROBLEM, material, degree=2, mesh=mesh, condition=False)

    study = refinement_study(solve, LATTICE, levels=(0, 1, 2, 3), scale=U)
    assert study["ndofs"] == sorted(study["ndofs"])
    assert study["error_finest"][-1] == 0.0
    assert study["rate"] == pytest.approx(2.0, abs=0.3)  # patch corners: r^(2/3)-type singularity
    assert study["error_richardson"][-1] < study["error_finest"][-2]
    assert set(study["timings"][0]) == {"mesh", "basis", "assembly", "solve"}
