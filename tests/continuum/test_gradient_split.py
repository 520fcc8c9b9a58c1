"""Split one-length stiffness ``K0 + l^2 K1``, its one-entry memo, and ``condition=False``."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import MeshTri

import continuum
import continuum._gradient_assembly as assembly
import continuum.gradient as gradient
from continuum._gradient_assembly import lame_split_stiffness
from continuum._gradient_mesh import new_basis
from continuum.gradient import (
    clear_stiffness_memo,
    gradient_stiffness,
    one_length_constants,
    solve_gradient,
)
from continuum.problem import ContinuumError, EdgeLoad, Material, PatchLoad, Problem, Rectangle

DOM = Rectangle(0.0, 2.0, 0.0, 1.0)
PROB = Problem(DOM, (EdgeLoad("left", clamped=True), EdgeLoad("right", (0.1, 0.05))))


def tensor_mesh(dom: Rectangle, nx: int, ny: int) -> MeshTri:
    return MeshTri.init_tensor(
        np.linspace(dom.x0, dom.x1, nx + 1), np.linspace(dom.y0, dom.y1, ny + 1)
    )


def moved_mesh(mesh: MeshTri) -> MeshTri:
    """Same topology and array shapes, other node positions (corners and sides kept)."""
    p = mesh.p.copy()
    p[0] = DOM.x1 * (p[0] / DOM.x1) ** 1.5
    return MeshTri(p, mesh.t)


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.fixture(autouse=True)
def _no_memo():
    clear_stiffness_memo()
    yield
    clear_stiffness_memo()


def test_split_parts_reassemble_the_one_matrix_stiffness():
    mesh = tensor_mesh(Rectangle(-0.5, 0.5, -0.4, 0.4), 4, 3)
    mat = Material(young=2.0, poisson=0.3, length=0.2)
    K0, K1 = lame_split_stiffness(new_basis(mesh, 1), mat)
    assert np.shares_memory(K0.indices, K1.indices)
    assert np.array_equal(K0.indptr, K1.indptr)
    for length in (0.2, 1.7):
        K, _ = gradient_stiffness(new_basis(mesh, 1), mat, length=length)
        Ks = K0 + length**2 * K1
        assert sp.linalg.norm(Ks - K) < 1e-12 * sp.linalg.norm(K), length
        assert np.array_equal(K.indptr, K0.indptr) and np.array_equal(K.indices, K0.indices)
    # K1 is not negligible: the split is checked on a length-dependent stiffness
    K_local, _ = gradient_stiffness(new_basis(mesh, 1), mat, length=0.0)
    assert sp.linalg.norm(K0 - K_local) < 1e-14 * sp.linalg.norm(K_local)
    assert sp.linalg.norm(K1) > 1e-2 * sp.linalg.norm(K0)


def test_memo_hit_equals_cold_solve(monkeypatch):
    calls = []

    def counted(*args, **kw):
        calls.append(1)
        return lame_split_stiffness(*args, **kw)

    monkeypatch.setattr(assembly, "lame_split_stiffness", counted)
    mesh = tensor_mesh(DOM, 4, 2)
    a = Material(young=1.0, poisson=0.25, length=0.3)
    b = Material(young=1.0, poisson=0.25, length=0.8)
    first = solve_gradient(PROB, a, mesh=mesh)
    hit = solve_gradient(PROB, b, mesh=mesh)
    assert first.info["stiffness_memo"] is False
    assert hit.info["stiffness_memo"] is True
    assert len(calls) == 1  # the hit assembled nothing
    clear_stiffness_memo()
    cold = solve_gradient(PROB, b, mesh=mesh)
    assert cold.info["stiffness_memo"] is False
    assert rel(hit.u, cold.u) < 1e-12
    assert rel(first.u, cold.u) > 1e-3  # the length does change the solution
    assert abs(hit.energy - cold.energy) < 1e-12 * abs(cold.energy)


@pytest.mark.parametrize(
    "base, other, other_mesh",
    [
        ((1.0, 0.25), (1.0, 0.25), True),  # same shapes, moved nodes
        ((1.0, 0.25), (1.0, 0.1), False),  # other lam and mu
        ((1.0, 0.0), (3.0, 0.0), False),  # lam = 0 in both: other mu only
        ((1.0, 0.0), (1.25, 0.25), False),  # mu = 0.5 in both: other lam only
    ],
)
def test_memo_is_not_served_to_another_mesh_or_material(base, other, other_mesh):
    mesh = tensor_mesh(DOM, 4, 2)
    mat = Material(young=base[0], poisson=base[1], length=0.3)
    other_mat = Material(young=other[0], poisson=other[1], length=0.8)
    if not other_mesh:
        (lam, mu), (lam2, mu2) = mat.lame(), other_mat.lame()
        assert (lam, mu) != (lam2, mu2)
    solve_gradient(PROB, mat, mesh=mesh)
    assert solve_gradient(PROB, mat, mesh=mesh).info["stiffness_memo"] is True
    mesh2 = moved_mesh(mesh) if other_mesh else mesh
    after = solve_gradient(PROB, other_mat, mesh=mesh2)
    assert after.info["stiffness_memo"] is False
    clear_stiffness_memo()
    cold = solve_gradient(PROB, other_mat, mesh=mesh2)
    assert rel(after.u, cold.u) < 1e-12
    assert abs(after.energy - cold.energy) < 1e-12 * cold.energy
    # what a wrongly served memo would give: the memoised mesh and material at this length
    # (prescribed displacements: a scaled Lamé pair shows in the energy only)
    served = solve_gradient(PROB, Material(young=base[0], poisson=base[1], length=0.8), mesh=mesh)
    assert max(rel(served.u, cold.u), abs(served.energy / cold.energy - 1)) > 1e-3


def test_other_quadrature_or_basis_misses_the_memo():
    mesh = tensor_mesh(DOM, 4, 2)
    mat = Material(young=1.0, poisson=0.25, length=0.3)
    solve_gradient(PROB, mat, mesh=mesh)
    assert solve_gradient(PROB, mat, mesh=mesh, intorder=6).info["stiffness_memo"] is False
    glob = [solve_gradient(PROB, mat, mesh=mesh, local_monomials=False) for _ in range(2)]
    assert [s.info["stiffness_memo"] for s in glob] == [False, True]


def test_form_ii_and_body_force_keep_the_one_matrix_path():
    mesh = tensor_mesh(DOM, 4, 2)
    mat = Material(young=1.0, poisson=0.25, length=0.3)
    lam, mu = mat.lame()
    form_ii = Material(young=1.0, poisson=0.25, mindlin=one_length_constants(lam, mu, 0.3))
    s2 = solve_gradient(PROB, form_ii, mesh=mesh)
    assert s2.info["stiffness_memo"] is None and assembly._SPLIT_MEMO is None
    s3 = solve_gradient(PROB, mat, mesh=mesh, body_force=lambda x, y: np.zeros((2, *x.shape)))
    assert s3.info["stiffness_memo"] is None and assembly._SPLIT_MEMO is None
    s1 = solve_gradient(PROB, mat, mesh=mesh)
    assert s1.info["stiffness_memo"] is False
    assert rel(s1.u, s2.u) < 1e-10 and rel(s1.u, s3.u) < 1e-12


def test_condition_false_skips_the_estimate_only():
    mesh = tensor_mesh(DOM, 4, 2)
    mat = Material(young=1.0, poisson=0.25, length=0.3)
    with_cond = solve_gradient(PROB, mat, mesh=mesh)
    without = solve_gradient(PROB, mat, mesh=mesh, condition=False)
    assert np.isfinite(with_cond.info["condition"]) and with_cond.info["condition"] > 1
    assert without.info["condition"] is None
    assert without.info["residual"] < gradient.RESIDUAL_LIMIT
    assert np.array_equal(without.u, with_cond.u)


def test_residual_check_runs_without_condition_estimate(monkeypatch):
    monkeypatch.setattr(gradient, "RESIDUAL_LIMIT", -1.0)
    mesh = tensor_mesh(DOM, 4, 2)
    with pytest.raises(ContinuumError, match="condition not estimated"):
        solve_gradient(PROB, Material(length=0.3), mesh=mesh, condition=False)
    with pytest.raises(ContinuumError, match=r"condition estimate \d"):
        solve_gradient(PROB, Material(length=0.3), mesh=mesh)


def test_registry_passes_condition_through():
    problem = Problem(
        Rectangle(-0.5, 3.5, -0.5, 3.5),
        (PatchLoad((0.0, 0.0), 0.5, (-0.1, -0.1)), PatchLoad((3.0, 3.0), 0.5, (0.1, 0.1))),
    )
    model = continuum.get_model("second_gradient")
    assert "condition" in model.keywords
    mat = Material(length=0.5)
    off = model.solve(problem, mat, level=0, corner_refinement=0, condition=False)
    on = model.solve(problem, mat, level=0, corner_refinement=0)
    assert off.info["condition"] is None
    assert on.info["condition"] is not None and on.info["condition"] > 1
    assert np.array_equal(off.u, on.u)


def test_a_memo_hit_reuses_the_basis_and_the_reduced_slicing_of_its_dirichlet_set(monkeypatch):
    built = []
    real = gradient.new_basis
    monkeypatch.setattr(gradient, "new_basis", lambda *a, **k: built.append(1) or real(*a, **k))
    mesh = tensor_mesh(DOM, 4, 2)
    a = Material(young=1.0, poisson=0.25, length=0.3)
    b = Material(young=1.0, poisson=0.25, length=0.8)
    first = solve_gradient(PROB, a, mesh=mesh)
    (_, parts) = assembly._SPLIT_MEMO
    sliced = parts._reduced
    hit = solve_gradient(PROB, b, mesh=mesh)
    assert len(built) == 1 and hit.basis is first.basis and hit.mesh is first.mesh
    assert parts._reduced is sliced  # the same Dirichlet set: not sliced again
    # another Dirichlet set on the same mesh and material: sliced anew, as a cold solve
    other = Problem(DOM, (EdgeLoad("bottom", clamped=True), EdgeLoad("top", (0.05, 0.1))))
    moved = solve_gradient(other, b, mesh=mesh)
    assert moved.info["stiffness_memo"] is True and parts._reduced is not sliced
    clear_stiffness_memo()
    cold = solve_gradient(other, b, mesh=mesh)
    assert np.array_equal(moved.u, cold.u) and moved.energy == cold.energy
    clear_stiffness_memo()
    again = solve_gradient(PROB, b, mesh=mesh)
    assert np.array_equal(hit.u, again.u) and hit.energy == again.energy  # to the bit
