"""Numerical stress tests of the discrete model and the FE solvers (issue 6, item 3).

Every case is a function ``case(size) -> dict`` returning what it measured and
``ok``: whether the claim held. ``size`` is ``"fast"`` (the sizes of
``tests/test_stress.py``) or ``"large"`` (``centroid-fe stress``: 1e6 steps,
bigger lattices, finer meshes). :func:`run_stress` runs a selection and
returns one JSON-ready document.

Discrete claims: an unloaded lattice stays fixed to 1e-12 over 1e5 / 1e6 steps;
leader displacements of 1e3 lattice steps and velocities of 1e-6 per step stay
exactly linear; ``s_f`` just above and below 1 (immediate disintegration),
``rho_f = 0`` and every bond broken give no NaN; lattices smaller than the
interaction range and 1 x N strips agree with the numpy oracle; long runs are
bitwise reproducible (serial, ``prange``, any chunking); a state driven out of
floating-point range raises :class:`discrete.NumericalError` naming the step
and the element, and the step before is finite.

FE claims (each solve reports its relative residual and condition estimate):
``l -> 0`` and very large ``l`` of the gradient model, ``nu -> 0.5`` of the
Cauchy model, and Argyris meshes towards the round-off floor either return a
verified solution (residual below the solver's limit, finite values, the rigid
patch displacement reproduced) or raise :class:`continuum.ContinuumError`:
never garbage.
"""

from __future__ import annotations

import logging
import math
import re
import time
import warnings
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from ..errors import UserError

__all__ = ["CASES", "SIZES", "STRESS_FILE", "StressError", "run_stress", "load_stress",
           "solve_report", "nonfinite_run"]  # fmt: skip

log = logging.getLogger(__name__)

SIZES = ("fast", "large")
STRESS_FILE = "stress.json"


class StressError(UserError):
    """A stress study cannot run as asked (unknown case or size)."""


def _pick(size: str, fast: Any, large: Any) -> Any:
    if size not in SIZES:
        raise StressError(f"stress size {size!r} unknown; pick one of {list(SIZES)}")
    return fast if size == "fast" else large


def _model(shape, r=1, leaders=(), fracture=None, spacing=1.0, initial=None):
    from discrete import Initial, Lattice, Model

    return Model(
        Lattice(tuple(shape), order=r, spacing=spacing),
        initial=initial or Initial(),
        leaders=tuple(leaders),
        fracture=fracture,
    )


def _vertex(shape, motion):
    from discrete import LeaderGroup

    return LeaderGroup((tuple(n - 1 for n in shape),), motion)


# ------------------------------------------------------------------ discrete
def unloaded_fixed(size: str = "fast") -> dict:
    """An unloaded lattice (one leader held still) stays on its reference grid."""
    from discrete import LeaderGroup, Still, simulate

    steps = _pick(size, 100_000, 1_000_000)
    shape = _pick(size, (6, 6), (40, 40))
    rows = []
    for r in (1, 2):
        for a in (1.0, 0.1):
            model = _model(shape, r, [LeaderGroup(((0, 0),), Still())], spacing=a)
            t0 = time.perf_counter()
            res = simulate(model, steps=steps)
            dev = float(np.abs(res.positions - model.lattice.reference()).max())
            rows.append({"r": r, "spacing": a, "max_deviation": dev,
                         "seconds": time.perf_counter() - t0})  # fmt: skip
    worst = max(row["max_deviation"] for row in rows)
    return {"shape": list(shape), "steps": steps, "runs": rows, "max_deviation": worst,
            "limit": 1e-12, "ok": worst <= 1e-12}  # fmt: skip


