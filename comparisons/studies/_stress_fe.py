"""Stress cases of the FE solvers: each ``case(size) -> dict`` with ``ok``.

``l -> 0`` and very large ``l`` of the gradient model, ``nu -> 0.5`` of the
Cauchy model, and Argyris meshes towards the round-off floor. Every solve goes
through :func:`solve_report`, which records its relative residual and
condition estimate and checks it for garbage (residual below the solver's
limit, finite values, the rigid patch displacement reproduced), or records
the :class:`continuum.ContinuumError` it raised: never garbage.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from ._stress_sizes import pick

__all__ = ["solve_report"]


def _corner_problem(size: str = "large"):
    """Opposed corners on an ``n x n`` cells domain (n = 4 fast, 12 large as Fig 8)."""
    from continuum import Material, PatchLoad, Problem, Rectangle

    U = 0.1
    n = pick(size, 4, 12)
    far = n - 1.0
    prob = Problem(
        Rectangle(-0.5, far + 0.5, -0.5, far + 0.5),
        (PatchLoad((0.0, 0.0), 0.5, (-U, -U)), PatchLoad((far, far), 0.5, (U, U))),
    )
    return prob, Material


def _mesh_kw(problem, size: str, level: int) -> dict:
    """Fast: a coarse uniform mesh (h = 1, no grading) refined ``level`` times; large: the
    solvers' default graded mesh at ``level``."""
    if size == "large":
        return {"level": level}
    from continuum import square_mesh

    return {"mesh": square_mesh(problem, level=level, h0=1.0, grading=False)}


def solve_report(solve: Callable[[], Any], problem) -> dict:
    """Run one FE solve; report residual, condition and a garbage check, or the raised error.

    The garbage check evaluates the solution at the centre of every patch
    load, where it must equal the prescribed displacement (to 1e-8 U), and
    requires finite values at the lattice-like probe grid.
    """
    from continuum import ContinuumError, PatchLoad

    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = solve()
    except ContinuumError as e:
        return {"raised": str(e), "ok": bool(str(e)), "seconds": time.perf_counter() - t0}
    U = problem.scale
    patches = [ld for ld in problem.loads if isinstance(ld, PatchLoad)]
    centres = np.array([ld.centre for ld in patches], dtype=float)
    want = np.array([ld.displacement for ld in patches], dtype=float)
    got = sol.evaluate(centres)
    d = problem.domain
    gx, gy = np.meshgrid(np.linspace(d.x0, d.x1, 9), np.linspace(d.y0, d.y1, 9))
    vals = sol.evaluate(np.column_stack([gx.ravel(), gy.ravel()]))
    patch_err = float(np.abs(got - want).max() / U)
    info = sol.info
    res = info.get("residual")
    finite = bool(np.all(np.isfinite(vals)) and np.all(np.isfinite(sol.u)))
    return {
        "residual": res,
        "condition": info.get("condition"),
        "solver": info.get("solver"),
        "ndofs": int(sol.ndofs),
        "energy": float(sol.energy),
        "patch_error_over_U": patch_err,
        "finite": finite,
        "ok": finite and patch_err <= 1e-8 and res is not None and res <= 1e-8,
        "seconds": time.perf_counter() - t0,
        "values": vals,
    }


def _strip(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "values"}


