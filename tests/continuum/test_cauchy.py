"""Cauchy elasticity: Lamé values, exact assembly, manufactured convergence rates,
patch tests with free boundaries, locking, loads, solvers and the paper problems."""

from __future__ import annotations

import numpy as np
import pytest
from _mms import (
    cauchy_force,
    errors,
    exact,
    slope,
    solenoidal,
    solenoidal_force,
    solenoidal_grad,
    unit_square_problem,
)

from continuum import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
    refinement_study,
    solve_cauchy,
    solve_to_tolerance,
    square_mesh,
)

U = 0.1
CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
LATTICE = np.stack(np.meshgrid(np.arange(12.0), np.arange(12.0), indexing="ij"), -1).reshape(-1, 2)


def opposed_corners(half_width: float = 0.5) -> Problem:
    return Problem(
        CELLS,
        (
            PatchLoad((0.0, 0.0), half_width, (-U, -U)),
            PatchLoad((11.0, 11.0), half_width, (U, U)),
        ),
    )


def vertex() -> Problem:
    return Problem(
        CELLS,
        (PatchLoad((11.0, 11.0), 0.5, (U, U)), EdgeLoad("left"), EdgeLoad("bottom")),
    )


# --- material -----------------------------------------------------------------


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.3, 0.45])
def test_lame_pairs_match_hand_formulas(nu):
    E = 2.5
    lam, mu = Material(young=E, poisson=nu, plane="strain").lame()
    assert mu == pytest.approx(E / (2 * (1 + nu)), rel=1e-14)
    assert lam == pytest.approx(E * nu / ((1 + nu) * (1 - 2 * nu)), rel=1e-14, abs=1e-15)
    lam_s, mu_s = Material(young=E, poisson=nu, plane="stress").lame()
    assert mu_s == pytest.approx(mu, rel=1e-14)
    assert lam_s == pytest.approx(E * nu / (1 - nu**2), rel=1e-14, abs=1e-15)


def test_lame_agrees_with_skfem_12_helpers():
    """skfem 12.0.2: plane_stress(E, nu) *is* the plane-stress Lamé pair (no second mapping)."""
    from skfem.models.elasticity import lame_parameters, plane_stress

    E, nu = 3.0, 0.3
    assert np.allclose(Material(young=E, poisson=nu).lame(), lame_parameters(E, nu), rtol=1e-14)
    assert np.allclose(
        Material(young=E, poisson=nu, plane="stress").lame(), plane_stress(E, nu), rtol=1e-14
    )


@pytest.mark.parametrize("degree", [1, 2])
def test_fast_assembly_equals_skfem_forms(degree):
    from skfem import Basis, asm
    from skfem.models.elasticity import linear_elasticity

    from continuum._assemble import build_basis, elasticity_matrix

    mesh = square_mesh(opposed_corners(), level=0)
    basis = build_basis(mesh, degree)
    K = elasticity_matrix(basis, 0.7, 0.4)
    ref = asm(linear_elasticity(0.7, 0.4), Basis(mesh, basis.elem, intorder=4))
    assert abs(K - ref).max() < 1e-12 * abs(ref).max()


# --- manufactured solutions --------------------------------------------------------


@pytest.mark.parametrize(
    "degree, levels, rates",
    [(1, (1, 2, 3, 4), (2.0, 1.0)), (2, (0, 1, 2, 3), (3.0, 2.0))],
)
@pytest.mark.parametrize("plane, nu", [("strain", 0.0), ("strain", 0.3), ("stress", 0.3)])
def test_manufactured_convergence_rates(degree, levels, rates, plane, nu):
    material = Material(young=1.0, poisson=nu, plane=plane)
    lam, mu = material.lame()
    problem = unit_square_problem()
    h, e0, e1 = [], [], []
    for level in levels:
        mesh = square_mesh(problem, level=level, h0=0.25, grading=False)
        sol = solve_cauchy(
            problem, material, degree=degree, mesh=mesh, body_force=cauchy_force(lam, mu)
        )
        l2, h1 = errors(sol)
        h.append(0.25 / 2**level)
        e0.append(l2)
        e1.append(h1)
    assert abs(slope(h, e0) - rates[0]) < 0.1, (slope(h, e0), e0)
    assert abs(slope(h, e1) - rates[1]) < 0.1, (slope(h, e1), e1)