def large_displacement(size: str = "fast") -> dict:
    """A vertex pulled by 1e3 lattice steps: finite and exactly 1e3 x the unit pull."""
    from discrete import Velocity, simulate

    shape = _pick(size, (8, 8), (50, 50))
    out = {"shape": list(shape), "runs": []}
    ok = True
    for r in (1, 2):
        mods = {u: _model(shape, r, [_vertex(shape, Velocity((u / 10, u / 10), until=10))])
                for u in (1.0, 1000.0)}  # fmt: skip
        res = {u: simulate(m, until_equilibrium=True, tol=1e-12 * u, max_steps=10**6)
               for u, m in mods.items()}  # fmt: skip
        X = mods[1.0].lattice.reference()
        u1 = res[1.0].positions - X
        u3 = res[1000.0].positions - X
        rel = float(np.abs(u3 - 1000.0 * u1).max() / 1000.0)
        finite = bool(np.all(np.isfinite(u3)))
        ok &= finite and rel <= 1e-8 and bool(res[1000.0].equilibrium_reached)
        out["runs"].append({"r": r, "steps": res[1000.0].t, "finite": finite,
                            "linearity_error_over_U": rel})  # fmt: skip
    out["ok"] = ok
    return out


def tiny_velocity(size: str = "fast") -> dict:
    """Velocity 1e-6 per step: the displacement is 1e-6 x that of velocity 1, to round-off."""
    from discrete import Velocity, simulate

    shape = _pick(size, (8, 8), (30, 30))
    steps = _pick(size, 2_000, 200_000)
    runs = []
    for r in (1, 2):
        got = {}
        for v in (1e-6, 1.0):
            m = _model(shape, r, [_vertex(shape, Velocity((v, v)))])
            got[v] = simulate(m, steps=steps).positions - m.lattice.reference()
        U = steps * 1e-6
        rel = float(np.abs(got[1e-6] - 1e-6 * got[1.0]).max() / U)
        runs.append(
            {"r": r, "relative_error": rel, "max_displacement": float(np.abs(got[1e-6]).max())}
        )
    worst = max(row["relative_error"] for row in runs)
    return {"shape": list(shape), "steps": steps, "runs": runs, "limit": 1e-8,
            "ok": worst <= 1e-8}  # fmt: skip


def _all_finite(res) -> bool:
    return bool(np.all(np.isfinite(res.state)))


def threshold_near_one(size: str = "fast") -> dict:
    """``s_f = 1 +- 1e-9`` and 0.5: no NaN; below 1 every bond breaks at step 1.

    Pulled runs only need to stay finite (a pull also shortens some bonds, which
    then break later); an unloaded body below 1 must disintegrate at step 1,
    since every bond sits at its rest length ``a_b |q - k| > s_f a_b |q - k|``.
    """
    from discrete import Fracture, LeaderGroup, Still, Velocity, simulate
    from discrete.fracture import bonds_of

    shape = _pick(size, (8, 8), (40, 40))
    steps = _pick(size, 300, 5_000)
    runs, ok = [], True
    for r in (1, 2):
        for sf in (1.0 + 1e-9, 1.0 - 1e-9, 0.5):
            for loaded in (True, False):
                lead = (_vertex(shape, Velocity((0.05, 0.05), until=50)) if loaded
                        else LeaderGroup(((0, 0),), Still()))  # fmt: skip
                m = _model(shape, r, [lead], fracture=Fracture(threshold=sf))
                res = simulate(m, steps=steps, record=("final", "energy"))
                n_bonds = bonds_of(m.lattice).m
                first = int(np.count_nonzero(res.broken_step == 1))
                finite = _all_finite(res) and bool(np.all(np.isfinite(res.energy)))
                if loaded:
                    good = finite
                elif sf < 1:
                    good = finite and first == n_bonds
                else:  # at rest and above 1: nothing breaks, nothing moves
                    good = finite and len(res.broken) == 0
                ok &= good
                runs.append({"r": r, "threshold": sf, "loaded": loaded, "bonds": n_bonds,
                             "broken": len(res.broken), "broken_at_step_1": first,
                             "finite": finite, "split": res.split, "ok": good})  # fmt: skip
    return {"shape": list(shape), "steps": steps, "runs": runs, "ok": ok}


