"""Stiffness assembly of the strain-gradient model on vector Argyris elements.

The one-length stiffness is ``K(l) = K0 + l^2 K1``: ``K0`` the Lamé energy of
``u``, ``K1`` the sum of those of ``d_x u`` and ``d_y u``, each a batched product
(:func:`lame_blocks`); Mindlin's form II contracts the full strain gradient
``k_ijk`` with :func:`~continuum._mindlin.mindlin_matrix`.  Without body force
the two parts are assembled apart (:func:`lame_split_stiffness`), on one shared
sparsity structure, and :func:`one_length_parts` keeps the parts of the last mesh
and material (a one-entry memo keyed by content) with the mesh's basis and the
parts reduced to the free DOFs, so that a new length on that mesh costs no
assembly, no basis and no slicing.  Quadrature ``intorder=8``
integrates the degree-8 integrand ``grad u . grad v`` of quintic elements
exactly on straight triangles.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from ._mindlin import check_mindlin, kappa_index, mindlin_matrix
from .problem import Material

__all__ = [
    "gradient_stiffness",
    "lame_blocks",
    "lame_split_stiffness",
    "one_length_parts",
    "SplitParts",
    "clear_stiffness_memo",
]

#: triangles per assembly chunk (bounds the memory of the basis tables)
_CHUNK = 2048


def lame_blocks(G: np.ndarray, dx: np.ndarray, lam: float, mu: float) -> np.ndarray:
    """Local matrices of ``int sig(w):e(w')`` for ``w = phi_a e_c`` with gradients ``G``.

    ``G`` is ``(nel, nq, 21, 2)`` (gradient of the scalar field that plays
    the role of ``phi_a``), ``dx`` ``(nel, nq)``.  Several fields are summed
    by stacking them along the quadrature axis.  Returns ``(nel, 42, 42)`` in
    the interleaved vector order ``2 a + c``.
    """
    nel, nq, nb, _ = G.shape
    right = G.transpose(0, 1, 3, 2).reshape(nel, nq, 2 * nb)  # column d * nb + b
    left = (right * dx[:, :, None]).transpose(0, 2, 1)
    A = np.matmul(left, right).reshape(nel, 2, nb, 2, nb)  # A[e, c, a, d, b]
    K = lam * A + mu * A.transpose(0, 3, 2, 1, 4)
    trace = mu * (A[:, 0, :, 0, :] + A[:, 1, :, 1, :])
    K[:, 0, :, 0, :] += trace
    K[:, 1, :, 1, :] += trace
    # (e, c, a, d, b) -> (e, a, c, b, d): interleaved 2 a + c
    return K.transpose(0, 2, 1, 4, 3).reshape(nel, 2 * nb, 2 * nb)


def _kappa(tab: np.ndarray) -> np.ndarray:
    """Strain gradient ``k_ijk`` of every vector basis function, ``(nel, nqp, 42, 8)``."""
    H = np.empty((2, 2, *tab.shape[1:]))
    H[0, 0], H[0, 1], H[1, 0], H[1, 1] = tab[3], tab[4], tab[4], tab[5]
    nel, nqp, nb = tab.shape[1:]
    kap = np.zeros((nel, nqp, nb, 2, 8))  # scalar a, component c, kappa index
    for i in range(2):
        for j in range(2):
            for k in range(2):
                m = kappa_index(i, j, k)
                # k_ijk(phi e_c) = 1/2 (d_i d_j phi delta_kc + d_i d_k phi delta_jc)
                kap[:, :, :, k, m] += 0.5 * H[i, j]
                kap[:, :, :, j, m] += 0.5 * H[i, k]
    return kap.reshape(nel, nqp, 2 * nb, 8)


def _local_split(
    tab: np.ndarray, dx: np.ndarray, lam: float, mu: float, *, gradient: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Local ``K0`` (Lamé energy of ``u``) and ``K1`` (of ``d_x u`` plus ``d_y u``;
    None when ``gradient`` is False)."""
    K0 = lame_blocks(np.stack((tab[1], tab[2]), axis=-1), dx, lam, mu)
    if not gradient:
        return K0, None
    # d_k(phi) has gradient hess[:, k]; the two fields are stacked as quadrature points
    G0 = np.stack((tab[3], tab[4]), axis=-1)
    G1 = np.stack((tab[4], tab[5]), axis=-1)
    K1 = lame_blocks(np.concatenate((G0, G1), axis=1), np.concatenate((dx, dx), axis=1), lam, mu)
    return K0, K1


def _local_matrices(
    tab: np.ndarray, dx: np.ndarray, lam: float, mu: float, length: float, mindlin: Any
) -> np.ndarray:
    """Local stiffness ``(nel, 42, 42)`` from basis tables ``(6, nel, nqp, 21)``."""
    if mindlin is None:
        # grad part = l^2 sum_k [Lamé energy of d_k u]: the parts of the split assembly
        K0, K1 = _local_split(tab, dx, lam, mu, gradient=length > 0)
        return K0 if K1 is None else K0 + length**2 * K1
    K = lame_blocks(np.stack((tab[1], tab[2]), axis=-1), dx, lam, mu)
    D2 = 2.0 * mindlin_matrix(mindlin)
    kap = _kappa(tab) * np.sqrt(dx)[:, :, None, None]
    nel, nqp, nv, _ = kap.shape
    left = (kap @ D2).transpose(0, 2, 1, 3).reshape(nel, nv, nqp * 8)
    right = kap.transpose(0, 2, 1, 3).reshape(nel, nv, nqp * 8)
    K += np.matmul(left, right.transpose(0, 2, 1))
    return K


def _local_load(tab: np.ndarray, dx: np.ndarray, fvals: np.ndarray) -> np.ndarray:
    """Local load ``(nel, 42)`` of body force values ``fvals`` ``(2, nel, nqp)``."""
    nel, _, nb = tab.shape[1:]
    out = np.empty((nel, 2 * nb))
    for c in range(2):
        out[:, c::2] = np.einsum("eqa,eq->ea", tab[0], fvals[c] * dx)
    return out


def _element_triplets(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """COO rows and columns of local matrices with element DOFs ``d`` ``(42, nel)``."""
    return np.repeat(d.T, d.shape[0], axis=1).ravel(), np.tile(d.T, (1, d.shape[0])).ravel()


def gradient_stiffness(
    basis: Any,
    material: Material,
    *,
    length: float | None = None,
    mindlin: tuple[float, ...] | None = None,
    body_force: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    intorder: int = 8,
) -> tuple[sp.csr_matrix, np.ndarray]:
    """Stiffness matrix and load vector of the gradient model on ``basis``'s mesh.

    The coordinates are those of the mesh (no mapping is applied here).

    Parameters
    ----------
    basis : skfem.CellBasis
        ``ElementVector(MeshBoundArgyris())`` basis (its DOF numbering is used;
        its own quadrature is not).
    material : Material
        ``lame()`` gives the local part.
    length : float, optional
        ``l`` in mesh units (default ``material.length``).
    mindlin : 5 floats, optional
        Form II constants in mesh units (default ``material.mindlin``).
    body_force : callable, optional
        ``f(x, y) -> (2, *x.shape)`` force per unit area, mesh units.
    intorder : int
        Quadrature order (8 is exact for the stiffness).

    Returns
    -------
    K : (N, N) scipy.sparse.csr_matrix
    f : (N,) float64
    """
    from skfem.quadrature import get_quadrature

    lam, mu = material.lame()
    length = material.length if length is None else length
    mindlin = material.mindlin if mindlin is None else mindlin
    if mindlin is not None:
        check_mindlin(tuple(mindlin))
    elem = basis.elem.elem
    mapping = basis.mapping
    X, W = get_quadrature(elem.refdom, intorder)
    nel = basis.mesh.t.shape[1]
    dofs = basis.element_dofs  # (42, nel), interleaved 2 a + c like lame_blocks
    rows, cols, vals = [], [], []
    f = np.zeros(basis.N)
    for start in range(0, nel, _CHUNK):
        tind = np.arange(start, min(nel, start + _CHUNK))
        tab = elem.tables(mapping, X, tind)
        dx = np.abs(mapping.detDF(X, tind=tind)) * W[None, :]
        Ke = _local_matrices(tab, dx, lam, mu, length, mindlin)
        d = dofs[:, tind]
        r, c = _element_triplets(d)
        rows.append(r)
        cols.append(c)
        vals.append(Ke.ravel())
        if body_force is not None:
            x = mapping.F(X, tind=tind)
            fvals = np.asarray(body_force(x[0], x[1]), dtype=float)
            fe = _local_load(tab, dx, fvals)
            np.add.at(f, d.T.ravel(), fe.ravel())
    K = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(basis.N, basis.N),
    ).tocsr()
    return K, f


def lame_split_stiffness(
    basis: Any, material: Material, *, intorder: int = 8
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """The two parts of the one-length stiffness ``K(l) = K0 + l^2 K1`` on ``basis``'s mesh.

    ``K0`` is the Lamé energy of ``u`` (``material.lame()``), ``K1`` the sum of
    the Lamé energies of ``d_x u`` and ``d_y u``; ``l`` is in mesh units.  Both
    are assembled in one pass: the local values go into one complex COO matrix
    ``K0 + i K1``, converted to CSR once, so the two parts have the same
    ``indices`` and ``indptr`` arrays (shared, not copied) and the duplicates
    are summed in the same order as in :func:`gradient_stiffness`.

    Returns
    -------
    K0, K1 : (N, N) scipy.sparse.csr_matrix
        Share their ``indices`` and ``indptr``: treat them as read-only.
    """
    from skfem.quadrature import get_quadrature

    lam, mu = material.lame()
    elem = basis.elem.elem
    mapping = basis.mapping
    X, W = get_quadrature(elem.refdom, intorder)
    nel = basis.mesh.t.shape[1]
    dofs = basis.element_dofs
    nloc = dofs.shape[0] ** 2
    # the triplets of every element, filled chunk by chunk into arrays allocated once
    # (lists joined at the end held them twice: touching fresh memory is most of the
    # system time of a large solve)
    index = np.int32 if basis.N < 2**31 else np.int64
    rows = np.empty(nel * nloc, dtype=index)
    cols = np.empty(nel * nloc, dtype=index)
    vals = np.empty(nel * nloc, dtype=complex)
    for start in range(0, nel, _CHUNK):
        tind = np.arange(start, min(nel, start + _CHUNK))
        tab = elem.tables(mapping, X, tind)
        dx = np.abs(mapping.detDF(X, tind=tind)) * W[None, :]
        K0e, K1e = _local_split(tab, dx, lam, mu)
        r, c = _element_triplets(dofs[:, tind])
        part = slice(start * nloc, start * nloc + r.size)
        rows[part], cols[part] = r, c
        vals[part].real = K0e.ravel()
        vals[part].imag = K1e.ravel()
    Kc = sp.coo_matrix((vals, (rows, cols)), shape=(basis.N, basis.N)).tocsr()
    del rows, cols, vals
    parts = tuple(
        sp.csr_matrix((np.ascontiguousarray(data), Kc.indices, Kc.indptr), shape=Kc.shape)
        for data in (Kc.data.real, Kc.data.imag)
    )
    return parts[0], parts[1]


# ---------------------------------------------------------------------------
# one-entry memo of the split one-length stiffness
# ---------------------------------------------------------------------------
@dataclass
class SplitParts:
    """The one-length stiffness parts of one mapped mesh and material, and what every
    solve with another length on them reuses: the basis, and the stiffness reduced to
    the free DOFs of the last Dirichlet set.

    ``K0`` and ``K1`` share one sparsity structure, so each sum, sliced or not, is
    formed entry by entry the same way whether the parts were just assembled or
    memoised: a result never depends on a memo hit.
    """

    mesh: Any
    basis: Any
    K0: sp.csr_matrix
    K1: sp.csr_matrix
    _reduced: tuple | None = field(default=None, repr=False)

    def stiffness(self, length: float) -> sp.csr_matrix:
        """``K0 + length^2 K1`` (own index arrays: the parts' must stay untouched)."""
        K0, K1 = self.K0, self.K1
        data = K0.data + length**2 * K1.data
        return sp.csr_matrix((data, K0.indices.copy(), K0.indptr.copy()), shape=K0.shape)

    def reduced(
        self, fixed: np.ndarray, length: float
    ) -> tuple[np.ndarray, sp.csr_matrix, sp.csr_matrix]:
        """Free DOFs and the stiffness rows of the free DOFs, at their columns and at the
        ``fixed`` ones (the slicing is kept for the last ``fixed`` set)."""
        got = self._reduced
        if got is None or not np.array_equal(got[0], fixed):
            K0, K1 = self.K0, self.K1
            both = sp.csr_matrix((K0.data + 1j * K1.data, K0.indices, K0.indptr), shape=K0.shape)
            free = np.setdiff1d(np.arange(K0.shape[0]), fixed)
            rows = both[free]
            got = (np.array(fixed), free, rows[:, free].tocsr(), rows[:, fixed].tocsr())
            self._reduced = got
        _, free, ff, fd = got
        return free, _at_length(ff, length), _at_length(fd, length)


def _at_length(both: sp.csr_matrix, length: float) -> sp.csr_matrix:
    """``K0 + length^2 K1`` of a matrix holding ``K0 + i K1``."""
    data = both.data.real + length**2 * both.data.imag
    return sp.csr_matrix((data, both.indices.copy(), both.indptr.copy()), shape=both.shape)


#: ``(key, SplitParts)`` of the last one-length assembly without body force, or None
_SPLIT_MEMO: tuple[tuple, SplitParts] | None = None
_SPLIT_LOCK = threading.Lock()


def clear_stiffness_memo() -> None:
    """Forget the memoised stiffness parts (the next one-length solve assembles)."""
    global _SPLIT_MEMO
    with _SPLIT_LOCK:
        _SPLIT_MEMO = None


def _memo_key(mmesh: Any, lam: float, mu: float, intorder: int, local: bool) -> tuple:
    """Content key of a split assembly: the mapped mesh's ``p`` and ``t``, material, quadrature."""
    h = hashlib.sha256()
    for a in (mmesh.p, mmesh.t):
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape};".encode())
        h.update(a.tobytes())
    return (h.hexdigest(), float(lam), float(mu), int(intorder), bool(local))


def one_length_parts(
    mmesh: Any,
    material: Material,
    intorder: int,
    local: bool,
    new_basis: Callable[[Any], Any],
) -> tuple[SplitParts, bool]:
    """The split one-length stiffness of ``mmesh`` and ``material``, and whether the memo hit.

    The parts come from the one-entry memo when its key (the content of
    ``mmesh.p`` and ``mmesh.t``, ``lam``, ``mu``, ``intorder``, ``local``)
    matches; a hit also gives the memoised mesh object and its basis (the
    element is bound to that mesh). Else ``new_basis(mmesh)`` is built and
    assembled (:func:`lame_split_stiffness`), and the entry is replaced.
    ``local`` is the monomial choice of the basis's element.
    """
    global _SPLIT_MEMO
    lam, mu = material.lame()
    key = _memo_key(mmesh, lam, mu, intorder, local)
    with _SPLIT_LOCK:
        memo = _SPLIT_MEMO
    if memo is not None and memo[0] == key:
        return memo[1], True
    basis = new_basis(mmesh)
    K0, K1 = lame_split_stiffness(basis, material, intorder=intorder)
    parts = SplitParts(mmesh, basis, K0, K1)
    with _SPLIT_LOCK:
        _SPLIT_MEMO = (key, parts)
    return parts, False
