"""Second-gradient (Mindlin) solver with vector Argyris elements.

Manufactured solutions use separable fields ``u_c = F_c(x) G_c(y)`` with
closed-form derivatives; the body force comes from the strong form of the
one-length model, ``f = -(1 - l^2 Laplace) L u`` with the Navier operator
``L u = mu Laplace u + (lam + mu) grad div u`` (it follows from
``a(u, v) = int sig(u):e(v) + l^2 sum_k sig(d_k u):e(d_k v)``).
"""

from __future__ import annotations

import numpy as np
import pytest
from skfem import Basis, BilinearForm, ElementTriArgyris, ElementVector, MeshTri
from skfem.helpers import ddot, sym_grad, trace

from continuum._argyris import MeshBoundArgyris
from continuum._gradient_mesh import new_basis
from continuum.gradient import (
    gradient_stiffness,
    mindlin_matrix,
    one_length_constants,
    solve_gradient,
)
from continuum.mesh import square_mesh
from continuum.problem import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
)

SIDES = ("left", "right", "bottom", "top")
LATTICE = np.array([(i, j) for i in range(12) for j in range(12)], dtype=float)
CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)


# ---------------------------------------------------------------------------
# manufactured fields
# ---------------------------------------------------------------------------
class Sin2:
    """``F(t) = sin^2(k (t - t0))`` and its derivatives; F = F' = 0 at t0 + n pi / k."""

    def __init__(self, k: float, t0: float = 0.0) -> None:
        self.w, self.t0 = 2 * k, t0

    def __call__(self, t: np.ndarray, n: int = 0) -> np.ndarray:
        s = t - self.t0
        if n == 0:
            return 0.5 * (1 - np.cos(self.w * s))
        return -0.5 * self.w**n * np.cos(self.w * s + n * np.pi / 2)


def manufactured(dom: Rectangle, lam: float, mu: float, l: float, k: float = 1.0):
    """Body force and exact (value, grad, hess) of a field clamped on every side."""
    L = dom.x1 - dom.x0
    F = [Sin2(k * np.pi / L, dom.x0), Sin2(np.pi / L, dom.x0)]
    G = [Sin2(np.pi / L, dom.y0), Sin2(2 * k * np.pi / L, dom.y0)]

    def D(c, a, b, x, y):
        return F[c](x, a) * G[c](y, b)

    def Lu(x, y, dx=0, dy=0):
        l1 = (
            (lam + 2 * mu) * D(0, 2 + dx, dy, x, y)
            + mu * D(0, dx, 2 + dy, x, y)
            + (lam + mu) * D(1, 1 + dx, 1 + dy, x, y)
        )
        l2 = (
            (lam + 2 * mu) * D(1, dx, 2 + dy, x, y)
            + mu * D(1, 2 + dx, dy, x, y)
            + (lam + mu) * D(0, 1 + dx, 1 + dy, x, y)
        )
        return np.array([l1, l2])

    def force(x, y):
        return -(Lu(x, y) - l**2 * (Lu(x, y, 2, 0) + Lu(x, y, 0, 2)))

    def exact(x, y):
        val = np.array([D(c, 0, 0, x, y) for c in range(2)])
        grad = np.array([[D(c, 1, 0, x, y), D(c, 0, 1, x, y)] for c in range(2)])
        hess = np.array(
            [
                [[D(c, 2, 0, x, y), D(c, 1, 1, x, y)], [D(c, 1, 1, x, y), D(c, 0, 2, x, y)]]
                for c in range(2)
            ]
        )
        return val, grad, hess

    return force, exact


def norms_of_error(sol, exact, intorder: int = 10) -> np.ndarray:
    """Physical L2, H1-semi and H2-semi norms of ``u_h - u`` (mapped back)."""
    basis = Basis(sol.mesh, sol.basis.elem, intorder=intorder)  # same mesh: allowed
    uh = basis.interpolate(sol.u)
    s, c = sol.length_scale, np.asarray(sol.origin)
    X = basis.mapping.F(basis.X)
    val, grad, hess = exact(c[0] + s * X[0], c[1] + s * X[1])
    dx = basis.dx * s**2
    d = sol.displacement_scale
    e0 = np.sum(((d * np.array(uh) - val) ** 2).sum(0) * dx)
    e1 = np.sum(((d / s * uh.grad - grad) ** 2).sum((0, 1)) * dx)
    e2 = np.sum(((d / s**2 * uh.hess - hess) ** 2).sum((0, 1, 2)) * dx)
    return np.sqrt([e0, e1, e2])