def rho_zero(size: str = "fast") -> dict:
    """``rho_f = 0`` (the crack fictitious element on the element itself): finite."""
    from discrete import Fracture, Velocity, simulate

    shape = _pick(size, (10, 10), (40, 40))
    steps = _pick(size, 500, 20_000)
    runs, ok = [], True
    for r in (1, 2):
        m = _model(shape, r, [_vertex(shape, Velocity((0.05, 0.05), until=100))],
                   fracture=Fracture(threshold=1.05, rho=0.0))  # fmt: skip
        res = simulate(m, steps=steps)
        ok &= _all_finite(res) and len(res.broken) > 0
        runs.append({"r": r, "broken": len(res.broken), "finite": _all_finite(res)})
    return {"shape": list(shape), "steps": steps, "runs": runs, "ok": ok}


def every_bond_broken(size: str = "fast") -> dict:
    """Every bond a defect: finite; an element with only true neighbours never moves."""
    from discrete import Fracture, Velocity, simulate
    from discrete.fracture import bonds_of
    from discrete.lattice import Lattice

    shape = _pick(size, (8, 8), (40, 40))
    steps = _pick(size, 500, 20_000)
    runs, ok = [], True
    for r in (1, 2):
        b = bonds_of(Lattice(shape, order=r))
        pairs = b.pairs(np.arange(b.m))
        defects = tuple((tuple(p[0]), tuple(p[1])) for p in pairs.tolist())
        m = _model(shape, r, [_vertex(shape, Velocity((0.1, 0.1), until=100))],
                   fracture=Fracture(threshold=math.inf, defects=defects))  # fmt: skip
        res = simulate(m, steps=steps)
        X = m.lattice.reference()
        inner = X[r:-r, r:-r] if min(shape) > 2 * r else X[:0]
        moved = float(np.abs(res.positions[r:-r, r:-r] - inner).max()) if inner.size else 0.0
        good = _all_finite(res) and moved <= 1e-12 and len(res.broken) == b.m
        ok &= good
        runs.append({"r": r, "bonds": b.m, "inner_max_move": moved, "finite": _all_finite(res)})
    return {"shape": list(shape), "steps": steps, "runs": runs, "ok": ok}


def small_lattices(size: str = "fast") -> dict:
    """2x2 (and 1x1) with r = 2, 1 x N and N x 1 strips: kernel == numpy oracle, finite."""
    from discrete import Fracture, Velocity, simulate
    from discrete.oracle import oracle_run

    steps = _pick(size, 60, 400)
    n = _pick(size, 12, 60)
    cases = [((2, 2), 2), ((1, 1), 2), ((2, 2), 3), ((1, n), 1), ((1, n), 2), ((n, 1), 2),
             ((2, n), 2)]  # fmt: skip
    runs, ok = [], True
    for shape, r in cases:
        for frac in (None, Fracture(threshold=1.02)):
            m = _model(shape, r, [_vertex(shape, Velocity((0.02, 0.01), until=40))], fracture=frac)
            res = simulate(m, steps=steps)
            ref = oracle_run(m, steps)
            diff = float(np.abs(res.positions - ref["positions"]).max())
            good = _all_finite(res) and diff <= 1e-12 and len(res.broken) == len(ref["broken"])
            ok &= good
            runs.append({"shape": list(shape), "r": r, "fracture": frac is not None,
                         "kernel_vs_oracle": diff, "broken": len(res.broken)})  # fmt: skip
    return {"steps": steps, "runs": runs, "ok": ok}


