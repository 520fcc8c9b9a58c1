"""``centroid-fe sweep SWEEP.toml``: a parameter grid of a scene, run on dask.distributed."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._args import positive_int

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "sweep",
        help="run a parameter grid of a scene (run, compare or crack) on dask.distributed",
        description=(
            "Build every point of SWEEP (a sweep file: a base scene, a verb and [[axes]] of "
            "dotted scene keys with their values), check them all, then run the points not "
            "yet finished in DIR on a local cluster of single-threaded worker processes (or "
            "the cluster at --scheduler). Writes DIR/sweep.csv (one row per point), "
            "DIR/points/<point>/ and DIR/figures/. A rerun resumes: finished points are "
            "skipped, failed ones run again."
        ),
    )
    p.add_argument("sweep", metavar="SWEEP", help="path to a sweep .toml file")
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=None,
        help="output directory (default: reports/sweeps/<sweep name>)",
    )
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--workers",
        metavar="N",
        type=positive_int,
        default=None,
        help="worker processes of the local cluster (default: the number of cores)",
    )
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="use the existing cluster whose scheduler is at ADDRESS (e.g. tcp://host:8786)",
    )
    p.add_argument(
        "--batch",
        metavar="N",
        type=positive_int,
        default=1,
        help="points per task (default 1); batch small points so the per-task overhead "
        "does not dominate",
    )
    p.add_argument("--no-figures", action="store_true", help="write the table only")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no result line")
    return p


def run(args: argparse.Namespace) -> int:
    from ..sweep import SweepTerminated, sweep

    try:
        outcome = sweep(
            args.sweep,
            out=args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            batch=args.batch,
            quiet=args.quiet,
            figures=not args.no_figures,
        )
    except KeyboardInterrupt as e:
        print(
            "centroid-fe: sweep interrupted; the finished points are kept in sweep.csv, "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return 143 if isinstance(e, SweepTerminated) else 130
    if not args.quiet:
        errors = f", {outcome.errors} failed" if outcome.errors else ""
        print(
            f"{outcome.points} points: {outcome.skipped} already done, {outcome.executed} run "
            f"in {outcome.tasks} tasks{errors} -> {outcome.out}",
            file=sys.stdout,
        )
    return 0