def clamped_square(dom: Rectangle) -> Problem:
    return Problem(dom, tuple(EdgeLoad(s, (0.0, 0.0), clamped=True) for s in SIDES))


def tensor_mesh(dom: Rectangle, n: int) -> MeshTri:
    return MeshTri.init_tensor(
        np.linspace(dom.x0, dom.x1, n + 1), np.linspace(dom.y0, dom.y1, n + 1)
    )


def rates(errors: list[np.ndarray]) -> np.ndarray:
    e = np.array(errors)
    return np.log2(e[:-1] / e[1:])


def reference_form(lam: float, mu: float, l: float) -> BilinearForm:
    """The one-length gradient energy with scikit-fem helpers (independent of our assembly)."""

    @BilinearForm
    def form(u, v, w):
        def grad_e(z):
            H = z.hess  # H[i, j, k] = d_j d_k z_i
            return 0.5 * (H + H.transpose((1, 0, 2, *range(3, H.ndim))))

        gu, gv = grad_e(u), grad_e(v)
        tu, tv = gu[0, 0] + gu[1, 1], gv[0, 0] + gv[1, 1]
        local = lam * trace(sym_grad(u)) * trace(sym_grad(v)) + 2 * mu * ddot(
            sym_grad(u), sym_grad(v)
        )
        grad = lam * np.einsum("k...,k...->...", tu, tv) + 2 * mu * np.einsum(
            "ijk...,ijk...->...", gu, gv
        )
        return local + l**2 * grad

    return form


# ---------------------------------------------------------------------------
# element and assembly
# ---------------------------------------------------------------------------
def test_vectorised_element_reproduces_skfem_argyris():
    mesh = tensor_mesh(Rectangle(0.1, 1.1, 0.2, 0.9), 6)
    ref = Basis(mesh, ElementVector(ElementTriArgyris()), intorder=6)
    for local in (False, True):
        ours = Basis(mesh, ElementVector(MeshBoundArgyris(local=local)), intorder=6)
        worst = 0.0
        for a, b in zip(ref.basis, ours.basis, strict=True):
            for fa, fb in zip(a[0].astuple, b[0].astuple, strict=True):
                if fa is not None:
                    worst = max(worst, np.abs(fa - fb).max() / max(1.0, np.abs(fa).max()))
        assert worst < 1e-8, (local, worst)


def test_fast_stiffness_equals_skfem_bilinear_form():
    mesh = tensor_mesh(Rectangle(-0.5, 0.5, -0.4, 0.4), 4)
    mat = Material(young=2.0, poisson=0.3, length=0.2)
    lam, mu = mat.lame()
    K, _ = gradient_stiffness(new_basis(mesh, 8), mat)
    Kref = reference_form(lam, mu, mat.length).assemble(
        Basis(mesh, ElementVector(ElementTriArgyris()), intorder=8)
    )
    assert abs(K - Kref).max() < 1e-11 * abs(Kref).max()


def test_form_ii_invariants_and_one_length_mapping():
    rng = np.random.default_rng(3)
    kap = rng.normal(size=(2, 2, 2))
    kap = 0.5 * (kap + kap.transpose(0, 2, 1))  # k_ijk = d_i e_jk is symmetric in jk
    a = rng.uniform(0.1, 1.0, 5)
    inv = (
        np.einsum("iik,kjj->", kap, kap),
        np.einsum("ijj,ikk->", kap, kap),
        np.einsum("iik,jjk->", kap, kap),
        np.einsum("ijk,ijk->", kap, kap),
        np.einsum("ijk,kji->", kap, kap),
    )
    flat = kap.reshape(8)
    assert np.isclose(flat @ mindlin_matrix(a) @ flat, np.dot(a, inv), rtol=1e-13)

    # the one-length energy is form II with a1 = a3 = a5 = 0, a2 = lam l^2/2, a4 = mu l^2,
    # assembled here by a different code path (full k_ijk contraction)
    mesh = tensor_mesh(Rectangle(-0.5, 0.5, -0.5, 0.5), 3)
    mat = Material(young=1.0, poisson=0.2, length=0.3)
    lam, mu = mat.lame()
    basis = new_basis(mesh, 8)
    K1, _ = gradient_stiffness(basis, mat)
    K2, _ = gradient_stiffness(basis, mat, mindlin=one_length_constants(lam, mu, mat.length))
    assert abs(K1 - K2).max() < 1e-12 * abs(K1).max()
    other = list(one_length_constants(lam, mu, mat.length))
    other[0] = 0.3 * other[3]  # a1 != 0 is a different material
    K3, _ = gradient_stiffness(basis, mat, mindlin=tuple(other))
    assert abs(K1 - K3).max() > 1e-3 * abs(K1).max()


