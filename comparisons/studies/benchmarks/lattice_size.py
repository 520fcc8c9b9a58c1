"""Lattice size against error: the lattice equilibrium against its homogenized limit.

One geometry, scaled: the unit square ``[0, 1]^2`` with two opposed corner
blocks of side ``1/12`` pulled apart along the diagonal by ``(-U, -U)`` and
``(U, U)`` (``U`` relative to the side). An ``L x L`` lattice (``L`` a
multiple of 12, unit spacing) covers it cell by cell: true element ``k`` sits
at ``(k + 1/2) / L``, the leaders are the ``L/12 x L/12`` true elements of each
corner block, moved by ``+-U L`` lattice steps and held; the equilibrium is
solved directly (one sparse solve). The continuum is the homogenized limit
(each component harmonic, free boundary) with the two corner blocks as rigid
patches, solved once with P2 refined until the probe values change by less
than ``fe_tolerance`` (relative to ``U``) between two levels; the lattice error
is then far above the FE error.

Reported per ``L`` and range ``r``: ``rms`` and ``max`` of
``|u_D / L - u_C|`` at the lattice nodes divided by ``U``, the direct solve
time (median of ``repeat``), and the observed rate (least-squares slope of
``log error`` against ``log(1/L)``).

That fixed geometry puts each block's rigid edge on the cell faces, half a
step beyond the last leader node, and the error falls only at rate about 1.
:mod:`.lattice_geometry` adds a second geometry, identified: the same corners
as a scene, whose leader patch half-width (and boundary offset) are fitted to
the lattice at the smaller sizes and carried, once converged, to the larger.

Run: ``python benchmarks/lattice_size.py [--sizes 12 24 48 96] [--identify 12 24]
[--fit patch patch,offset] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

from comparisons.studies.benchmarks import save_json
from continuum import (
    Material,
    PatchLoad,
    Problem,
    Rectangle,
    solve_homogenized,
    solve_to_tolerance,
)
from discrete import Lattice, LeaderGroup, Model, Velocity, equilibrium

#: corner pull relative to the side of the square
U_REL = 0.05
#: the corner block is this fraction of the side (one element of the paper's 12 x 12)
BLOCK = 1.0 / 12.0
SIZES = (12, 24, 48, 96)


def continuum_problem(u_rel: float = U_REL) -> Problem:
    """The unit square with the two corner blocks as rigid patches."""
    h = BLOCK / 2
    return Problem(
        Rectangle(0.0, 1.0, 0.0, 1.0),
        (
            PatchLoad((h, h), h, (-u_rel, -u_rel)),
            PatchLoad((1.0 - h, 1.0 - h), h, (u_rel, u_rel)),
        ),
    )


def block_size(L: int) -> int:
    """Leaders per side of a corner block: ``L / 12``."""
    nb = round(L * BLOCK)
    if nb < 1 or abs(nb - L * BLOCK) > 1e-9:
        raise ValueError(f"L must be a multiple of {round(1 / BLOCK)} (got {L})")
    return nb


def lattice_model(L: int, r: int, u_rel: float = U_REL) -> Model:
    """``L x L`` lattice with the corner blocks as leaders, pulled by ``+-u_rel L`` and held."""
    nb = block_size(L)
    low = tuple((i, j) for i in range(nb) for j in range(nb))
    high = tuple((L - 1 - i, L - 1 - j) for i, j in low)
    v = u_rel * L
    return Model(
        Lattice((L, L), order=r),
        leaders=(
            LeaderGroup(low, Velocity((-v, -v), until=1)),
            LeaderGroup(high, Velocity((v, v), until=1)),
        ),
    )


def lattice_nodes(L: int) -> np.ndarray:
    """``(L*L, 2)`` true element positions mapped to the unit square (C order)."""
    g = (np.arange(L) + 0.5) / L
    return np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)


def evaluate_chunked(sol, points: np.ndarray, chunk: int = 2000) -> np.ndarray:
    """``sol.evaluate`` in chunks: scikit-fem's element finder allocates points x candidates."""
    parts = [sol.evaluate(points[i : i + chunk]) for i in range(0, len(points), chunk)]
    return np.concatenate(parts) if parts else np.zeros((0, 2))