def test_p1_locks_as_nu_approaches_half_p2_much_less():
    """Plane strain, clamped unit square, divergence-free exact field (the same for every nu).

    Measured (level 2, h = 1/16), H1 errors for nu = 0 / 0.3 / 0.45 / 0.49 / 0.499 / 0.4999:
    P1 2.23 2.26 2.64 4.82 10.6 13.5 (|u|_H1 = 14.0: the P1 field locks to ~0),
    P2 0.159 0.161 0.182 0.362 1.00 1.43.  P2 on this mesh (all diagonals one way,
    clamped sides) locks too, but much later and much less: at nu = 0.499 its error is a
    tenth of P1's.
    """
    problem = unit_square_problem()
    mesh = square_mesh(problem, level=2, h0=0.25, grading=False)
    zero = solve_cauchy(problem, Material(), degree=1, mesh=mesh, body_force=None)
    norm = errors(zero, solenoidal, solenoidal_grad)[1]  # |u|_H1 of the exact field
    rel = {}
    for degree in (1, 2):
        for nu in (0.3, 0.499):
            material = Material(poisson=nu)
            sol = solve_cauchy(
                problem,
                material,
                degree=degree,
                mesh=mesh,
                body_force=solenoidal_force(material.lame()[1]),
            )
            rel[degree, nu] = errors(sol, solenoidal, solenoidal_grad)[1] / norm
    assert rel[1, 0.3] < 0.25 and rel[2, 0.3] < 0.02, rel
    assert rel[1, 0.499] > 0.6, rel  # P1 locked: most of the field lost
    assert rel[1, 0.499] / rel[1, 0.3] > 3.0, rel
    assert rel[2, 0.499] < 0.2 * rel[1, 0.499], rel


# --- free boundaries, loads ------------------------------------------------------------


@pytest.mark.parametrize("degree", [1, 2])
def test_uniaxial_patch_test_is_exact_with_free_sides(degree):
    """nu = 0: clamped left, right edge pulled by d, free top/bottom -> u = (d (x-x0)/L, 0)."""
    dom = Rectangle(0.0, 3.0, -1.0, 1.0)
    d = 0.02
    problem = Problem(dom, (EdgeLoad("left"), EdgeLoad("right", (d, 0.0))))
    sol = solve_cauchy(problem, Material(young=2.0), degree=degree, level=1)
    pts = np.array([[0.3, 0.9], [1.7, -0.2], [2.9, 0.0]])
    expected = np.column_stack((d * pts[:, 0] / 3.0, np.zeros(3)))
    assert np.allclose(sol.evaluate(pts), expected, atol=1e-13)
    assert sol.energy == pytest.approx(0.5 * 2.0 * (d / 3.0) ** 2 * 6.0, rel=1e-10)


def test_single_patch_gives_rigid_translation():
    problem = Problem(CELLS, (PatchLoad((4.0, 7.0), 0.5, (0.03, -0.01)),))
    sol = solve_cauchy(problem, Material(poisson=0.2), degree=2, level=0)
    assert np.allclose(sol.evaluate(LATTICE), [0.03, -0.01], atol=1e-13)
    assert abs(sol.energy) < 1e-14  # round-off of u.K u for a null vector


def test_patch_dofs_hold_exact_translation_including_p2_edges():
    problem = opposed_corners()
    sol = solve_cauchy(problem, Material(), degree=2, level=1)
    inside = np.array([[-0.5, -0.5], [0.5, 0.5], [0.5, -0.2], [0.13, 0.5], [0.25, 0.0]])
    assert np.allclose(sol.evaluate(inside), [-U, -U], atol=1e-14)
    # just outside the patch the field already differs
    assert np.abs(sol.evaluate(np.array([[0.7, 0.7]])) + U).max() > 1e-4


def test_point_load_refused_unless_forced():
    problem = Problem(CELLS, (PointLoad((0.0, 0.0), (-U, -U)), PointLoad((11.0, 11.0), (U, U))))
    with pytest.raises(ContinuumError, match="no mesh limit"):
        solve_cauchy(problem, Material(), level=0)
    with pytest.warns(UserWarning, match="no limit under refinement"):
        sol = solve_cauchy(problem, Material(), level=0, force_point=True)
    assert np.allclose(sol.evaluate(np.array([[11.0, 11.0]])), [U, U], atol=1e-14)


def test_touching_loads_with_different_values_are_rejected():
    problem = Problem(
        CELLS, (PatchLoad((5.0, 5.0), 0.5, (U, 0.0)), PatchLoad((6.0, 5.0), 0.5, (-U, 0.0)))
    )
    with pytest.raises(ContinuumError, match="touch"):
        solve_cauchy(problem, Material(), level=0)


def test_bad_degree_and_solver_are_rejected():
    with pytest.raises(ContinuumError, match="degree"):
        solve_cauchy(opposed_corners(), Material(), degree=3)
    with pytest.raises(ContinuumError, match="solver"):
        solve_cauchy(opposed_corners(), Material(), level=0, solver="magic")


