"""Run time against error of the second-gradient (Argyris) solver on the opposed-corner problem.

Problem (the paper's Fig 8): cells domain ``[-0.5, 11.5]^2``, rigid patches of
half-width 0.5 at ``(0, 0)`` and ``(11, 11)`` moved by ``(-U, -U)`` and
``(U, U)`` (``U = 1``; the problem is linear), ``E = 1``, ``nu = 0``, plane
strain, ``l = 1``; and the same with ``load = "point"``.

For each mesh of a refinement sequence the solver's own timings (mesh, basis,
assembly, solve) and the error at the 144 lattice nodes against the finest
mesh of the sequence, ``max |u - u_finest| / U``, are recorded.

Usage::

    .venv/bin/python benchmarks/fe_gradient.py [--quick] [--out bench.json]
"""

from __future__ import annotations

import argparse
import logging
import time
from typing import Any

import numpy as np

from comparisons.studies.benchmarks import save_json
from continuum.gradient import refine_towards, singular_points, solve_gradient
from continuum.mesh import square_mesh
from continuum.problem import Material, PatchLoad, PointLoad, Problem, Rectangle

log = logging.getLogger(__name__)

LATTICE = np.array([(i, j) for i in range(12) for j in range(12)], dtype=float)
CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
TARGET = 1e-4


def opposed_corners(load: str = "patch", U: float = 1.0) -> Problem:
    """The opposed-corner problem with patch or point loads."""
    if load == "patch":
        loads = (PatchLoad((0, 0), 0.5, (-U, -U)), PatchLoad((11, 11), 0.5, (U, U)))
    else:
        loads = (PointLoad((0, 0), (-U, -U)), PointLoad((11, 11), (U, U)))
    return Problem(CELLS, loads)


def _run(
    problem: Problem, level: int, depth: int, radius: float, material: Material
) -> dict[str, Any]:
    t0 = time.perf_counter()
    mesh = refine_towards(
        square_mesh(problem, level=level), singular_points(problem), depth, radius=radius
    )
    t_mesh = time.perf_counter() - t0
    t1 = time.perf_counter()
    sol = solve_gradient(problem, material, mesh=mesh)
    total = time.perf_counter() - t1 + t_mesh
    timings = dict(sol.timings)
    timings["mesh"] += t_mesh
    return {
        "level": level,
        "corner_refinement": depth,
        "corner_radius": radius,
        "ndofs": sol.ndofs,
        "triangles": int(sol.mesh.t.shape[1]),
        "energy": sol.energy,
        "timings": timings,
        "seconds": total,
        "residual": sol.info["residual"],
        "condition": sol.info["condition"],
        "values": sol.evaluate(LATTICE),
    }


def run_sequence(
    problem: Problem, steps: list[tuple[int, int, float]], material: Material, U: float = 1.0
) -> list[dict[str, Any]]:
    """Solve each ``(level, corner_refinement, radius)``; error against the last one."""
    rows = []
    for level, depth, radius in steps:
        row = _run(problem, level, depth, radius, material)
        log.info("level %d depth %d: %d DOFs %.2fs", level, depth, row["ndofs"], row["seconds"])
        rows.append(row)
    finest = rows[-1]["values"]
    for row in rows:
        row["error"] = float(np.abs(row.pop("values") - finest).max() / U)
    return rows


def run_gradient_bench(quick: bool = False) -> dict[str, Any]:
    """Time against lattice-node error for the patch and point loads.

    Parameters
    ----------
    quick : bool
        Shorter sequences (coarser finest mesh) for a smoke run.

    Returns
    -------
    dict
        Per load: the sequence rows (DOFs, timings, seconds, error vs the
        finest), and ``first_below_target``: the cheapest row with error
        <= 1e-4 (None if none), with its seconds.
    """
    material = Material(young=1.0, poisson=0.0, plane="strain", length=1.0)
    if quick:
        sequences = {
            "patch_uniform": [(0, 0, 2.0), (1, 0, 2.0)],
            "patch_corner": [(0, 0, 2.0), (0, 3, 2.0), (0, 6, 2.0)],
            "point": [(0, 0, 2.0), (1, 0, 2.0)],
        }
    else:
        # the corner sequence ends on a mesh refined in a wider zone (radius 3),
        # so "error vs finest" is not flattered by a finest mesh of the same kind
        sequences = {
            "patch_uniform": [(0, 0, 2.0), (1, 0, 2.0), (2, 0, 2.0)],
            "patch_corner": [
                (0, 0, 2.0),
                (0, 3, 2.0),
                (0, 6, 1.5),
                (0, 6, 2.0),
                (1, 6, 2.0),
                (1, 8, 3.0),
            ],
            "point": [(0, 0, 2.0), (1, 0, 2.0), (2, 0, 2.0)],
        }
    out: dict[str, Any] = {"target": TARGET, "machine_note": "wall-clock seconds, one run each"}
    for name, steps in sequences.items():
        load = "point" if name == "point" else "patch"
        rows = run_sequence(opposed_corners(load), steps, material)
        below = [r for r in rows[:-1] if r["error"] <= TARGET]
        out[name] = {
            "rows": rows,
            "first_below_target": min(below, key=lambda r: r["seconds"]) if below else None,
        }
    return out


def _table(result: dict[str, Any]) -> str:
    lines = []
    for name, block in result.items():
        if not isinstance(block, dict) or "rows" not in block:
            continue
        lines.append(f"{name}:")
        lines.append("  level depth radius   ndofs  mesh  basis  asm   solve  total   error")
        for r in block["rows"]:
            t = r["timings"]
            lines.append(
                f"  {r['level']:5d} {r['corner_refinement']:5d} {r['corner_radius']:6.1f} "
                f"{r['ndofs']:7d} "
                f"{t['mesh']:5.2f} {t['basis']:5.2f} {t['assembly']:5.2f} {t['solve']:6.2f} "
                f"{r['seconds']:6.2f}  {r['error']:.2e}"
            )
        best = block["first_below_target"]
        lines.append(
            "  first below 1e-4: "
            + (f"{best['ndofs']} DOFs in {best['seconds']:.2f} s" if best else "none")
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short sequences")
    parser.add_argument("--out", help="write the result as JSON here")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("skfem").setLevel(logging.WARNING)
    result = run_gradient_bench(quick=args.quick)
    print(_table(result))  # noqa: T201 - command-line output
    if args.out:
        save_json(args.out, result)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
