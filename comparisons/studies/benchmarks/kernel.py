"""Kernel throughput against the project's plain C sweep (``comparisons/studies/csweep/sweep.c``).

Both run the C scene (L x L, range r, leader (L-1, L-1) moving by (0.01, 0.01)
per step, no fracture) in one process, interleaved repeat by repeat; the kernel
also runs it with fracture bookkeeping on (threshold high enough that nothing
breaks). Reported: element updates per second (``steps * L^2 / seconds`` as the
C program counts them; ours is the kernel time of :func:`discrete.simulate`, the
C figure its own loop timer), the ratio to C of the medians of ``repeats`` runs
(and of the minima, steadier on a loaded machine), fracture/plain, and the
checksum agreement. A roofline estimate puts ours against the machine: the
additions per element update of the kernel's algorithm (line sums, box sums
and the self term: ``2r + 2r + 1`` per coordinate for the plain ball of radius
r <= 2, ``2r + 2 + 1`` with a sliding box for r >= 3, against ``(2r+1)^2`` per
coordinate for the naive C loop) times the
elements, divided by the add throughput measured here with a small numba loop
(independent scalar additions).

Usage::

    python benchmarks/kernel.py [--repeats 5] [--quick]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from numba import njit

from comparisons.studies.benchmarks import save_json
from discrete import Fracture, Lattice, LeaderGroup, Model, Velocity, simulate

#: the project's naive C sweep (override with $CENTROID_SWEEP_C)
SWEEP_C = Path(
    os.environ.get(
        "CENTROID_SWEEP_C",
        Path(__file__).resolve().parents[1] / "csweep" / "sweep.c",
    )
)


@njit(cache=True)
def _adds(n):
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    for _ in range(n):
        a0 += 1e-9
        a1 += 1e-9
        a2 += 1e-9
        a3 += 1e-9
        a4 += 1e-9
        a5 += 1e-9
        a6 += 1e-9
        a7 += 1e-9
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7


def add_throughput(n: int = 50_000_000) -> float:
    """Independent float64 scalar additions per second on one core (best of 3)."""
    _adds(10)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        _adds(n)
        best = min(best, time.perf_counter() - t0)
    return 8 * n / best


def adds_per_update(r: int, d: int = 2) -> tuple[int, int]:
    """Additions per element update (both coordinates): (ours, naive C)."""
    ours = d * (2 * r + (2 * r if r <= 2 else 2) + 1)
    naive = d * (2 * r + 1) ** d
    return ours, naive


def _ratio(num: float, den: float) -> float:
    """``num / den``, NaN when a run was too short to time (sweep.c prints 4 decimals)."""
    return num / den if den > 0 else float("nan")

#: (L, r, steps) of the comparison
CASES = [
    (12, 1, 100_000),
    (12, 2, 100_000),
    (50, 1, 5_000),
    (50, 2, 5_000),
    (200, 1, 500),
    (200, 2, 500),
]


def build_sweep(src: Path = SWEEP_C, outdir: Path | None = None) -> Path | None:
    """Compile ``sweep.c`` with the system ``cc -O2``; ``None`` without a compiler or source."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None or not src.exists():
        return None
    outdir = Path(outdir or tempfile.mkdtemp(prefix="centroid-sweep-"))
    exe = outdir / "sweep"
    subprocess.run([cc, "-O2", "-o", str(exe), str(src)], check=True)
    return exe


def run_sweep(exe: Path, L: int, r: int, steps: int) -> dict:
    """Run the C sweep once; its own timing (the loop only) and checksum."""
    out = subprocess.run([str(exe), str(L), str(r), str(steps)], capture_output=True, text=True)
    out.check_returncode()
    fields = dict(re.findall(r"(\w+)=(\S+)", out.stdout))
    return {"seconds": float(fields["seconds"]), "checksum": float(fields["checksum"])}


def c_scene(L: int, r: int, steps: int, *, fracture: bool = False) -> Model:
    """The C sweep's scene as a :class:`Model`."""
    lead = LeaderGroup(((L - 1, L - 1),), Velocity((0.01, 0.01), until=steps))
    frac = Fracture(threshold=1e6) if fracture else None
    return Model(Lattice((L, L), order=r), leaders=(lead,), fracture=frac)


