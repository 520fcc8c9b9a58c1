"""``centroid-fe stress``: long numerical-stability studies, results as JSON for the report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    from ..studies import CASES

    p = subparsers.add_parser(
        "stress",
        help="run the numerical stress studies and write DIR/stress.json",
        description=(
            "Stress the discrete model (1e6 unloaded steps, 1e3-step displacements, 1e-6 "
            "velocities, s_f around 1, rho_f = 0, every bond broken, tiny lattices and strips, "
            "bitwise reproducibility, the NaN/inf guard) and the FE solvers (l -> 0, large l, "
            "nu -> 0.5, Argyris refinement), at sizes larger than the test suite's. Every FE "
            "solve reports its residual and condition estimate. Exit code 1 if a claim fails."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("reports/stress"), metavar="DIR",
                   help="output directory (default: %(default)s)")  # fmt: skip
    p.add_argument("--fast", action="store_true", help="the test-suite sizes (seconds)")
    p.add_argument("--only", metavar="LIST", default=None,
                   help=f"comma-separated cases out of {','.join(CASES)}")  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    return p


def run(args: argparse.Namespace) -> int:
    from ..io import check_output_dir, json_writer, write_outputs
    from ..progress import progress
    from ..studies import STRESS_FILE, run_stress

    out = check_output_dir(args.out)
    only = args.only.split(",") if args.only else None
    saved: list[int] = []

    def save(doc: dict) -> None:  # after every case: a stopped study keeps its results
        write_outputs(out, {STRESS_FILE: json_writer(doc)})
        saved.append(len(doc["cases"]))

    try:
        with progress("stress", None, quiet=args.quiet) as bar:
            doc = run_stress("fast" if args.fast else "large", only, progress=bar, on_case=save)
    except KeyboardInterrupt as e:  # Ctrl-C or SIGTERM: say what the finished cases left
        if saved:
            kept = f"kept {out / STRESS_FILE} with the {saved[-1]} finished case(s)"
            raise type(e)(kept) from None
        raise
    if not args.quiet:
        for name, case in doc["cases"].items():
            print(f"{name}: {'ok' if case['ok'] else 'FAILED'} ({doc['seconds'][name]:.1f} s)")
        print(f"wrote {out / STRESS_FILE}")
    if doc["failed"]:
        print(f"centroid-fe: stress cases failed: {','.join(doc['failed'])}", file=sys.stderr)
        return 1
    return 0
