"""Manufactured solutions shared by the continuum tests.

``u_c = A_c sin(a_c pi x) sin(b_c pi y)`` on the unit square vanishes on the
whole boundary, so the four sides are clamped with ``EdgeLoad``s and the
body force is the strong form applied to ``u``:

* Cauchy: ``f = -(mu Lap u + (lam + mu) grad div u)``;
* homogenized: ``f = -Lap u`` per component.
"""

from __future__ import annotations

import numpy as np

from continuum.problem import EdgeLoad, Problem, Rectangle

MODES = ((1.0, 1, 1), (0.7, 2, 1))  # (A, a, b) per component


def unit_square_problem() -> Problem:
    return Problem(
        Rectangle(0.0, 1.0, 0.0, 1.0),
        tuple(EdgeLoad(side, (0.0, 0.0)) for side in ("left", "right", "bottom", "top")),
    )


def exact(x: np.ndarray) -> np.ndarray:
    """``u(x)``, ``x (2, ...)`` -> ``(2, ...)``."""
    return np.array([A * np.sin(a * np.pi * x[0]) * np.sin(b * np.pi * x[1]) for A, a, b in MODES])


def exact_grad(x: np.ndarray) -> np.ndarray:
    """``grad u``, ``(2, 2, ...)`` with ``[i, j] = d u_i / d x_j``."""
    out = []
    for A, a, b in MODES:
        sx, cx = np.sin(a * np.pi * x[0]), np.cos(a * np.pi * x[0])
        sy, cy = np.sin(b * np.pi * x[1]), np.cos(b * np.pi * x[1])
        out.append([A * a * np.pi * cx * sy, A * b * np.pi * sx * cy])
    return np.array(out)


def _second(x: np.ndarray):
    """``(uxx, uyy, uxy)`` per component."""
    res = []
    for A, a, b in MODES:
        sx, cx = np.sin(a * np.pi * x[0]), np.cos(a * np.pi * x[0])
        sy, cy = np.sin(b * np.pi * x[1]), np.cos(b * np.pi * x[1])
        res.append(
            (
                -A * (a * np.pi) ** 2 * sx * sy,
                -A * (b * np.pi) ** 2 * sx * sy,
                A * a * b * np.pi**2 * cx * cy,
            )
        )
    return res


def cauchy_force(lam: float, mu: float):
    def f(x: np.ndarray) -> np.ndarray:
        (u1xx, u1yy, u1xy), (u2xx, u2yy, u2xy) = _second(x)
        lap = np.array([u1xx + u1yy, u2xx + u2yy])
        grad_div = np.array([u1xx + u2xy, u1xy + u2yy])
        return -(mu * lap + (lam + mu) * grad_div)

    return f


def laplace_force(x: np.ndarray) -> np.ndarray:
    (u1xx, u1yy, _), (u2xx, u2yy, _) = _second(x)
    return -np.array([u1xx + u1yy, u2xx + u2yy])


def _S(t, k=0):
    """``sin^2(pi t)`` and its derivatives ``k = 1, 2, 3``."""
    p = np.pi
    return [
        np.sin(p * t) ** 2,
        p * np.sin(2 * p * t),
        2 * p**2 * np.cos(2 * p * t),
        -4 * p**3 * np.sin(2 * p * t),
    ][k]


def solenoidal(x: np.ndarray) -> np.ndarray:
    """Divergence-free ``u = curl psi``, ``psi = sin^2(pi x) sin^2(pi y)``; zero on the boundary."""
    return np.array([_S(x[0]) * _S(x[1], 1), -_S(x[0], 1) * _S(x[1])])


def solenoidal_grad(x: np.ndarray) -> np.ndarray:
    return np.array(
        [
            [_S(x[0], 1) * _S(x[1], 1), _S(x[0]) * _S(x[1], 2)],
            [-_S(x[0], 2) * _S(x[1]), -_S(x[0], 1) * _S(x[1], 1)],
        ]
    )


def solenoidal_force(mu: float):
    """``f = -mu Lap u`` (``grad div u = 0``): independent of lambda."""

    def f(x: np.ndarray) -> np.ndarray:
        lap1 = _S(x[0], 2) * _S(x[1], 1) + _S(x[0]) * _S(x[1], 3)
        lap2 = -(_S(x[0], 3) * _S(x[1]) + _S(x[0], 1) * _S(x[1], 2))
        return -mu * np.array([lap1, lap2])

    return f


def errors(sol, u=exact, grad=exact_grad) -> tuple[float, float]:
    """``(L2 error, H1-seminorm error)`` of a Solution against ``u`` (default :func:`exact`)."""
    from skfem import Basis, Functional

    fine = Basis(sol.mesh, sol.basis.elem, intorder=2 * sol.basis.elem.maxdeg + 3)
    uh = fine.interpolate(sol.u)

    @Functional
    def l2(w):
        d = w["uh"] - u(w.x)
        return d[0] ** 2 + d[1] ** 2

    @Functional
    def h1(w):
        d = w["uh"].grad - grad(w.x)
        return (d**2).sum(axis=(0, 1))

    return float(np.sqrt(l2.assemble(fine, uh=uh))), float(np.sqrt(h1.assemble(fine, uh=uh)))


def slope(h: list[float], e: list[float]) -> float:
    return float(np.polyfit(np.log(h), np.log(e), 1)[0])