def reproducible(size: str = "fast") -> dict:
    """A long fracture run gives bit-identical states: repeated, other chunk sizes."""
    from discrete import Fracture, LeaderGroup, Velocity, simulate

    shape = _pick(size, (16, 16), (64, 64))
    steps = _pick(size, 3_000, 100_000)
    lo = LeaderGroup(((shape[0] // 2 - 1, 0),), Velocity((-0.03, 0.03), until=steps // 3))
    hi = LeaderGroup(((shape[0] // 2, 0),), Velocity((0.03, 0.03), until=steps // 3))
    m = _model(shape, 1, [lo, hi], fracture=Fracture(threshold=1.12))
    runs = {
        "serial": simulate(m, steps=steps),
        "again": simulate(m, steps=steps),
        "chunk_1": simulate(m, steps=min(steps, 500), chunk=1),
        "chunk_997": simulate(m, steps=steps, chunk=997),
    }
    base = runs["serial"]
    same = {
        k: bool(r.state.tobytes() == base.state.tobytes()
                and np.array_equal(r.broken, base.broken)
                and np.array_equal(r.broken_step, base.broken_step))
        for k, r in runs.items() if k not in ("serial", "chunk_1")
    }  # fmt: skip
    short = simulate(m, steps=min(steps, 500))
    same["chunk_1"] = bool(runs["chunk_1"].state.tobytes() == short.state.tobytes())
    return {"shape": list(shape), "steps": steps, "broken": len(base.broken), "identical": same,
            "ok": all(same.values()) and len(base.broken) > 0}  # fmt: skip


_NONFINITE = re.compile(r"step (\d+), element \[(-?\d+), (-?\d+)\]")


def nonfinite_run(model, steps: int) -> dict:
    """Run ``model`` expecting a NumericalError; parse the step and element it names.

    Returns ``message``, ``step``, ``element`` (None when not named) and
    ``previous_step_finite`` (the state one step earlier, or ``C^0``, is finite).
    """
    from discrete import NumericalError, simulate

    out: dict = {"message": None, "step": None, "element": None, "previous_step_finite": None}
    try:
        simulate(model, steps=steps)
    except NumericalError as e:
        out["message"] = str(e)
        hit = _NONFINITE.search(str(e))
        if hit:
            out["step"] = int(hit.group(1))
            out["element"] = [int(hit.group(2)), int(hit.group(3))]
            step = out["step"]
            prev = model.x0() if step == 1 else simulate(model, steps=step - 1).state
            out["previous_step_finite"] = bool(np.all(np.isfinite(prev)))
    out["ok"] = out["step"] is not None and out["previous_step_finite"] is True
    return out


def nonfinite_guard(size: str = "fast") -> dict:
    """A state driven beyond float range: NumericalError names the step and element.

    ``scaled``: a finite start stretched to about 1.6e308, whose first centroids overflow.
    ``velocity``: a leader moving by 1e306 per step (finite over the 170 steps
    run); the sums next to it overflow after a dozen steps.
    """
    from discrete import Initial, LeaderGroup, Still, Velocity

    shape = _pick(size, (6, 6), (30, 30))
    runs = []
    # the start's largest coordinate is about 1.6e308: finite, but a sum of two overflows
    half = (max(shape) - 1) / 2
    for r in (1, 2):
        start = Initial(kind="scaled", factor=1.6e308 / half)
        m = _model(shape, r, [LeaderGroup(((0, 0),), Still())], initial=start)
        runs.append({"kind": "scaled", "r": r, **nonfinite_run(m, 10)})
        m = _model(shape, r, [_vertex(shape, Velocity((1e306, 1e306)))])
        runs.append({"kind": "velocity", "r": r, **nonfinite_run(m, 170)})
    return {"shape": list(shape), "runs": runs, "ok": all(row["ok"] for row in runs)}


# ------------------------------------------------------------------ FE
def _corner_problem(size: str = "large"):
    """Opposed corners on an ``n x n`` cells domain (n = 4 fast, 12 large as Fig 8)."""
    from continuum import Material, PatchLoad, Problem, Rectangle

    U = 0.1
    n = _pick(size, 4, 12)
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
    level = _pick(size, 1, 1)
    lengths = _pick(size, (1.0, 1e-3, 1e-6, 1e2), (1.0, 1e-2, 1e-4, 1e-6, 1e-9, 1e1, 1e2, 1e3, 1e4))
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
    """``nu -> 0.5``: P1 locks, P2 much less; every solve verified or raising; 0.5 refused."""
    from continuum import ContinuumError, solve_cauchy

    prob, Material = _corner_problem(size)
    level = _pick(size, 1, 2)
    nus = _pick(size, (0.3, 0.499, 0.49999), (0.3, 0.49, 0.499, 0.4999, 0.49999, 0.4999999))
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
    return {"level": level, "runs": runs, "poisson_half_refused": refused, "ok": ok and refused}


def argyris_floor(size: str = "fast") -> dict:
    """Argyris refinement towards the round-off floor: residual, condition, level differences.

    Uniform meshes (h = 1 a, no grading) refined level by level, on the 4 x 4
    (fast) or the paper's 12 x 12 (large) opposed-corner problem.
    """
    from continuum import square_mesh
    from continuum.gradient import solve_gradient

    prob, Material = _corner_problem(size)
    levels = _pick(size, (0, 1, 2, 3), (0, 1, 2, 3))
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
    return {"levels": list(levels), "runs": runs, "ok": ok}


CASES: dict[str, Callable[[str], dict]] = {
    "unloaded_fixed": unloaded_fixed,
    "large_displacement": large_displacement,
    "tiny_velocity": tiny_velocity,
    "threshold_near_one": threshold_near_one,
    "rho_zero": rho_zero,
    "every_bond_broken": every_bond_broken,
    "small_lattices": small_lattices,
    "reproducible": reproducible,
    "nonfinite_guard": nonfinite_guard,
    "gradient_length_limits": gradient_length_limits,
    "nearly_incompressible": nearly_incompressible,
    "argyris_floor": argyris_floor,
}


def run_stress(
    size: str = "large",
    only: Iterable[str] | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
    on_case: Callable[[dict], None] | None = None,
) -> dict:
    """Run stress cases and return ``{"size", "cases": {name: result}, "ok", "seconds"}``.

    ``on_case(doc)`` is called after every case with the document so far (the
    CLI writes it, so a long study that is stopped keeps what it measured).
    """
    if size not in SIZES:
        raise StressError(f"stress size {size!r} unknown; pick one of {list(SIZES)}")
    names = list(CASES) if only is None else [n.strip() for n in only if n.strip()]
    bad = [n for n in names if n not in CASES]
    if bad or not names:
        raise StressError(f"unknown stress cases {bad}; pick from {','.join(CASES)}")
    doc: dict = {"size": size, "cases": {}, "seconds": {}}
    for i, name in enumerate(names):
        t0 = time.perf_counter()
        log.info("stress: %s (%s)", name, size)
        try:
            doc["cases"][name] = CASES[name](size)
        except ImportError as e:  # a solver that has not landed
            doc["cases"][name] = {"ok": False, "error": f"not available: {e}"}
        doc["seconds"][name] = time.perf_counter() - t0
        doc["ok"] = all(c["ok"] for c in doc["cases"].values())
        doc["failed"] = [n for n, c in doc["cases"].items() if not c["ok"]]
        doc["complete"] = i + 1 == len(names)
        if on_case is not None:
            on_case(doc)
        if progress is not None:
            progress(i + 1, len(names))
    return doc


def load_stress(path) -> dict:
    """Read a ``stress.json`` (or the directory holding it) written by ``centroid-fe stress``.

    Raises
    ------
    StressError
        Missing file, not JSON, or not a stress document.
    """
    from ..io import read_json_document

    p, doc = read_json_document(
        path, STRESS_FILE, StressError, "stress results", "centroid-fe stress"
    )
    if not isinstance(doc, dict) or not {"size", "cases", "ok"} <= set(doc):
        raise StressError(f"{p}: not a stress document")
    return doc