def gradient_length_limits(size: str = "fast") -> dict:
    """``l -> 0`` tends to the Cauchy solution; very large ``l`` stays verified or raises."""
    from continuum import solve_cauchy
    from continuum.gradient import solve_gradient

    prob, Material = _corner_problem(size)
    level = pick(size, 1, 1)
    lengths = pick(size, (1.0, 1e-3, 1e-6, 1e2), (1.0, 1e-2, 1e-4, 1e-6, 1e-9, 1e1, 1e2, 1e3, 1e4))
    kw = _mesh_kw(prob, size, level)
    kw_c = _mesh_kw(prob, size, level + 1)
    cauchy = solve_report(lambda: solve_cauchy(prob, Material(), degree=2, **kw_c), prob)
    runs, ok = [], cauchy["ok"]
    for ell in lengths:
        row = solve_report(lambda ell=ell: solve_gradient(prob, Material(length=ell), **kw), prob)
        if "values" in row and "values" in cauchy:
            row["difference_to_cauchy_over_U"] = float(
                np.abs(row["values"] - cauchy["values"]).max() / prob.scale
            )
        ok &= row["ok"]
        runs.append({"length": ell, **_strip(row)})
    # l -> 0: the difference to Cauchy falls well below that at l = a and settles
    # (what remains is the discretisation difference of the two elements)
    d = {r["length"]: r.get("difference_to_cauchy_over_U") for r in runs}
    tiny = [d[ell] for ell in sorted(d) if ell <= 1e-3 and d[ell] is not None]
    approach = bool(
        d.get(1.0) is not None
        and len(tiny) >= 2
        and max(tiny) < 0.5 * d[1.0]
        and max(tiny) - min(tiny) < 0.1 * d[1.0]
    )
    return {"level": level, "cauchy": _strip(cauchy), "runs": runs,
            "tends_to_cauchy": approach, "ok": ok and approach}  # fmt: skip


def nearly_incompressible(size: str = "fast") -> dict:
    """``nu -> 0.5``: P1 locks, P2 much less; every solve verified or raising; 0.5 refused.

    The well-posed end (the first ``nu``, 0.3) must be solved and verified by both
    elements: a study in which every solve raised has shown nothing.
    """
    from continuum import ContinuumError, solve_cauchy

    prob, Material = _corner_problem(size)
    level = pick(size, 1, 2)
    nus = pick(size, (0.3, 0.499, 0.49999), (0.3, 0.49, 0.499, 0.4999, 0.49999, 0.4999999))
    runs, ok = [], True
    for nu in nus:
        row = {"poisson": nu}
        vals = {}
        for deg in (1, 2):
            rep = solve_report(
                lambda nu=nu, deg=deg: solve_cauchy(
                    prob, Material(poisson=nu), degree=deg, **_mesh_kw(prob, size, level + 2 - deg)
                ),
                prob,
            )
            ok &= rep["ok"]
            vals[deg] = rep.get("values")
            row[f"p{deg}"] = _strip(rep)
        if vals[1] is not None and vals[2] is not None:
            row["p1_vs_p2_over_U"] = float(np.abs(vals[1] - vals[2]).max() / prob.scale)
        runs.append(row)
    try:
        Material(poisson=0.5)
        refused = False
    except ContinuumError:
        refused = True
    solved = all("raised" not in runs[0][f"p{deg}"] for deg in (1, 2))
    return {"level": level, "runs": runs, "poisson_half_refused": refused,
            "ok": ok and refused and solved}  # fmt: skip


def argyris_floor(size: str = "fast") -> dict:
    """Argyris refinement towards the round-off floor: residual, condition, level differences.

    Uniform meshes (h = 1 a, no grading) refined level by level, on the 4 x 4
    (fast) or the paper's 12 x 12 (large) opposed-corner problem. The coarsest
    mesh, far from the floor, must be solved and verified (a study in which
    every solve raised has shown nothing).
    """
    from continuum import square_mesh
    from continuum.gradient import solve_gradient

    prob, Material = _corner_problem(size)
    levels = pick(size, (0, 1, 2, 3), (0, 1, 2, 3))
    runs, ok, prev = [], True, None
    for lv in levels:
        kw = {"mesh": square_mesh(prob, level=lv, h0=1.0, grading=False)}
        row = solve_report(lambda kw=kw: solve_gradient(prob, Material(), **kw), prob)
        if prev is not None and "values" in row and "values" in prev:
            row["difference_to_previous_over_U"] = float(
                np.abs(row["values"] - prev["values"]).max() / prob.scale
            )
        ok &= row["ok"]
        prev = row
        runs.append({"level": lv, **_strip(row)})
    return {"levels": list(levels), "runs": runs, "ok": ok and "raised" not in runs[0]}