def _rate(sizes, errors) -> float | None:
    ok = [(s, e) for s, e in zip(sizes, errors, strict=True) if e is not None and e > 0]
    if len(ok) < 2:
        return None
    x = np.log([1.0 / s for s, _ in ok])
    y = np.log([e for _, e in ok])
    return float(np.polyfit(x, y, 1)[0])


def run_lattice_size_bench(
    sizes=SIZES,
    orders=(1, 2),
    *,
    repeat: int = 3,
    fe_tolerance: float = 1e-3,
    fe_max_level: int = 3,
    u_rel: float = U_REL,
    identify: dict | None = None,
    identify_max: int | None = None,
    identify_level: int | None = None,
    identify_rms_move: float | None = None,
    identify_orders=None,
    cache=True,
) -> dict:
    """Measure lattice error against the homogenized continuum as ``L`` grows.

    Parameters
    ----------
    sizes : sequence of int
        Lattice sides, multiples of 12.
    orders : sequence of int
        Interaction ranges ``r``.
    repeat : int
        Direct solves per size (median time).
    fe_tolerance : float
        Target of the FE level-to-level difference at the finest lattice's nodes / ``U``.
    fe_max_level : int
    u_rel : float
        Corner pull relative to the side.
    identify : dict, optional
        Also the identified geometry (:mod:`.lattice_geometry`): per geometry
        (``"leaders"``, ``"block"``) and fitted set (``"patch"``,
        ``"patch+offset"``) the sides at which it is fitted; it is carried to
        the other sizes. ``None``: fixed geometry only.
    identify_max : int, optional
        Largest side of the identified geometry (default: every size).
    identify_level : int, optional
        Fix the identification's FE level (toy runs).
    identify_rms_move : float, optional
        Measure an identified row again on the next FE level while its rms
        moves by more than this fraction to the level after
        (:func:`.lattice_geometry.identified_geometry`, ``rms_move``).
    identify_orders : sequence of int, optional
        Ranges of the identified geometry (default: ``orders``).
    cache : comparisons.engine.FECache or bool
        FE cache of the identification (``True``: the default root).

    Returns
    -------
    dict
        JSON-ready: ``sizes``, ``fe`` (level, ndofs, estimate, seconds) and per
        ``r`` the lists ``rms``, ``max``, ``seconds``, ``elements`` and ``rate_rms``,
        ``rate_max``; with ``identify`` also ``identified``: per geometry the
        result of :func:`.lattice_geometry.identified_geometry`.
    """
    sizes = [int(s) for s in sizes]
    problem = continuum_problem(u_rel)
    probes_fine = lattice_nodes(min(48, max(sizes)))  # where the FE tolerance is checked
    t0 = time.perf_counter()
    fe = solve_to_tolerance(
        lambda lv: solve_homogenized(problem, Material(), degree=2, level=lv, condition=False),
        probes_fine,
        tolerance=fe_tolerance,
        scale=u_rel,
        max_level=fe_max_level,
    )
    fe_seconds = time.perf_counter() - t0
    out: dict = {
        "problem": (
            "unit square, opposed corner blocks of side 1/12 pulled apart by "
            f"({u_rel}, {u_rel}) each; lattice L x L at (k + 1/2)/L; homogenized P2"
        ),
        "u_rel": u_rel,
        "sizes": sizes,
        "fe": {
            "level": int(fe.level),
            "ndofs": int(fe.ndofs),
            "estimate": float(fe.error_estimate),
            "seconds": fe_seconds,
        },
        "orders": {},
    }
    for r in orders:
        rows = {"rms": [], "max": [], "seconds": [], "elements": []}
        for L in sizes:
            model = lattice_model(L, r, u_rel)
            ts = []
            for _ in range(max(1, repeat)):
                s0 = time.perf_counter()
                x = equilibrium(model)
                ts.append(time.perf_counter() - s0)
            X = model.lattice.reference().reshape(-1, 2)
            u_d = (x.reshape(-1, 2) - X) / L
            u_c = evaluate_chunked(fe, lattice_nodes(L))
            err = np.linalg.norm(u_d - u_c, axis=1) / u_rel
            rows["rms"].append(float(np.sqrt(np.mean(err**2))))
            rows["max"].append(float(err.max()))
            rows["seconds"].append(statistics.median(ts))
            rows["elements"].append(L * L)
        rows["rate_rms"] = _rate(sizes, rows["rms"])
        rows["rate_max"] = _rate(sizes, rows["max"])
        out["orders"][str(r)] = rows
    if identify:
        from .lattice_geometry import identified_geometry

        out["identified"] = {}
        for geometry, sides in identify.items():
            t0 = time.perf_counter()
            res = identified_geometry(
                [s for s in sizes if identify_max is None or s <= identify_max],
                sides,
                orders if identify_orders is None else identify_orders,
                block=block_size,
                u_rel=u_rel,
                fits=[tuple(k.split("+")) for k in sides],
                tolerance=fe_tolerance,
                level=identify_level,
                cache=cache,
                rate=_rate,
                geometry=geometry,
                rms_move=identify_rms_move,
            )
            res["seconds"] = time.perf_counter() - t0
            out["identified"][geometry] = res
    return out