def test_unstable_mindlin_constants_are_refused():
    prob = clamped_square(Rectangle(0, 1, 0, 1))
    bad = Material(mindlin=(0.0, 0.0, 0.0, -1.0, 0.0))
    with pytest.raises(ContinuumError, match="mindlin"):
        solve_gradient(prob, bad, mesh=tensor_mesh(prob.domain, 2))


def test_form_ii_solution_equals_one_length_solution():
    dom = Rectangle(0.0, 2.0, 0.0, 2.0)
    mat = Material(young=1.0, poisson=0.25, length=0.4)
    lam, mu = mat.lame()
    force, _ = manufactured(dom, lam, mu, mat.length)
    prob, mesh = clamped_square(dom), tensor_mesh(dom, 6)
    s1 = solve_gradient(prob, mat, mesh=mesh, body_force=force)
    mat2 = Material(young=1.0, poisson=0.25, mindlin=one_length_constants(lam, mu, 0.4))
    s2 = solve_gradient(prob, mat2, mesh=mesh, body_force=force)
    assert s2.info["form"] == "mindlin-II"
    assert np.allclose(s1.u, s2.u, rtol=0, atol=1e-12 * np.abs(s1.u).max())


# ---------------------------------------------------------------------------
# trap (a): the cached inverse Vandermonde matrix
# ---------------------------------------------------------------------------
def test_trap_a_reused_element_gives_wrong_stiffness_and_ours_refuses():
    dom = Rectangle(0.0, 1.0, 0.0, 1.0)
    mesh_a = tensor_mesh(dom, 3)
    p = mesh_a.p.copy()
    p[0] = p[0] ** 1.5  # same topology, other nodes
    mesh_b = MeshTri(p, mesh_a.t)
    mat = Material(length=0.3)
    lam, mu = mat.lame()
    form = reference_form(lam, mu, mat.length)

    reused = ElementVector(ElementTriArgyris())
    form.assemble(Basis(mesh_a, reused, intorder=8))
    K_reused = form.assemble(Basis(mesh_b, reused, intorder=8))
    K_fresh = form.assemble(Basis(mesh_b, ElementVector(ElementTriArgyris()), intorder=8))
    assert abs(K_reused - K_fresh).max() > 1e-2 * abs(K_fresh).max()  # silently wrong

    ours = ElementVector(MeshBoundArgyris())
    Basis(mesh_a, ours, intorder=2)
    with pytest.raises(ContinuumError, match="reused"):
        Basis(mesh_b, ours, intorder=2)

    # the solver builds a new element per call: solving on A first changes nothing on B
    prob = Problem(dom, (EdgeLoad("left"), EdgeLoad("right", (0.1, 0.05))))
    s_a = solve_gradient(prob, mat, mesh=mesh_a)
    s_b = solve_gradient(prob, mat, mesh=mesh_b)
    s_b_alone = solve_gradient(prob, mat, mesh=mesh_b)
    assert s_a.basis.elem.elem is not s_b.basis.elem.elem
    assert np.array_equal(s_b.u, s_b_alone.u)
    K_ours, _ = gradient_stiffness(new_basis(mesh_b, 8), mat)
    assert abs(K_ours - K_fresh).max() < 1e-10 * abs(K_fresh).max()


