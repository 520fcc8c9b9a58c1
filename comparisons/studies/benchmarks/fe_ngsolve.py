"""NGSolve side of the Cauchy P2 benchmark, run in a separate interpreter.

Not part of the project: ``benchmarks/fe.py`` calls it with a Python that has
``ngsolve`` installed (a throwaway venv), passing an ``.npz`` with the very
mesh and loads scikit-fem used, so both codes solve the same discrete problem
(same triangles, same P2 space, same constrained DOFs).  Writes a JSON with
medians of the setup / assembly / solve times and the displacement at the probe
points, which must agree with the scikit-fem solution to round-off.

Usage: ``python fe_ngsolve.py IN.npz OUT.json [--repeat N] [--threads T]``
"""

from __future__ import annotations

import json
import statistics
import sys
import time

import numpy as np


def _mesh(p: np.ndarray, t: np.ndarray, region: np.ndarray, names: list[str]):
    from netgen.meshing import Mesh as NetgenMesh
    from ngsolve import Mesh

    ngm = NetgenMesh(dim=2)
    pts = np.column_stack((p.T, np.zeros(p.shape[1])))
    ngm.AddPoints(np.ascontiguousarray(pts))
    for k, name in enumerate(names):
        idx = ngm.AddRegion(name, dim=2)
        sel = np.ascontiguousarray(t[:, region == k].T.astype(np.int32))
        if len(sel):
            ngm.AddElements(dim=2, index=idx, data=sel, base=0)
    return Mesh(ngm)


def _run(data, inverse: str):
    import ngsolve as ngs

    E, nu = float(data["young"]), float(data["poisson"])
    lam, mu = float(data["lam"]), float(data["mu"])
    names = [str(s) for s in data["names"]]
    t0 = time.perf_counter()
    mesh = _mesh(data["p"], data["t"], data["region"], names)
    t_mesh = time.perf_counter() - t0

    t0 = time.perf_counter()
    fes = ngs.VectorH1(mesh, order=2)
    u, v = fes.TnT()

    def eps(w):
        return ngs.Sym(ngs.Grad(w))

    a = ngs.BilinearForm(fes, symmetric=True)
    a += (
        lam * ngs.Trace(eps(u)) * ngs.Trace(eps(v)) + 2 * mu * ngs.InnerProduct(eps(u), eps(v))
    ) * ngs.dx
    gfu = ngs.GridFunction(fes)
    part = ngs.GridFunction(fes)
    free = fes.FreeDofs()
    disp = data["disp"]
    for k, name in enumerate(names):
        if name.startswith("patch"):
            region = mesh.Materials(name)
            free &= ~fes.GetDofs(region)
            # Set() zeroes the vector outside `definedon`: add the disjoint patches up
            part.Set(ngs.CF(tuple(float(c) for c in disp[k])), definedon=region)
            gfu.vec.data += part.vec
    t_setup = time.perf_counter() - t0

    t0 = time.perf_counter()
    a.Assemble()
    t_asm = time.perf_counter() - t0

    t0 = time.perf_counter()
    r = -(a.mat * gfu.vec).Evaluate()
    inv = a.mat.Inverse(free, inverse=inverse)
    gfu.vec.data += inv * r
    t_solve = time.perf_counter() - t0

    pts = data["probes"]
    vals = np.array([gfu(mesh(float(x), float(y))) for x, y in pts])
    ndof = fes.ndof
    return t_mesh, t_setup, t_asm, t_solve, vals, ndof, E, nu


def main(argv: list[str]) -> int:
    import ngsolve as ngs

    src, out = argv[0], argv[1]
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 3
    threads = int(argv[argv.index("--threads") + 1]) if "--threads" in argv else 1
    data = np.load(src)
    results = {"ngsolve": ngs.__version__, "threads": threads, "inverses": {}}
    for inverse in ("sparsecholesky", "umfpack", "pardiso"):
        rows = []
        try:
            for _ in range(repeat):
                if threads > 1:
                    ngs.SetNumThreads(threads)
                    with ngs.TaskManager():
                        rows.append(_run(data, inverse))
                else:
                    rows.append(_run(data, inverse))
        except Exception as err:  # inverse type not compiled into this wheel
            results["inverses"][inverse] = {"error": str(err).splitlines()[0][:200]}
            continue
        med = [statistics.median(r[i] for r in rows) for i in range(4)]
        results["inverses"][inverse] = {
            "mesh": med[0],
            "setup": med[1],
            "assembly": med[2],
            "solve": med[3],
            "assembly_solve": statistics.median(r[2] + r[3] for r in rows),
            "ndof": rows[0][5],
            "u_probes": rows[0][4].tolist(),
        }
    with open(out, "w") as fh:
        json.dump(results, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