def _e(value) -> str:
    """A measured value for the terminal; a failed solve's missing one as a dash."""
    return "-" if value is None else f"{value:.3e}"


def _print_identified(geometry: str, r: str, key: str, rows: dict) -> None:
    for i, L in enumerate(rows["L"]):
        vals = ", ".join(f"{n} {v[i]:.4f}" for n, v in rows["parameters"].items())
        print(
            f"{geometry} r={r} {key} L={L:4d} ({rows['source'][i]}): {vals}; rms "
            f"{_e(rows['rms'][i])} (next level {_e(rows['rms_finer'][i])}, fixed "
            f"{_e(rows['rms_fixed'][i])}), FE level {rows['level'][i]}"
        )
    print(
        f"{geometry} r={r} {key}: rate rms {rows['rate_rms']}, next level "
        f"{rows['rate_rms_finer']}, fixed {rows['rate_rms_fixed']}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--identify",
        type=int,
        nargs="*",
        default=[],
        help="sides at which to identify the geometry (carried to the others)",
    )
    ap.add_argument(
        "--fit", nargs="+", default=["patch"], help="fitted sets, e.g. patch patch,offset"
    )
    ap.add_argument("--geometry", nargs="+", default=["block"], help="leaders and/or block")
    ap.add_argument(
        "--level",
        type=int,
        default=None,
        help="one FE level for the identified geometry (default: by the tolerance)",
    )
    ap.add_argument(
        "--rms-move",
        type=float,
        default=None,
        help="measure a row on the next FE level while its rms moves more than this fraction",
    )
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    sides = {f.replace(",", "+"): args.identify for f in args.fit}
    res = run_lattice_size_bench(
        args.sizes,
        repeat=args.repeat,
        identify={g: sides for g in args.geometry} if args.identify else None,
        identify_level=args.level,
        identify_rms_move=args.rms_move,
    )
    print(
        f"FE: level {res['fe']['level']}, {res['fe']['ndofs']} dofs, "
        f"est {res['fe']['estimate']:.1e}"
    )
    for r, rows in res["orders"].items():
        for L, e, m, s in zip(res["sizes"], rows["rms"], rows["max"], rows["seconds"], strict=True):
            print(f"r={r} L={L:4d}: rms {e:.3e} max {m:.3e}  {s * 1e3:.1f} ms")
        rr, rm = rows["rate_rms"], rows["rate_max"]
        print(
            f"r={r}: rate rms {rr if rr is None else round(rr, 2)}, "
            f"max {rm if rm is None else round(rm, 2)}"
        )
    for geometry, ident in res.get("identified", {}).items():
        for r, per_fit in ident["orders"].items():
            for key, rows in per_fit.items():
                _print_identified(geometry, r, key, rows)
    if args.json:
        save_json(args.json, res)
    return 0 if all(math.isfinite(v) for rows in res["orders"].values() for v in rows["rms"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