def test_direct_and_amg_agree_and_report_residual_and_condition():
    problem = opposed_corners()
    mesh = square_mesh(problem, level=0)
    a = solve_cauchy(problem, Material(poisson=0.3), mesh=mesh, solver="direct")
    b = solve_cauchy(problem, Material(poisson=0.3), mesh=mesh, solver="amg")
    assert a.info["solver"] == "direct" and b.info["solver"] == "amg-cg"
    assert a.info["residual"] < 1e-12 and b.info["residual"] < 1e-9
    assert a.info["condition"] > 1 and b.info["condition"] > 1
    assert np.abs(a.evaluate(LATTICE) - b.evaluate(LATTICE)).max() < 1e-8 * U


def test_export_vtu_roundtrip(tmp_path):
    import meshio

    sol = solve_cauchy(opposed_corners(), Material(), degree=2, level=0)
    sol.export(tmp_path / "u.vtu")
    back = meshio.read(tmp_path / "u.vtu")
    assert back.cells[0].type == "triangle6"
    pts = back.points[:, :2]
    assert np.allclose(back.point_data["displacement"][:, :2], sol.evaluate(pts), atol=1e-13)


# --- paper problems --------------------------------------------------------------------


def _converges(problem: Problem, material: Material) -> dict:
    """P2 on levels 0-3 of a coarse graded base mesh (h0 = 6, at most 42k DOFs)."""

    def solve(level: int):
        mesh = square_mesh(problem, level=level, h0=6.0)
        return solve_cauchy(problem, material, degree=2, mesh=mesh, condition=False)

    study = refinement_study(
        solve,
        LATTICE,
        levels=(0, 1, 2, 3),
        scale=U,
    )
    est = study["estimate"][:-1]
    # the differences at the 144 lattice nodes decrease at a steady rate
    ratios = [a / b for a, b in zip(est[:-1], est[1:], strict=True)]
    assert all(r > 1.8 for r in ratios), (est, ratios)
    assert max(ratios) / min(ratios) < 2.0, ratios
    return study


@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_opposed_corners_converge_under_refinement(nu):
    study = _converges(opposed_corners(), Material(poisson=nu))
    assert study["estimate"][-2] < 5e-3


def test_vertex_problem_converges_under_refinement():
    _converges(vertex(), Material())


def test_opposed_corners_is_point_symmetric():
    sol = solve_cauchy(opposed_corners(), Material(poisson=0.3), level=1)
    u = sol.evaluate(LATTICE)
    mirrored = sol.evaluate(11.0 - LATTICE)
    assert np.abs(u + mirrored).max() < 1e-12
    swapped = sol.evaluate(LATTICE[:, ::-1])[:, ::-1]  # mirror about y = x
    assert np.abs(u - swapped).max() < 1e-12


def test_error_estimate_is_checked_against_finer_solution():
    problem = opposed_corners()
    material = Material()
    sol = solve_to_tolerance(
        lambda level: solve_cauchy(problem, material, level=level, condition=False),
        LATTICE,
        tolerance=2e-3,
        scale=U,
        max_level=5,
    )
    assert sol.error_estimate <= 2e-3
    finer = solve_cauchy(problem, material, level=sol.level + 1, condition=False)
    true = np.abs(sol.evaluate(LATTICE) - finer.evaluate(LATTICE)).max() / U
    # the estimate (difference to the coarser level) bounds the true error of the finer one
    assert true < sol.error_estimate
    assert true > 0.05 * sol.error_estimate  # and is not vacuous


def test_exact_solution_of_manufactured_problem_is_sane():
    x = np.array([[0.0, 1.0, 0.5], [0.3, 0.0, 1.0]])
    assert np.abs(exact(x)[:, :2]).max() < 1e-15  # vanishes on the boundary


def test_evaluate_in_chunks_equals_one_call(monkeypatch):
    import continuum.solution as solution

    sol = solve_cauchy(opposed_corners(), Material(poisson=0.3), degree=2, level=0)
    whole = sol.evaluate(LATTICE)
    monkeypatch.setattr(solution, "PROBE_CHUNK", 7)  # 144 nodes -> 21 chunks, a ragged last one
    # nodes on shared mesh vertices may be found in another element: equal to round-off
    assert np.allclose(sol.evaluate(LATTICE), whole, rtol=0, atol=1e-13)


def test_nearly_incompressible_direct_solve_keeps_symmetric_fill():
    sol = solve_cauchy(opposed_corners(), Material(poisson=0.49999), degree=2, level=0)
    assert sol.info["residual"] < 1e-10
    assert np.all(np.isfinite(sol.evaluate(LATTICE)))
