"""``centroid-fe bench``: measure kernel, FE, lattice size, the paper's claim and the report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    from ..studies import SECTIONS

    p = subparsers.add_parser(
        "bench",
        help="run the performance benchmarks and write DIR/bench.json and plots",
        description=(
            "Measure in one run: the compiled kernel against the plain C sweep, FE time "
            "against error for every model (Pareto plot), lattice size against error, the cost "
            "of the paper's claim (discrete shape vs FE time for the same accuracy), what "
            "skipping unneeded work saves, and the report's cold and warm wall time. Times "
            "are medians of repeated runs. Writes DIR/bench.json and one PNG + PDF per section."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("reports/bench"), metavar="DIR",
                   help="output directory (default: %(default)s)")  # fmt: skip
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true",
                      help="smaller sizes, fewer repeats, the --tiny report (minutes)")  # fmt: skip
    size.add_argument("--tiny", action="store_true",
                      help="toy sizes, only exercise the code (times mean nothing)")  # fmt: skip
    p.add_argument("--only", metavar="LIST", default=None,
                   help=f"comma-separated sections out of {','.join(SECTIONS)}")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="write bench.json only")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    return p


def run(args: argparse.Namespace) -> int:
    from ..io import check_output_dir
    from ..progress import progress
    from ..studies import BenchError, load_bench, merge_bench, run_bench, write_bench

    config = "tiny" if args.tiny else "quick" if args.quick else "full"
    out = check_output_dir(args.out)
    with progress("bench", None, quiet=args.quiet) as bar:
        doc = run_bench(config=config, only=args.only, progress=bar)
    if args.only and (out / "bench.json").is_file():
        try:  # the folder's other sections stay (an unreadable file is replaced)
            doc = merge_bench(load_bench(out), doc)
        except BenchError as e:
            print(f"centroid-fe: {e}; writing this run's sections only", file=sys.stderr)
    write_bench(doc, out, plots=not args.no_plots)
    if not args.quiet:
        for key, value in doc["highlights"].items():
            v = f"{value:.4g}" if isinstance(value, float) else str(value)
            print(f"{key}: {v}")
        print(f"wrote {out / 'bench.json'} ({doc['seconds']['total']:.1f} s)")
    for name, msg in doc["errors"].items():
        print(f"centroid-fe: bench section {name} failed: {msg}", file=sys.stderr)
    return 1 if doc["errors"] else 0
