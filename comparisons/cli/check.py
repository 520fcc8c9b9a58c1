"""``centroid-fe check``: recompute the regression metrics and compare with the baseline."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import UserError
from ._formats import add_format_option

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "check",
        help="regression check of the comparison metrics against the committed baseline",
        description=(
            "Recompute every metric of the regression set (shipped with the package) "
            "and print metric, baseline, now, |diff|, tol and status. Exit code 1 when any "
            "metric moved beyond its tolerance, vanished, or a case failed to run. --update "
            "rewrites the baseline from the current code instead."
        ),
    )
    p.add_argument(
        "--baseline",
        metavar="PATH",
        type=Path,
        default=None,
        help="baseline JSON (default: the one shipped with the package)",
    )
    p.add_argument(
        "--update", action="store_true", help="rewrite the baseline from the current code"
    )
    p.add_argument(
        "--subset",
        metavar="NAME",
        default=None,
        help="only the cases of this subset (e.g. 'fast', what CI runs); default: all",
    )
    p.add_argument(
        "--measure",
        action="store_true",
        help=(
            "with --update: also measure how far each metric moves under other BLAS kernels, "
            "thread counts, chunk sizes and ulp-level input noise, and set the tolerances "
            "from that (runs every case 9 more times)"
        ),
    )
    p.add_argument("--no-cache", action="store_true", help="re-solve every FE problem")
    p.add_argument(
        "--all-rows",
        action="store_true",
        help="print every metric, not only those that moved (csv and json always list every one)",
    )
    add_format_option(p, "the check")
    return p


def run(args: argparse.Namespace) -> int:
    from ..engine import FECache
    from ..studies import run_check, update_baseline

    cache = FECache(enabled=not args.no_cache)
    if args.update:
        path = update_baseline(args.baseline, args.subset, cache=cache, measure=args.measure)
        print(f"baseline written: {path}", file=sys.stdout)
        return 0
    if args.measure:
        raise UserError("--measure goes with --update")
    report = run_check(args.baseline, args.subset, cache=cache)
    if args.format == "table":
        print(report.table(only_moved=not args.all_rows), file=sys.stdout)
    else:
        from ._formats import CHECK_COLUMNS, check_document, check_rows, csv_text, json_text

        if args.format == "csv":
            print(csv_text(CHECK_COLUMNS, check_rows(report)), file=sys.stdout)
        else:
            print(json_text(check_document(report)), file=sys.stdout)
    if not report.ok:
        print(f"centroid-fe check: REGRESSION against {report.baseline_path}", file=sys.stderr)
        return 1
    return 0