# ---------------------------------------------------------------------------
# manufactured solution: rates and trap (b) round-off
# ---------------------------------------------------------------------------
def _convergence(dom, ns, *, k=1.0, **kw):
    mat = Material(young=1.0, poisson=0.25, length=0.2 * (dom.x1 - dom.x0))
    lam, mu = mat.lame()
    force, exact = manufactured(dom, lam, mu, mat.length, k=k)
    prob = clamped_square(dom)
    out = []
    for n in ns:
        sol = solve_gradient(prob, mat, mesh=tensor_mesh(dom, n), body_force=force, **kw)
        out.append(norms_of_error(sol, exact))
    return out


def test_manufactured_rates_fast():
    """n = 8, 16, 32 on an off-centre square: L2 / H1 / H2 rates approach 6 / 5 / 4.

    At these sizes the rates still come from above (6.40 / 5.24 / 4.11 for
    16 -> 32); the slow test below goes to n = 64 where they are within 0.1.
    """
    errs = _convergence(Rectangle(1.0, 3.0, 1.0, 3.0), (8, 16, 32))
    last = rates(errs)[-1]
    theory = np.array([6.0, 5.0, 4.0])
    assert np.all(last > theory - 0.1), last
    assert np.all(last < theory + 0.5), last


@pytest.mark.slow
def test_manufactured_rates_within_tenth():
    """n = 16, 32, 64: H1 and H2 rates within 0.1 of 5 and 4; L2 reaches round-off.

    Measured on [1, 3]^2 (errors for n = 8, 16, 32, 64):
    L2 8.96e-5, 8.83e-7, 1.04e-8, 2.48e-10 (rates 6.66, 6.40, 5.40);
    H1 2.52e-3, 5.79e-5, 1.53e-6, 4.46e-8 (5.44, 5.24, 5.10);
    H2 9.30e-2, 5.05e-3, 2.92e-4, 1.77e-5 (4.20, 4.11, 4.04).
    The L2 error stops at ~2e-10 of max|u| = 1 at n = 64 (h = 1/32 of the
    side): the reduced matrix has a condition estimate of 5e7 there, and
    condition x eps ~ 1e-8 bounds the relative accuracy of the DOFs; the L2
    rate never settles at 6 before that (6.40 for 16 -> 32, coming from above).
    """
    errs = _convergence(Rectangle(1.0, 3.0, 1.0, 3.0), (16, 32, 64))
    last = rates(errs)[-1]
    assert np.all(np.abs(last[1:] - [5.0, 4.0]) < 0.1), last
    assert errs[-1][0] < 1e-9  # L2 down to the round-off floor
    assert 5.9 < rates(errs)[0][0] < 6.5


def test_trap_b_global_monomials_hit_a_roundoff_floor():
    """On [10, 12]^2 unmapped, scikit-fem's global monomials stop converging at n = 16.

    Measured (L2 error): global basis, no mapping 8.98e-5 (n = 8) -> 8.57e-5
    (n = 16) -> 2.6e-3 (n = 32); our path (centred unit square, local
    monomials) 8.96e-5 -> 8.83e-7 -> 1.04e-8, the same as on a centred square.
    """
    dom = Rectangle(10.0, 12.0, 10.0, 12.0)
    raw = _convergence(dom, (8, 16), normalize=False, local_monomials=False)
    ours = _convergence(dom, (8, 16))
    centred = _convergence(Rectangle(-1.0, 1.0, -1.0, 1.0), (16,))
    assert raw[1][0] > 0.3 * raw[0][0]  # the L2 error stops decreasing: the floor
    assert rates(ours)[0][0] > 6.0
    assert np.allclose(ours[1], centred[0], rtol=1e-5)


def test_mapping_matches_unmapped_solve_energy_and_values():
    dom = Rectangle(0.0, 3.0, 0.0, 2.0)
    prob = Problem(dom, (EdgeLoad("left", clamped=True), PatchLoad((3.0, 1.0), 0.5, (0.1, 0.2))))
    mat = Material(young=3.0, poisson=0.2, length=0.5)
    mesh = square_mesh(prob, level=0, h0=0.5)
    a = solve_gradient(prob, mat, mesh=mesh)
    b = solve_gradient(prob, mat, mesh=mesh, normalize=False)
    assert a.length_scale == 3.0 and b.length_scale == 1.0
    assert np.isclose(a.energy, b.energy, rtol=1e-9)
    pts = np.array([[0.5, 0.5], [1.7, 1.2], [2.9, 1.9]])
    assert np.allclose(a.evaluate(pts), b.evaluate(pts), rtol=0, atol=1e-10)
    # rigid patch translation is exact at its points
    assert np.allclose(a.evaluate(np.array([[2.6, 1.0], [3.0, 1.5]])), [[0.1, 0.2]] * 2)


