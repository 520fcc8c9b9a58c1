"""Cost of the paper's claim (Fig 8): a 12 x 12 lattice gives the continuum's shape cheaply.

The paper (section 1.3, Fig 8) says the discrete shape "is accurately
approximated ... with a very limited computational cost". Measured here on the
shipped opposed-corner scenes (``fig8-fni``, ``fig8-sni``):

* ``e_D``: the discrete equilibrium's shape error against the converged FE
  solution of each continuum model (rms and max over the lattice nodes, / U);
  the reference is the finest level of the sequence below;
* ``t_D``: the discrete model's time to give that shape, both as the paper
  computes it (time stepping until equilibrium, kernel time without
  compilation) and by the direct sparse equilibrium solve; medians;
* the FE refinement sequence of each model, starting from two uniform meshes
  coarser than the solvers' level 0 (levels -2, -1: mesh size side/2, side/4;
  level 0 is side/8 graded), so that the crude end where the FE error meets
  ``e_D`` is on the curve (wall time of mesh + assembly +
  solve + point evaluation, median of ``repeat``; error against the same
  reference), and ``t_FE(e_D)``: the time of the cheapest level whose own
  error is at most ``e_D``, i.e. what the FE needs to be as close to its limit
  as the lattice is. ``ratio = t_FE(e_D) / t_D``.

Run: ``python benchmarks/claim_cost.py [--quick] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import discrete
from comparisons.engine import continuum_setup, solve_model
from comparisons.scenes import load_scene
from comparisons.studies.benchmarks import save_json

#: Argyris solves grow fast: the second-gradient sequence uses at most this many levels
GRADIENT_LEVELS = 3
#: scene -> continuum models it is compared with
SCENES = {
    "fig8-fni": ("cauchy", "homogenized"),
    "fig8-sni": ("second_gradient", "homogenized"),
}


def _errors(u_a: np.ndarray, u_b: np.ndarray, scale: float) -> tuple[float, float]:
    e = np.linalg.norm(u_a - u_b, axis=1) / scale
    return float(np.sqrt(np.mean(e**2))), float(e.max())


def _discrete_times(model, repeat: int, tol: float) -> dict:
    discrete.simulate(model, steps=2)  # kernel load/compile outside the measurement
    step_t, step_wall, steps = [], [], 0
    for _ in range(repeat):
        w0 = time.perf_counter()
        res = discrete.simulate(model, until_equilibrium=True, tol=tol, max_steps=200_000)
        step_wall.append(time.perf_counter() - w0 - res.timings.get("compile", 0.0))
        step_t.append(res.timings["kernel"])
        steps = res.t
    direct_t = []
    for _ in range(repeat):
        d0 = time.perf_counter()
        x = discrete.equilibrium(model)
        direct_t.append(time.perf_counter() - d0)
    return {
        "positions": x,
        "stepped_positions": res.positions,
        "steps_to_equilibrium": int(steps),
        "stepping_kernel_seconds": statistics.median(step_t),
        "stepping_seconds": statistics.median(step_wall),
        "direct_seconds": statistics.median(direct_t),
    }


#: meshes coarser than the solvers' level 0: level -k is a uniform mesh (no grading) of
#: size side / 2^(3 - k), i.e. -1 -> side/4, -2 -> side/2 (level 0 is side/8, graded)
COARSE_LEVELS = (-2, -1)


def _solve_at(name: str, setup, level: int):
    """The FE solution of ``name`` at ``level`` (negative: the coarse uniform meshes)."""
    if level >= 0:
        return solve_model(name, setup.problem, setup.material, level=level)
    from continuum import get_model, square_mesh

    d = setup.problem.domain
    side = max(d.x1 - d.x0, d.y1 - d.y0)
    mesh = square_mesh(setup.problem, level=0, h0=side / 2 ** (3 + level), grading=False)
    # P2 where the model has a degree (the Argyris element has none)
    return get_model(name).solve(setup.problem, setup.material, mesh=mesh, degree=2)


def _fe_sequence(name, setup, probes, levels, repeat) -> list[dict]:
    rows = []
    for lv in levels:
        ts, vals, ndofs = [], None, None
        for _ in range(repeat):
            t0 = time.perf_counter()
            sol = _solve_at(name, setup, lv)
            vals = sol.evaluate(probes)
            ts.append(time.perf_counter() - t0)
            ndofs = int(sol.ndofs)
        rows.append({"level": lv, "ndofs": ndofs, "seconds": statistics.median(ts), "u": vals})
    return rows


def run_claim_cost_bench(
    scenes: dict | None = None,
    *,
    levels=(0, 1, 2, 3, 4),
    repeat: int = 3,
    tol: float = 1e-10,
) -> dict:
    """Measure the claim's cost; see the module docstring.

    Returns
    -------
    dict
        JSON-ready, per scene: ``discrete`` times and steps; per model the FE
        ``levels``/``ndofs``/``seconds``/``error_rms``/``error_max`` (against the
        finest), ``e_D`` (rms, max), ``fe_seconds_for_e_D`` (None when even the
        finest but one level is not as accurate) and ``ratio``.
    """
    scenes = SCENES if scenes is None else scenes
    levels = list(levels)
    out: dict = {"levels": levels, "repeat": repeat, "scenes": {}}
    for scene_name, models in scenes.items():
        scene = load_scene(scene_name)
        model = scene.model
        lat = model.lattice
        X = lat.reference().reshape(-1, 2)
        dt = _discrete_times(model, repeat, tol)
        u_d = dt.pop("positions").reshape(-1, 2) - X
        u_step = dt.pop("stepped_positions").reshape(-1, 2) - X
        setup = continuum_setup(model, scene.continuum)
        U = setup.scale
        dt["stepped_vs_direct_max"] = float(np.abs(u_step - u_d).max() / U)
        entry: dict = {"discrete": dt, "U": U, "models": {}}
        for name in models:
            try:
                lv = levels[:GRADIENT_LEVELS] if name == "second_gradient" else levels
                seq = _fe_sequence(name, setup, X, [*COARSE_LEVELS, *lv], repeat)
            except ImportError as e:  # a solver that has not landed
                entry["models"][name] = {"error": f"not available: {e}"}
                continue
            ref = seq[-1]["u"]
            e_rms, e_max = _errors(u_d, ref, U)
            errs = [_errors(row["u"], ref, U) for row in seq]
            m = {
                "levels": [row["level"] for row in seq],
                "ndofs": [row["ndofs"] for row in seq],
                "seconds": [row["seconds"] for row in seq],
                "error_rms": [e[0] for e in errs],
                "error_max": [e[1] for e in errs],
                "e_D_rms": e_rms,
                "e_D_max": e_max,
            }
            enough = [
                (row["seconds"], row["level"])
                for row, e in zip(seq[:-1], errs[:-1], strict=True)
                if e[0] <= e_rms
            ]
            best = min(enough) if enough else (None, None)
            m["fe_seconds_for_e_D"], m["fe_level_for_e_D"] = best
            # the coarsest level already as accurate: the FE figure is an upper bound
            m["coarsest_level_enough"] = bool(errs[0][0] <= e_rms)
            for kind in ("direct_seconds", "stepping_seconds"):
                m[f"ratio_vs_{kind.split('_')[0]}"] = (
                    m["fe_seconds_for_e_D"] / dt[kind] if m["fe_seconds_for_e_D"] else None
                )
            entry["models"][name] = m
        out["scenes"][scene_name] = entry
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="levels 0-3, one repeat")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    res = (
        run_claim_cost_bench(levels=(0, 1, 2, 3), repeat=1)
        if args.quick
        else run_claim_cost_bench()
    )
    for sname, entry in res["scenes"].items():
        d = entry["discrete"]
        print(
            f"{sname}: stepping {d['stepping_seconds'] * 1e3:.2f} ms ({d['steps_to_equilibrium']} "
            f"steps), direct {d['direct_seconds'] * 1e3:.2f} ms"
        )
        for name, m in entry["models"].items():
            if "error" in m:
                print(f"  {name}: {m['error']}")
                continue
            print(
                f"  {name}: e_D rms {m['e_D_rms']:.3e}; "
                f"FE errors {[f'{e:.1e}' for e in m['error_rms']]} "
                f"seconds {[f'{s:.3f}' for s in m['seconds']]} "
                f"-> t_FE(e_D) {m['fe_seconds_for_e_D']}"
            )
    if args.json:
        save_json(args.json, res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
