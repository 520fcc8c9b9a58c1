"""FE benchmark: time against error for the Cauchy and homogenized solvers.

On the paper's opposed-corner problem (cells domain ``[-0.5, 11.5]^2``, patches
of half-width 0.5 at (0, 0) and (11, 11) moved by ``(-U, -U)`` and ``(U, U)``):

* refinement sequences of Cauchy P1, Cauchy P2 and homogenized P2: DOFs, time
  per phase (mesh, basis, assembly, solve; medians of ``repeat`` runs), error at
  the 144 lattice nodes against the finest level and against the Richardson
  extrapolation, observed rates;
* the direct / AMG-CG crossover (solve time against free DOFs);
* Cauchy P2 at about 1e5 DOFs against NGSolve on the very same mesh, in the
  same run: NGSolve is called in a subprocess with a Python that has it
  (the interpreter named by ``$NGSOLVE_PYTHON``); "not available" otherwise.

Run: ``python benchmarks/fe.py [--out bench_fe.json] [--repeat 3] [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from comparisons.studies.benchmarks import save_json
from continuum import (
    Material,
    PatchLoad,
    Problem,
    Rectangle,
    refinement_study,
    solve_cauchy,
    solve_homogenized,
    square_mesh,
)
from continuum.mesh import patch_elements

U = 0.1
LATTICE = np.stack(np.meshgrid(np.arange(12.0), np.arange(12.0), indexing="ij"), -1).reshape(-1, 2)
NGSOLVE_WORKER = Path(__file__).with_name("fe_ngsolve.py")


def opposed_corners() -> Problem:
    return Problem(
        Rectangle(-0.5, 11.5, -0.5, 11.5),
        (PatchLoad((0.0, 0.0), 0.5, (-U, -U)), PatchLoad((11.0, 11.0), 0.5, (U, U))),
    )


def _sequences(levels, repeat: int, material: Material) -> dict:
    problem = opposed_corners()
    models = {
        "cauchy_p1": lambda lv: solve_cauchy(
            problem, material, degree=1, level=lv, condition=False
        ),
        "cauchy_p2": lambda lv: solve_cauchy(
            problem, material, degree=2, level=lv, condition=False
        ),
        "homogenized_p2": lambda lv: solve_homogenized(
            problem, material, degree=2, level=lv, condition=False
        ),
    }
    out = {}
    for name, solve in models.items():
        p1_levels = [lv + 1 for lv in levels] if name == "cauchy_p1" else list(levels)
        out[name] = refinement_study(solve, LATTICE, p1_levels, scale=U, repeat=repeat)
    return out


def _crossover(levels, repeat: int, material: Material) -> dict:
    problem = opposed_corners()
    rows = []
    for lv in levels:
        mesh = square_mesh(problem, level=lv)
        row = {"level": lv}
        for solver in ("direct", "amg"):
            times = []
            for _ in range(repeat):
                sol = solve_cauchy(problem, material, mesh=mesh, solver=solver, condition=False)
                times.append(sol.timings["solve"])
            row[solver] = statistics.median(times)
            row["free_dofs"] = sol.info["free_dofs"]
            row[f"{solver}_iterations"] = sol.info.get("iterations")
        rows.append(row)
    return {"rows": rows}


def _ngsolve_python() -> str | None:
    cand = os.environ.get("NGSOLVE_PYTHON")
    if cand and Path(cand).exists():
        probe = subprocess.run([cand, "-c", "import ngsolve"], capture_output=True)
        if probe.returncode == 0:
            return cand
    return None


def _versus_ngsolve(repeat: int, material: Material, h0: float, level: int) -> dict:
    problem = opposed_corners()
    mesh = square_mesh(problem, level=level, h0=h0)
    runs = [
        solve_cauchy(problem, material, degree=2, mesh=mesh, solver="direct", condition=False)
        for _ in range(repeat)
    ]
    ours = {
        key: statistics.median(r.timings[key] for r in runs)
        for key in ("mesh", "basis", "assembly", "solve")
    }
    ours["assembly_solve"] = statistics.median(
        r.timings["assembly"] + r.timings["solve"] for r in runs
    )
    ours["ndofs"] = runs[0].ndofs
    result = {"scikit_fem": ours, "h0": h0, "level": level}
    py = _ngsolve_python()
    if py is None:
        result["ngsolve"] = "not available"
        return result
    region = np.full(mesh.nelements, 2)
    for k, load in enumerate(problem.loads):
        region[patch_elements(mesh, load, problem.domain)] = k
    lam, mu = material.lame()
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.json"
        np.savez(
            src,
            p=mesh.p,
            t=mesh.t,
            region=region,
            names=np.array(["patch0", "patch1", "body"]),
            disp=np.array([[-U, -U], [U, U], [0.0, 0.0]]),
            young=material.young,
            poisson=material.poisson,
            lam=lam,
            mu=mu,
            probes=LATTICE,
        )
        proc = subprocess.run(
            [py, str(NGSOLVE_WORKER), str(src), str(dst), "--repeat", str(repeat)],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            result["ngsolve"] = f"failed: {proc.stderr.strip().splitlines()[-1:]}"
            return result
        ng = json.loads(dst.read_text())
    u_ours = runs[0].evaluate(LATTICE)
    for inv in ng["inverses"].values():
        if "u_probes" in inv:
            inv["max_difference_over_U"] = float(
                np.abs(np.array(inv.pop("u_probes")) - u_ours).max() / U
            )
    result["ngsolve"] = ng
    best = min(
        (v["assembly_solve"] for v in ng["inverses"].values() if "assembly_solve" in v),
        default=None,
    )
    if best:
        result["ratio_assembly_solve_vs_best_ngsolve"] = ours["assembly_solve"] / best
    return result


def run_fe_bench(
    *,
    levels=(0, 1, 2, 3),
    repeat: int = 3,
    material: Material | None = None,
    ngsolve_h0: float = 1.0,
    ngsolve_level: int = 2,
) -> dict:
    """Run the whole FE benchmark and return a JSON-ready dict (seconds, relative errors)."""
    material = material or Material(young=1.0, poisson=0.3)
    t0 = time.perf_counter()
    out = {
        "problem": "opposed corners, cells domain [-0.5, 11.5]^2, patches 0.5, U = 0.1",
        "material": {"young": material.young, "poisson": material.poisson, "plane": material.plane},
        "repeat": repeat,
        "sequences": _sequences(levels, repeat, material),
        "crossover": _crossover(levels, repeat, material),
        "versus_ngsolve": _versus_ngsolve(repeat, material, ngsolve_h0, ngsolve_level),
    }
    out["seconds"] = time.perf_counter() - t0
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="reports/bench_fe.json")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="levels 0-2 only")
    args = ap.parse_args(argv)
    levels = (0, 1, 2) if args.quick else (0, 1, 2, 3)
    res = run_fe_bench(levels=levels, repeat=args.repeat)
    save_json(args.out, res)
    for name, seq in res["sequences"].items():
        print(f"{name}: ndofs {seq['ndofs']}")
        errs = " ".join(f"{e:.2e}" for e in seq["error_finest"])
        secs = " ".join(f"{s:.3f}" for s in seq["seconds"])
        print(f"   error vs finest {errs}  rate {seq['rate']}")
        print(f"   seconds {secs}")
    for row in res["crossover"]["rows"]:
        print("crossover", row)
    print("versus ngsolve", json.dumps(res["versus_ngsolve"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