# ---------------------------------------------------------------------------
# l -> 0: the Cauchy limit
# ---------------------------------------------------------------------------
def test_small_length_approaches_cauchy_solution():
    """u = 0 on every side (not clamped): the gradient solution tends to the Cauchy one.

    The Cauchy solution is known in closed form (body force -L u_c); with
    ``l = 0`` the Argyris space solves the Cauchy problem itself.
    """
    dom = Rectangle(0.0, 1.0, 0.0, 1.0)
    lam, mu = Material(poisson=0.25).lame()
    F = [Sin2(np.pi), Sin2(np.pi)]
    G = [Sin2(np.pi), Sin2(2 * np.pi)]

    def D(c, a, b, x, y):
        return F[c](x, a) * G[c](y, b)

    def force(x, y):
        l1 = (
            (lam + 2 * mu) * D(0, 2, 0, x, y)
            + mu * D(0, 0, 2, x, y)
            + (lam + mu) * D(1, 1, 1, x, y)
        )
        l2 = (
            (lam + 2 * mu) * D(1, 0, 2, x, y)
            + mu * D(1, 2, 0, x, y)
            + (lam + mu) * D(0, 1, 1, x, y)
        )
        return -np.array([l1, l2])

    def exact(x, y):
        val = np.array([D(c, 0, 0, x, y) for c in range(2)])
        grad = np.array([[D(c, 1, 0, x, y), D(c, 0, 1, x, y)] for c in range(2)])
        hess = np.zeros((2, 2, 2, *x.shape))
        return val, grad, hess

    prob = Problem(dom, tuple(EdgeLoad(s, clamped=False) for s in SIDES))
    mesh = tensor_mesh(dom, 16)
    err = []
    for length in (0.1, 0.05, 0.025, 0.0125, 0.0):
        sol = solve_gradient(
            prob, Material(poisson=0.25, length=length), mesh=mesh, body_force=force
        )
        err.append(norms_of_error(sol, exact)[0])
    assert np.all(np.diff(err) < 0), err
    assert err[3] < 0.1 * err[0]  # measured 5.95e-3 vs 0.158
    assert err[4] < 1e-6  # l = 0: Argyris solves Cauchy (measured 3.2e-7)


# ---------------------------------------------------------------------------
# the paper's problems converge under refinement
# ---------------------------------------------------------------------------
def _lattice_sequence(prob: Problem, levels, h0: float):
    mat = Material(young=1.0, poisson=0.0, length=1.0)
    sols = [solve_gradient(prob, mat, mesh=square_mesh(prob, level=k, h0=h0)) for k in levels]
    return sols, [s.evaluate(LATTICE) for s in sols]


def _diffs(vals: list[np.ndarray], U: float) -> np.ndarray:
    return np.array([np.abs(b - a).max() / U for a, b in zip(vals[:-1], vals[1:], strict=True)])


@pytest.mark.parametrize(
    ("load", "ratio", "last"),
    [("patch", 0.7, 2e-2), ("point", 0.7, 5e-4)],
)
def test_opposed_corners_converge(load, ratio, last):
    U = 0.05
    if load == "patch":
        loads = (PatchLoad((0, 0), 0.5, (-U, -U)), PatchLoad((11, 11), 0.5, (U, U)))
    else:
        loads = (PointLoad((0, 0), (-U, -U)), PointLoad((11, 11), (U, U)))
    prob = Problem(CELLS, loads)
    _, vals = _lattice_sequence(prob, (0, 1, 2), h0=6.0)
    d = _diffs(vals, U)
    assert d[1] < ratio * d[0], d
    assert d[1] < last, d
    # point symmetry about the centre of the opposed-corner scene
    idx = [int(np.flatnonzero((LATTICE == q).all(axis=1))[0]) for q in 11.0 - LATTICE]
    assert np.allclose(vals[-1], -vals[-1][idx], atol=1e-9 * U)


