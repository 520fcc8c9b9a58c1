"""Stress cases of the discrete model: each ``case(size) -> dict`` with ``ok``.

An unloaded lattice stays fixed to 1e-12 over 1e5 / 1e6 steps; leader
displacements of 1e3 lattice steps and velocities of 1e-6 per step stay
exactly linear; ``s_f`` just above and below 1 (immediate disintegration),
``rho_f = 0`` and every bond broken give no NaN; lattices smaller than the
interaction range and 1 x N strips agree with the numpy oracle; long runs are
bitwise reproducible (repeated, any chunking); a state driven out of
floating-point range raises :class:`discrete.NumericalError` naming the step
and the element, and the step before is finite.
"""

from __future__ import annotations

import math
import re
import time

import numpy as np

from ._stress_sizes import pick

__all__ = ["nonfinite_run"]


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


def unloaded_fixed(size: str = "fast") -> dict:
    """An unloaded lattice (one leader held still) stays on its reference grid."""
    from discrete import LeaderGroup, Still, simulate

    steps = pick(size, 100_000, 1_000_000)
    shape = pick(size, (6, 6), (40, 40))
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

    shape = pick(size, (8, 8), (50, 50))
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

    shape = pick(size, (8, 8), (30, 30))
    steps = pick(size, 2_000, 200_000)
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

    shape = pick(size, (8, 8), (40, 40))
    steps = pick(size, 300, 5_000)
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

    shape = pick(size, (10, 10), (40, 40))
    steps = pick(size, 500, 20_000)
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

    shape = pick(size, (8, 8), (40, 40))
    steps = pick(size, 500, 20_000)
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

    steps = pick(size, 60, 400)
    n = pick(size, 12, 60)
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

    shape = pick(size, (16, 16), (64, 64))
    steps = pick(size, 3_000, 100_000)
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

    shape = pick(size, (6, 6), (30, 30))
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
