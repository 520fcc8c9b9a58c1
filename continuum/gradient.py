"""Mindlin strain-gradient elasticity on the square with C1 Argyris elements.

Energy density (per unit thickness), ``e = sym grad u``::

    W = 1/2 lam (tr e)^2 + mu e:e + 1/2 l^2 (lam |grad tr e|^2 + 2 mu grad e : grad e)

with ``lam, mu = material.lame()`` and ``l = material.length``.  Optionally the
gradient part is Mindlin's general isotropic *form II* (Mindlin 1964,
"Micro-structure in linear elasticity", Arch. Ration. Mech. Anal. 16, 51-78;
the form written with the strain gradient ``k_ijk = d_i e_jk``)::

    W_2 = a1 k_iik k_kjj + a2 k_ijj k_ikk + a3 k_iik k_jjk + a4 k_ijk k_ijk + a5 k_ijk k_kji

given by ``material.mindlin = (a1, a2, a3, a4, a5)`` (units of ``lam l^2``).
Since ``|grad tr e|^2 = k_ijj k_ikk`` and ``grad e : grad e = k_ijk k_ijk``,
the one-length form is form II with ``a1 = a3 = a5 = 0``, ``a2 = lam l^2 / 2``,
``a4 = mu l^2`` (:func:`one_length_constants`).  The two are assembled by
different code paths (Lamé blocks of ``d_k u`` versus the full ``k_ijk``
contraction), and the tests check that they agree for these constants.

Discretisation: ``ElementVector(ElementTriArgyris())`` (quintic, C1, 21
scalar DOFs per triangle), quadrature ``intorder=8``, which integrates the
degree-8 integrand ``grad u . grad v`` exactly on straight triangles.

Two properties of scikit-fem's Argyris element are handled here:

(a) it caches its inverse Vandermonde matrices on the element instance on
    first use, so an instance must never serve a second mesh: every solve
    creates a new :class:`~continuum._argyris.MeshBoundArgyris`, which also
    refuses to be reused;
(b) its basis is built from *global* monomials, so round-off grows with the
    distance from the origin relative to the mesh size: the problem is solved
    on the domain mapped to ``x' = (x - c) / s`` (``c`` the centre, ``s`` the
    longer side), with ``l' = l / s``, ``a_n' = a_n / s^2``, displacements
    ``u' = u / s`` and body forces ``f' = s f``; the physical energy is
    ``s^2`` times the mapped one, and :class:`~continuum.solution.Solution`
    maps points and displacements back.  Centring alone is not enough on
    graded meshes (small triangles at the patch corners sit at ``|x'| ~ 0.5``):
    the element also uses element-local monomials (``local_monomials=True``),
    which removes the floor the global basis hits there.

Repeated solves on one mesh: without body force the one-length stiffness is
always built as ``K0 + l^2 K1`` from parts memoised for the last mesh and
material (:func:`~continuum._gradient_assembly.one_length_parts`), with that
mesh's basis and the parts reduced to its free DOFs, so a solve with another
length on that mesh does no assembly, builds no basis and slices nothing; it
factorises.

Boundary conditions act on the Argyris DOFs (:mod:`continuum._gradient_bc`).
The work is split by job: the constants of form II in :mod:`continuum._mindlin`,
the mapped and refined meshes in :mod:`continuum._gradient_mesh`, the stiffness
in :mod:`continuum._gradient_assembly`; this module solves.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ._gradient_assembly import clear_stiffness_memo, gradient_stiffness, one_length_parts
from ._gradient_bc import gradient_dirichlet
from ._gradient_mesh import mapped_mesh, new_basis, refine_towards, singular_points
from ._mindlin import mindlin_matrix, one_length_constants
from .budget import Estimate, argyris_estimate, check_budget
from .problem import ContinuumError, Material, Problem
from .registry import register_model
from .solution import Solution

__all__ = [
    "solve_gradient",
    "singular_points",
    "refine_towards",
    "one_length_constants",
    "gradient_stiffness",
    "mindlin_matrix",
    "RESIDUAL_LIMIT",
    "clear_stiffness_memo",
]

log = logging.getLogger(__name__)

#: relative residual of the reduced system above which the solve is rejected
RESIDUAL_LIMIT = 1e-8


# ---------------------------------------------------------------------------
# linear solve
# ---------------------------------------------------------------------------
def _solve_reduced(
    A: sp.csr_matrix, b: np.ndarray, *, condition: bool = True
) -> tuple[np.ndarray, dict]:
    """Direct solve of the SPD reduced system with Jacobi scaling and diagnostics.

    ``condition=False`` skips the 1-norm condition estimate (several extra LU
    solves); ``info["condition"]`` is then None.  The residual is always checked.
    """
    diag = A.diagonal()
    if np.any(~np.isfinite(diag)) or np.any(diag <= 0):
        raise ContinuumError(
            "the reduced stiffness has a non-positive diagonal: a free rigid motion or a "
            "broken mesh; prescribe enough displacements"
        )
    s = 1.0 / np.sqrt(diag)
    # S A S entry by entry, (s_i a_ij) s_j as the products with diag(s) form it, and
    # like them without the stored zeros (the pattern sets SuperLU's ordering)
    A = A.tocsr()
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    data = (s[rows] * A.data) * s[A.indices]
    As = sp.csr_matrix((data, A.indices.copy(), A.indptr.copy()), shape=A.shape)
    As.eliminate_zeros()
    As = As.tocsc()
    bs = s * b
    try:
        lu = spla.splu(
            As, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )
    except RuntimeError as err:
        raise ContinuumError(f"the reduced stiffness is singular ({err}); check the loads") from err
    ys = lu.solve(bs)
    x = s * ys
    bnorm = np.linalg.norm(b)
    res = np.linalg.norm(A @ x - b) / bnorm if bnorm > 0 else float(np.linalg.norm(A @ x))
    cond = None
    if condition:
        inv = spla.LinearOperator(As.shape, matvec=lu.solve, rmatvec=lu.solve, dtype=float)
        try:
            cond = float(spla.norm(As, 1) * spla.onenormest(inv))
        except Exception as err:  # noqa: BLE001 - a diagnostic must not kill the solve
            log.warning("condition estimate failed: %s", err)
    return x, {"residual": float(res), "condition": cond, "nnz_lu": int(lu.L.nnz + lu.U.nnz)}


# ---------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------
def solve_gradient(
    problem: Problem,
    material: Material,
    *,
    level: int = 2,
    mesh: Any = None,
    intorder: int = 8,
    body_force: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    normalize: bool = True,
    local_monomials: bool = True,
    corner_refinement: int = 6,
    corner_radius: float = 2.0,
    condition: bool = True,
) -> Solution:
    """Solve the strain-gradient problem with vector Argyris elements.

    Parameters
    ----------
    problem : Problem
        Domain (length units) and prescribed displacements; the rest of the
        boundary is free (natural conditions of the gradient model).
    material : Material
        ``young``, ``poisson``, ``plane`` for the local part; ``length`` (same
        length unit as the domain) or ``mindlin`` (form II constants, stress x
        length^2) for the gradient part.
    level : int
        Refinement level of :func:`continuum.mesh.square_mesh` (ignored when
        ``mesh`` is given); that mesh is then refined ``corner_refinement``
        times towards :func:`singular_points` (:func:`refine_towards`).
    mesh : skfem.MeshTri, optional
        A mesh of the domain in physical coordinates that conforms to the
        patches (patch sides are mesh edges, point loads are nodes).
    intorder : int
        Quadrature order; 8 integrates the stiffness exactly.
    body_force : callable, optional
        ``f(x, y) -> (2, *x.shape)``, force per unit area in physical
        coordinates (used by the manufactured-solution tests).
    normalize : bool
        Solve on the domain mapped to unit size around the origin (default);
        ``False`` only to demonstrate the round-off of global monomials.
    local_monomials : bool
        Element-local power basis (default); ``False`` uses scikit-fem's
        global monomials (for the round-off demonstration).
    corner_refinement, corner_radius : int, float
        Passes of local refinement towards the singular points for the
        ``level`` mesh (0: the plain graded tensor mesh) and the radius, in
        triangle diameters, of the refined zone (:func:`refine_towards`).  On
        the opposed-corner problem (``l = 1``) level 0 with 6 passes of radius
        2 has a lattice-node error of 7e-5 U (against a 1.6e5-DOF mesh),
        level 0 without them 4e-3 U, level 2 without them 1.1e-3 U.
    condition : bool
        Estimate the condition number of the reduced system (several extra LU
        solves); ``False`` leaves ``info["condition"]`` None.  The residual is
        checked either way.

    Returns
    -------
    Solution
        ``model = "second_gradient"``; ``mesh``/``basis``/``u`` in mapped units
        (``origin``, ``length_scale``, ``displacement_scale`` give the map);
        ``energy`` = ``1/2 u.K u`` in physical units; ``info`` holds
        ``residual``, ``condition`` (1-norm estimate of the Jacobi-scaled
        reduced matrix, None when not estimated), ``solver``, the DOF counts
        and ``stiffness_memo`` (whether the one-length stiffness parts came
        from the memo; None for form II and body-force solves).

    Raises
    ------
    ContinuumError
        Ill-posed loads, a mesh that does not conform, or a solve whose
        residual exceeds :data:`RESIDUAL_LIMIT`.
    """
    if mesh is None:  # refuse a level beyond memory before anything is allocated
        check_budget(
            argyris_estimate(
                problem, level, corner_refinement=corner_refinement, corner_radius=corner_radius
            ),
            what=f"second_gradient at mesh level {level}",
        )
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if mesh is None:
        from .mesh import square_mesh

        mesh = refine_towards(
            square_mesh(problem, level=level),
            singular_points(problem),
            corner_refinement,
            radius=corner_radius,
        )
        lvl = int(level)
    else:
        lvl = -1
    d = problem.domain
    if normalize:
        centre, scale = d.centre.astype(float), float(d.size)
    else:
        centre, scale = np.zeros(2), 1.0
    mmesh = mapped_mesh(mesh, centre, scale)
    timings["mesh"] = time.perf_counter() - t0

    length = material.length / scale
    mindlin = None
    if material.mindlin is not None:
        mindlin = tuple(float(a) / scale**2 for a in material.mindlin)
    f_mapped = None
    if body_force is not None:

        def f_mapped(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            return scale * np.asarray(body_force(centre[0] + scale * x, centre[1] + scale * y))

    def basis_of(m: Any) -> Any:
        # a cheap quadrature for the returned basis: it serves point evaluation;
        # the stiffness uses its own ``intorder`` tables chunk by chunk
        return new_basis(m, intorder=1, local=local_monomials)

    memo_hit, parts = None, None
    t0 = time.perf_counter()
    if mindlin is None and f_mapped is None:
        # the parts, the basis and the reduced slicing of the last mesh and material
        parts, memo_hit = one_length_parts(mmesh, material, intorder, local_monomials, basis_of)
        mmesh, basis = parts.mesh, parts.basis
        K = parts.stiffness(length)
        f = None
    else:
        basis = basis_of(mmesh)
        timings["basis"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        K, f = gradient_stiffness(
            basis, material, length=length, mindlin=mindlin, body_force=f_mapped, intorder=intorder
        )
    D, uD = gradient_dirichlet(basis, problem, centre, scale)
    timings["assembly"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    u = np.zeros(basis.N)
    u[D] = uD
    if parts is not None:
        free, Kff, KfD = parts.reduced(D, length)
        b = np.zeros(len(free)) - KfD @ uD  # as f[free] - ... with f = 0, to the bit
    else:
        free = np.setdiff1d(np.arange(basis.N), D)
        Kf = K[free]
        Kff, b = Kf[:, free].tocsr(), f[free] - Kf[:, D] @ uD
    x, info = _solve_reduced(Kff, b, condition=condition)
    u[free] = x
    timings["solve"] = time.perf_counter() - t0
    if not (np.isfinite(info["residual"]) and info["residual"] <= RESIDUAL_LIMIT):
        cond = info["condition"]
        cond_text = "condition not estimated" if cond is None else f"condition estimate {cond:.3g}"
        raise ContinuumError(
            f"second-gradient solve rejected: relative residual {info['residual']:.3g} > "
            f"{RESIDUAL_LIMIT:g} ({cond_text}); the mesh is too fine or badly graded for the "
            "Argyris basis"
        )
    if not np.all(np.isfinite(u)):
        raise ContinuumError("second-gradient solve produced NaN/inf")
    energy = 0.5 * scale**2 * float(u @ (K @ u))
    info.update(
        solver="scipy.splu (SuperLU, MMD_AT_PLUS_A, Jacobi-scaled)",
        element="ElementVector(ElementTriArgyris)",
        intorder=intorder,
        form="mindlin-II" if mindlin is not None else "one-length",
        fixed_dofs=int(len(D)),
        free_dofs=int(len(free)),
        triangles=int(mmesh.t.shape[1]),
        stiffness_memo=memo_hit,
    )
    log.info(
        "second gradient: %d DOFs, %d triangles, residual %.2g, condition %.2g, %.2fs",
        basis.N,
        mmesh.t.shape[1],
        info["residual"],
        info["condition"] or np.nan,
        sum(timings.values()),
    )
    return Solution(
        model="second_gradient",
        mesh=mmesh,
        basis=basis,
        u=u,
        ndofs=int(basis.N),
        energy=energy,
        timings=timings,
        level=lvl,
        info=info,
        origin=(float(centre[0]), float(centre[1])),
        length_scale=scale,
        displacement_scale=scale,
    )


def _size(
    problem: Problem,
    level: int,
    *,
    corner_refinement: int = 6,
    corner_radius: float = 2.0,
    **_: object,
) -> Estimate:
    return argyris_estimate(
        problem, level, corner_refinement=corner_refinement, corner_radius=corner_radius
    )


register_model(
    "second_gradient",
    solve_gradient,
    options=("young", "poisson", "plane", "length", "mindlin"),
    loads=("patch", "point", "edge"),
    keywords=(
        "intorder",
        "body_force",
        "normalize",
        "local_monomials",
        "corner_refinement",
        "corner_radius",
        "condition",
    ),
    max_level=2,
    estimate=_size,
    summary="Mindlin strain gradient (one length or form II), C1 Argyris triangles",
)