def test_vertex_problem_converges():
    U = 0.05
    prob = Problem(
        CELLS,
        (PatchLoad((11, 11), 0.5, (U, U)), EdgeLoad("left"), EdgeLoad("bottom")),
    )
    sols, vals = _lattice_sequence(prob, (0, 1, 2), h0=6.0)
    d = _diffs(vals, U)
    assert d[1] < 0.7 * d[0], d
    # mirror symmetry about y = x: u_x(i, j) = u_y(j, i)
    idx = [int(np.flatnonzero((LATTICE == q[::-1]).all(axis=1))[0]) for q in LATTICE]
    assert np.allclose(vals[-1][:, 0], vals[-1][idx, 1], atol=1e-9 * U)
    # the clamped edges do not move, the free ones do
    t = np.linspace(-0.5, 11.5, 25)
    edge = np.column_stack((np.full_like(t, -0.5), t))
    assert np.abs(sols[-1].evaluate(edge)).max() < 1e-12
    assert np.abs(sols[-1].evaluate(edge[:, ::-1])).max() < 1e-12
    assert np.abs(sols[-1].evaluate(np.column_stack((np.full_like(t, 11.5), t)))).max() > 0.1 * U


# ---------------------------------------------------------------------------
# boundary conditions on Argyris DOFs, diagnostics, export
# ---------------------------------------------------------------------------
def test_clamped_edge_fixes_value_and_normal_derivative_not_second_normal():
    dom = Rectangle(0.0, 2.0, 0.0, 1.0)
    prob = Problem(
        dom,
        (EdgeLoad("left", (0.0, 0.0), clamped=True), EdgeLoad("right", (0.1, 0.0), clamped=False)),
    )
    mat = Material(length=0.3)
    sol = solve_gradient(prob, mat, mesh=square_mesh(prob, level=0, h0=0.25))
    b, u = sol.basis, sol.u
    left = np.flatnonzero(np.isclose(sol.mesh.p[0], sol.mesh.p[0].min()))
    names = ("u", "u_x", "u_y", "u_xx", "u_xy", "u_yy")
    for k, name in enumerate(names):
        vals = u[b.nodal_dofs[2 * k : 2 * k + 2, left]]
        if name == "u_xx":
            assert np.abs(vals).max() > 1e-6, "second normal derivative must stay free"
        else:
            assert np.abs(vals).max() == 0.0, name
    # the pulled free (not clamped) edge keeps its normal derivative free
    right = np.flatnonzero(np.isclose(sol.mesh.p[0], sol.mesh.p[0].max()))
    assert np.abs(u[b.nodal_dofs[2:4, right]]).max() > 1e-6
    assert np.allclose(u[b.nodal_dofs[0, right]], 0.1 / sol.displacement_scale)


def test_bad_meshes_and_loads_fail_loudly():
    dom = Rectangle(0.0, 1.0, 0.0, 1.0)
    mat = Material()
    coarse = tensor_mesh(dom, 2)
    with pytest.raises(ContinuumError, match="no mesh edge"):
        solve_gradient(Problem(dom, (PatchLoad((0.3, 0.3), 0.1, (0.1, 0.0)),)), mat, mesh=coarse)
    with pytest.raises(ContinuumError, match="not a mesh node"):
        solve_gradient(Problem(dom, (PointLoad((0.3, 0.3), (0.1, 0.0)),)), mat, mesh=coarse)
    clash = Problem(dom, (EdgeLoad("left", (0.0, 0.0)), PatchLoad((0.0, 0.5), 0.25, (0.1, 0.0))))
    with pytest.raises(ContinuumError, match="different values"):
        solve_gradient(clash, mat, mesh=square_mesh(clash))


def test_garbage_residual_is_rejected(monkeypatch):
    import continuum.gradient as gradient

    prob = Problem(CELLS, (PointLoad((0, 0), (-0.1, 0.0)), PointLoad((11, 11), (0.1, 0.0))))
    sol = solve_gradient(prob, Material(), mesh=square_mesh(prob, h0=6.0))
    assert 0 < sol.info["residual"] < 1e-12
    assert sol.info["condition"] > 1.0
    monkeypatch.setattr(gradient, "RESIDUAL_LIMIT", 0.1 * sol.info["residual"])
    with pytest.raises(ContinuumError, match="residual"):
        solve_gradient(prob, Material(), mesh=square_mesh(prob, h0=6.0))