def run_kernel(L: int, r: int, steps: int, *, fracture: bool = False):
    res = simulate(c_scene(L, r, steps, fracture=fracture), steps=steps)
    return res.timings["kernel"], float(res.positions.sum())


def run_kernel_bench(cases=None, repeats: int = 5, sweep: Path | None = None) -> dict:
    """Measure kernel vs C on every case; return a JSON-able dict.

    Parameters
    ----------
    cases : list of (L, r, steps), optional
    repeats : int
        Runs per variant; the median is reported.
    sweep : Path, optional
        A built sweep executable (built here if absent).
    """
    cases = CASES if cases is None else cases
    exe = sweep or build_sweep()
    adds_s = add_throughput()
    run_kernel(12, 1, 10)  # load / compile outside the measurement
    run_kernel(12, 1, 10, fracture=True)
    rows = []
    for L, r, steps in cases:
        n_upd = steps * L * L
        row: dict = {"L": L, "r": r, "steps": steps}
        times: dict[str, list[float]] = {"plain": [], "fracture": [], "c": []}
        for _ in range(repeats):  # interleaved, so a load spike hits every variant alike
            t, row["plain_checksum"] = run_kernel(L, r, steps)
            times["plain"].append(t)
            t, row["fracture_checksum"] = run_kernel(L, r, steps, fracture=True)
            times["fracture"].append(t)
            if exe is not None:
                c = run_sweep(exe, L, r, steps)
                times["c"].append(c["seconds"])
                row["c_checksum"] = c["checksum"]
        for name, ts in times.items():
            if not ts:
                continue
            row[f"{name}_seconds"] = statistics.median(ts)
            row[f"{name}_seconds_min"] = min(ts)
            row[f"{name}_updates_per_s"] = _ratio(n_upd, row[f"{name}_seconds"])
        row["fracture_over_plain"] = _ratio(row["fracture_seconds"], row["plain_seconds"])
        ours_adds, c_adds = adds_per_update(r)
        row["adds_per_update"] = ours_adds
        row["c_adds_per_update"] = c_adds
        row["roofline_updates_per_s"] = adds_s / ours_adds
        row["roofline_fraction"] = row["plain_updates_per_s"] / row["roofline_updates_per_s"]
        if exe is not None:
            for name in ("plain", "fracture"):
                row[f"{name}_ratio"] = _ratio(row["c_seconds"], row[f"{name}_seconds"])
                row[f"{name}_ratio_min"] = _ratio(row["c_seconds_min"], row[f"{name}_seconds_min"])
            row["checksum_rel_diff"] = abs(row["plain_checksum"] - row["c_checksum"]) / abs(
                row["c_checksum"]
            )
        rows.append(row)
    return {
        "cases": rows,
        "repeats": repeats,
        "c_available": exe is not None,
        "add_throughput_per_s": adds_s,
    }


def _table(out: dict) -> str:
    nan = float("nan")
    head = f"{'L':>4} {'r':>2} {'steps':>7} {'C upd/s':>10} {'ours':>10} {'ratio':>6} "
    head += f"{'min-ratio':>9} {'frac upd/s':>10} {'ratio':>6} {'frac/plain':>10} {'chk diff':>9}"
    head += f" {'adds':>4} {'roofline':>10} {'of roof':>7}"
    lines = [head]
    for row in out["cases"]:
        lines.append(
            f"{row['L']:>4} {row['r']:>2} {row['steps']:>7} "
            f"{row.get('c_updates_per_s', nan):>10.3e} {row['plain_updates_per_s']:>10.3e} "
            f"{row.get('plain_ratio', nan):>6.2f} {row.get('plain_ratio_min', nan):>9.2f} "
            f"{row['fracture_updates_per_s']:>10.3e} {row.get('fracture_ratio', nan):>6.2f} "
            f"{row['fracture_over_plain']:>10.2f} {row.get('checksum_rel_diff', nan):>9.1e}"
            f" {row['adds_per_update']:>4} {row['roofline_updates_per_s']:>10.3e}"
            f" {row['roofline_fraction']:>7.2f}"
        )
    lines.append(f"add throughput: {out['add_throughput_per_s']:.3e} /s (one core, scalar)")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="only L = 12 and 50")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args(argv)
    cases = [c for c in CASES if c[0] <= 50] if args.quick else CASES
    out = run_kernel_bench(cases, repeats=args.repeats)
    print(_table(out))
    if args.json:
        save_json(args.json, out)
    return 0