def test_export_writes_nodal_values(tmp_path):
    import meshio

    prob = Problem(CELLS, (PatchLoad((11, 11), 0.5, (0.1, 0.2)), EdgeLoad("left")))
    sol = solve_gradient(prob, Material(), mesh=square_mesh(prob, h0=6.0))
    sol.export(tmp_path / "sg.vtu")
    back = meshio.read(tmp_path / "sg.vtu")
    nodal = np.stack([sol.u[sol.basis.nodal_dofs[c]] for c in range(2)], axis=1)
    assert np.allclose(back.point_data["displacement"][:, :2], nodal * sol.displacement_scale)
    assert np.allclose(back.points[:, :2], sol.origin + sol.length_scale * sol.mesh.p.T)
    assert sol.energy > 0 and sol.model == "second_gradient"


def test_small_length_approaches_solve_cauchy():
    """Bar pulled between two held ends, nu = 0.3: second gradient -> Cauchy P2 as l -> 0.

    The meshes are the coarsest at which they play no part: at these points P2
    at level 2 differs from level 3 by 9e-6 U and Argyris at level 0 from level
    1 by under 7e-7 U, while the distances to Cauchy are 1.4e-2, 6.3e-3 and
    2.5e-3 U for l = 0.2, 0.1, 0.05 (the effect of l is 300 times the mesh's).
    """
    from continuum.cauchy import solve_cauchy

    dom = Rectangle(0.0, 2.0, 0.0, 1.0)
    prob = Problem(
        dom, (EdgeLoad("left", clamped=False), EdgeLoad("right", (0.1, 0.0), clamped=False))
    )
    mat = Material(poisson=0.3)
    ref = solve_cauchy(prob, mat, degree=2, mesh=square_mesh(prob, level=2, h0=0.25))
    xs, ys = np.meshgrid(np.linspace(0.3, 1.7, 8), np.linspace(0.2, 0.8, 4))
    pts = np.column_stack((xs.ravel(), ys.ravel()))
    u_ref = ref.evaluate(pts)
    mesh = square_mesh(prob, level=0, h0=0.25)
    diffs = []
    for length in (0.2, 0.1, 0.05):
        sol = solve_gradient(prob, Material(poisson=0.3, length=length), mesh=mesh)
        diffs.append(np.abs(sol.evaluate(pts) - u_ref).max() / 0.1)
    assert np.all(np.diff(diffs) < 0), diffs
    assert diffs[-1] < 0.4 * diffs[0], diffs


def test_corner_refinement_grades_conforms_and_lowers_energy():
    from continuum.gradient import refine_towards, singular_points

    U = 0.05
    prob = Problem(CELLS, (PatchLoad((0, 0), 0.5, (-U, -U)), PatchLoad((11, 11), 0.5, (U, U))))
    pts = singular_points(prob)
    assert {tuple(q) for q in pts} == {
        (-0.5, 0.5),
        (0.5, -0.5),
        (0.5, 0.5),
        (10.5, 10.5),
        (10.5, 11.5),
        (11.5, 10.5),
    }
    base = square_mesh(prob, h0=6.0)
    fine = refine_towards(base, pts, 4)

    def size_near_corner(m):
        c = m.p[:, m.t]
        h = np.sqrt(((c - np.roll(c, 1, axis=1)) ** 2).sum(0)).max(0)
        touching = np.isclose(c[0], 0.5).any(0) & np.isclose(c[1], 0.5).any(0)
        return h[touching].min()

    assert size_near_corner(fine) < size_near_corner(base) / 8  # 4 halvings: graded
    mat = Material(length=1.0)
    e0 = solve_gradient(prob, mat, mesh=base).energy
    e1 = solve_gradient(prob, mat, mesh=fine).energy
    assert e1 < e0  # nested refinement of a displacement-driven problem lowers the energy
    # the patch stays exact: the patch points move rigidly
    sol = solve_gradient(prob, mat, mesh=fine)
    assert np.allclose(sol.evaluate(np.array([[0.5, 0.5], [0.1, 0.4]])), [[-U, -U]] * 2)
